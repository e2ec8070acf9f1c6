"""One run of section 5.3's offline experiment, top to bottom (Algorithms 5.1 and 5.2, Fig. 5.2): a training set
with one joint's error drawn from N(0, sigma), a pathway's fine and coarse autoencoders trained on random batches of
it, then their reconstruction errors on a test set whose error sweeps a grid.

Views come from `controlled_views` (components/envs/binocular/controlled.py): the screen straight ahead, the eyes
fixating it, one joint's error set, pan and tilt errors in px/iteration, vergence in px, cyclovergence in deg. The
training set is rendered once per run and held as uint8 (8-bit camera frames; 10 000 magnocellular samples are 245
MB, parvocellular ones half that); the run's seed fixes it, so a resumed run renders the same set again instead of
checkpointing it.
"""

from __future__ import annotations

import dataclasses

import torch

from components.encoders.binocular import PathwayEncoder
from components.envs.binocular.controlled import controlled_views

RENDER_CHUNK = 500  # views rendered at once: bounds the float32 intermediates


def quantise(images: torch.Tensor) -> torch.Tensor:
    """Rendered [0, 1] float images as 8-bit frames, as a camera gives them."""
    return (images * 255).round().to(torch.uint8)


def training_parameters(
    samples: int, sigma: float, distance: tuple[float, float], textures: int, generator: torch.Generator
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Algorithm 5.1's draws for `samples` views: the joint error e ~ N(0, sigma) [N], the screen distance
    d ~ U(distance) m [N] and a texture uniform over the bank's `textures` [N]."""
    errors = sigma * torch.randn(samples, generator=generator, dtype=torch.float64)
    low, high = distance
    distances = low + (high - low) * torch.rand(samples, generator=generator, dtype=torch.float64)
    return errors, distances, torch.randint(textures, (samples,), generator=generator)


def error_grid(low: float, high: float, step: float) -> torch.Tensor:
    """Algorithm 5.2's errors: e_min to e_max by e_step, both ends included."""
    count = int(round((high - low) / step)) + 1
    return low + step * torch.arange(count, dtype=torch.float64)


@dataclasses.dataclass
class ControlledSet:
    """Views with one controlled joint error, as uint8: `images` [N, 2 eyes, 2 scales, 3, R, R] and, for the
    magnocellular pathway (`magno`), the frames before them (`previous`, else None); `errors` [N] their joint's
    errors."""

    errors: torch.Tensor
    images: torch.Tensor
    previous: torch.Tensor | None

    @classmethod
    def render(cls, renderer, spec, joint: str, errors, distances, textures, magno: bool) -> ControlledSet:
        previous, images = [], []
        for start in range(0, errors.shape[0], RENDER_CHUNK):
            part = slice(start, start + RENDER_CHUNK)
            before, now = controlled_views(renderer, spec, joint, errors[part], distances[part], textures[part])
            if magno:  # else the same frames
                previous.append(quantise(before.cpu()))
            images.append(quantise(now.cpu()))
        return cls(errors, torch.cat(images), torch.cat(previous) if magno else None)

    def inputs(self, index: torch.Tensor, device: torch.device) -> tuple[torch.Tensor, ...]:
        """The pathway encoder's inputs for samples `index`, as float images in [0, 1]."""
        frames = (self.images,) if self.previous is None else (self.previous, self.images)
        return tuple(f[index].to(device, torch.float32) / 255 for f in frames)


class BatchSampler:
    """Batches "taken at random in the training dataset" (section 5.3.3): indices uniform with replacement, from a
    generator of its own, whose state the checkpoint keeps (`rng_state`); `state_dict` holds the set's errors, so
    a resume checks that it rendered the same set."""

    def __init__(self, dataset: ControlledSet, batch_size: int, seed: int):
        self.dataset, self.batch_size = dataset, batch_size
        self.generator = torch.Generator().manual_seed(seed)

    def indices(self) -> torch.Tensor:
        return torch.randint(self.dataset.errors.shape[0], (self.batch_size,), generator=self.generator)

    def rng_state(self) -> torch.Tensor:
        return self.generator.get_state()

    def set_rng_state(self, state: torch.Tensor) -> None:
        self.generator.set_state(state)

    def state_dict(self) -> dict:
        return {"errors": self.dataset.errors}

    def load_state_dict(self, state: dict) -> None:
        if not torch.equal(state["errors"], self.dataset.errors):
            raise RuntimeError("the checkpoint's training set is not the one this run renders from its seed")


@dataclasses.dataclass
class PathwayTrainer:
    """One pathway's two autoencoders and their Adam optimiser: what a checkpoint saves of the learning side."""

    encoder: PathwayEncoder
    optimizer: torch.optim.Optimizer
    device: torch.device

    def step(self, inputs: tuple[torch.Tensor, ...]) -> torch.Tensor:
        """One Adam step on l (eq. 5.8) averaged over the batch; the scales' autoencoders share no parameter, so
        this trains each on its own l_i. Returns the batch's mean (l_fine, l_coarse) before the step."""
        _, scale_losses, loss = self.encoder(*inputs)
        self.optimizer.zero_grad()
        loss.mean().backward()
        self.optimizer.step()
        return scale_losses.detach().mean(dim=0)

    def state_dict(self) -> dict:
        return {"encoder": self.encoder.state_dict(), "optimizer": self.optimizer.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.encoder.load_state_dict(state["encoder"])
        self.optimizer.load_state_dict(state["optimizer"])


@torch.no_grad()
def reconstruction_errors(encoder: PathwayEncoder, test: ControlledSet, device: torch.device) -> torch.Tensor:
    """(l_fine, l_coarse) of eq. 5.7 for every test view: [N, 2]."""
    losses = []
    for start in range(0, test.errors.shape[0], RENDER_CHUNK):
        index = torch.arange(start, min(start + RENDER_CHUNK, test.errors.shape[0]))
        losses.append(encoder(*test.inputs(index, device))[1].cpu())
    return torch.cat(losses)


def v_curves(scale_losses: torch.Tensor, errors: int, textures: int) -> dict[str, list]:
    """Fig. 5.2's curves from the test views' losses [E * T, 2] (error-major, as `evaluation_set` orders them):
    l_fine, l_coarse and l (eq. 5.8) per error and texture ([E][T]) and their means over the textures ([E])."""
    per_texture = scale_losses.double().reshape(errors, textures, 2)
    losses = {"l_fine": per_texture[..., 0], "l_coarse": per_texture[..., 1], "l": per_texture.mean(-1)}
    curves = {f"{name}_per_texture": value.tolist() for name, value in losses.items()}
    return curves | {name: value.mean(dim=1).tolist() for name, value in losses.items()}


def evaluation_set(
    renderer, spec, joint: str, grid: torch.Tensor, distance: float, textures: int, magno: bool
) -> ControlledSet:
    """Algorithm 5.2: the screen at `distance` m, every error of `grid` with every texture (error-major)."""
    errors = grid.repeat_interleave(textures)
    distances = torch.full_like(errors, distance)
    texture = torch.arange(textures).repeat(len(grid))
    return ControlledSet.render(renderer, spec, joint, errors, distances, texture, magno)
