"""Many small MLPs trained as one: every parameter has a leading group axis and layers are batched matmuls.

Chapter 3's grids are hundreds of trainings of the same 3-layer MLPs (200, 200 ReLU, linear; section 3.3.5)
that differ only in seed and latent size d_z. A group member is one such network. Members never interact:
each one's loss depends on its own parameters only and Adam is element-wise, so training G members at once
is G independent trainings. A member with a smaller input or output than the group's padded width has zero
weights there, zero inputs and no loss on those outputs, so it computes exactly the network of its own size.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch

HIDDEN = 200  # both hidden layers of every network in Chapter 3 (section 3.3.5)


def member_generator(*ids: int) -> torch.Generator:
    """A member's own random stream, from its identifiers (seed, d_z, network): the draws do not depend on
    which other members share its group."""
    generator = torch.Generator()
    generator.manual_seed(hash(tuple(int(i) for i in ids)) & 0x7FFF_FFFF_FFFF_FFFF)
    return generator


def torch_default_uniform(shape: Sequence[int], fan_in: int, generator: torch.Generator) -> torch.Tensor:
    """nn.Linear's default initialisation, U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases."""
    bound = 1.0 / math.sqrt(fan_in)
    return (torch.rand(shape, generator=generator) * 2.0 - 1.0) * bound


class GroupedMLP(torch.nn.Module):
    """G three-layer MLPs in_dim -> 200 -> 200 -> out_dim (ReLU, ReLU, linear), one per group member.

    Member g is the network of its own sizes `in_sizes[g]` <= in_dim and `out_sizes[g]` <= out_dim, drawn from
    its own generator and zero-padded to the group's widths: its padded inputs must be zero and its padded
    outputs carry no loss (see `size_mask`), so the padding never gets a gradient and stays zero."""

    def __init__(
        self,
        in_dim: int,
        out_dim: int,
        generators: Sequence[torch.Generator],
        in_sizes: Sequence[int] | None = None,
        out_sizes: Sequence[int] | None = None,
        hidden: int = HIDDEN,
    ):
        super().__init__()
        in_sizes = list(in_sizes or [in_dim] * len(generators))
        out_sizes = list(out_sizes or [out_dim] * len(generators))
        weights, biases = [[], [], []], [[], [], []]
        for generator, in_size, out_size in zip(generators, in_sizes, out_sizes):
            shapes = [(in_size, hidden), (hidden, hidden), (hidden, out_size)]
            for layer, (fan_in, fan_out) in enumerate(shapes):
                weight = torch_default_uniform((fan_in, fan_out), fan_in, generator)
                bias = torch_default_uniform((1, fan_out), fan_in, generator)
                pad_in = in_dim - fan_in if layer == 0 else 0
                pad_out = out_dim - fan_out if layer == 2 else 0
                weights[layer].append(torch.nn.functional.pad(weight, (0, pad_out, 0, pad_in)))
                biases[layer].append(torch.nn.functional.pad(bias, (0, pad_out)))
        self.weights = torch.nn.ParameterList([torch.nn.Parameter(torch.stack(w)) for w in weights])
        self.biases = torch.nn.ParameterList([torch.nn.Parameter(torch.stack(b)) for b in biases])

    @property
    def groups(self) -> int:
        return self.weights[0].shape[0]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x: (G, batch, in_dim) -> (G, batch, out_dim). ReLU in place: its backward needs only its output."""
        h = torch.baddbmm(self.biases[0], x, self.weights[0]).relu_()
        h = torch.baddbmm(self.biases[1], h, self.weights[1]).relu_()
        return torch.baddbmm(self.biases[2], h, self.weights[2])


def size_mask(sizes: Sequence[int], width: int) -> torch.Tensor:
    """(G, 1, width) with ones in each member's first sizes[g] columns."""
    return (torch.arange(width)[None, :] < torch.tensor(list(sizes))[:, None]).float()[:, None, :]
