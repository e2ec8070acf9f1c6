"""Synthetic multimodal input, section 3.3.1.

Sources: a shared x_m ~ N(0, I_{d_m}) and one exclusive x_{e,i} ~ N(0, I_{d_e}) per modality i < n, so that
modality i sees x_i = x_{e,i} ⊕ x_m. Views (eq. 3.3): y_i = (C(x_i; θ_{C,i}) - μ_i) / σ_i, with C a random
3-layer MLP (200, 200 ReLU, linear d_y), d_y = k (d_m + d_e) (eq. 3.4), and μ_i, σ_i per-component constants
estimated on a large sample so that every component of y_i has mean 0 and variance 1.
"""

from __future__ import annotations

import dataclasses
import functools

import torch

from components.encoders.grouped import GroupedMLP, member_generator
from components.registry import register

DATA_STREAM, TRAIN_STREAM, TEST_STREAM, STATS_STREAM = 0, 1, 2, 3  # independent random streams of one seed


@dataclasses.dataclass(frozen=True)
class SyntheticSpec:
    """The data of one experiment, before a seed picks its random networks C and its samples."""

    n: int
    d_m: int
    d_e: int
    k: int
    train_size: int
    test_size: int
    stats_size: int

    @property
    def d_x(self) -> int:
        return self.d_m + self.d_e

    @property
    def d_y(self) -> int:
        return self.k * self.d_x

    @property
    def d_min(self) -> int:
        """Latent size that can hold every source once (section 3.4.1): d_m + n d_e."""
        return self.d_m + self.n * self.d_e

    def sample(self, seed: int) -> SyntheticData:
        return _sample(self, seed)


@dataclasses.dataclass
class Split:
    """One sample set: the sources and their views. x_e is (N, n, d_e); y is y_0 ⊕ ... ⊕ y_{n-1}, (N, n d_y)."""

    x_m: torch.Tensor
    x_e: torch.Tensor
    y: torch.Tensor

    @property
    def x(self) -> torch.Tensor:
        """x_0 ⊕ ... ⊕ x_{n-1} with x_i = x_{e,i} ⊕ x_m: architecture B's reconstruction target (eq. 3.9)."""
        n = self.x_e.shape[1]
        return torch.cat([torch.cat([self.x_e[:, i], self.x_m], dim=1) for i in range(n)], dim=1)


class SyntheticData:
    """The networks C_i and the train and test sets of one seed; the same seed gives the same data."""

    def __init__(self, spec: SyntheticSpec, seed: int):
        self.spec, self.seed = spec, seed
        self.construction = GroupedMLP(
            spec.d_x, spec.d_y, [member_generator(seed, DATA_STREAM, i) for i in range(spec.n)]
        )
        self.construction.requires_grad_(False)
        stats = self._sources(spec.stats_size, STATS_STREAM)
        raw = self._construct(*stats)
        self.mu, self.sigma = raw.mean(dim=1, keepdim=True), raw.std(dim=1, keepdim=True)
        self.train = self._split(spec.train_size, TRAIN_STREAM)
        self.test = self._split(spec.test_size, TEST_STREAM)

    def _sources(self, size: int, stream: int) -> tuple[torch.Tensor, torch.Tensor]:
        generator = member_generator(self.seed, stream)
        x_m = torch.randn((size, self.spec.d_m), generator=generator)
        x_e = torch.randn((size, self.spec.n, self.spec.d_e), generator=generator)
        return x_m, x_e

    def _construct(self, x_m: torch.Tensor, x_e: torch.Tensor) -> torch.Tensor:
        """C(x_i; θ_{C,i}) for every modality: (n, N, d_y)."""
        x_i = torch.cat([x_e.transpose(0, 1), x_m.expand(self.spec.n, *x_m.shape)], dim=2)
        with torch.no_grad():
            return torch.cat(
                [self.construction(x_i[:, start : start + 8192]) for start in range(0, x_m.shape[0], 8192)], dim=1
            )

    def views(self, x_m: torch.Tensor, x_e: torch.Tensor) -> torch.Tensor:
        """Eq. 3.3 for every modality: (n, N, d_y)."""
        return (self._construct(x_m, x_e) - self.mu) / self.sigma

    def _split(self, size: int, stream: int) -> Split:
        x_m, x_e = self._sources(size, stream)
        y = self.views(x_m, x_e)
        return Split(x_m, x_e, y.transpose(0, 1).reshape(size, -1))


@functools.lru_cache(maxsize=4)
def _sample(spec: SyntheticSpec, seed: int) -> SyntheticData:
    """One process builds each seed's data once (a job's architectures and a benchmark reuse it)."""
    return SyntheticData(spec, seed)


@register("encoder_data", "synthetic", "section 3.3.1: shared and exclusive Gaussian sources seen through random MLPs")
def synthetic(
    n: int = 2,
    d_m: int = 4,
    d_e: int = 4,
    k: int = 10,
    train_size: int = 20000,
    test_size: int = 5000,
    stats_size: int = 100000,
) -> SyntheticSpec:
    for key, value, low in (
        ("n", n, 2),
        ("d_m", d_m, 1),
        ("d_e", d_e, 1),
        ("k", k, 1),
        ("train_size", train_size, 1),
        ("test_size", test_size, 2),
        ("stats_size", stats_size, 2),
    ):
        if value < low:
            raise ValueError(f"encoders_data.{key}: expected an int >= {low}, got {value}")
    return SyntheticSpec(n, d_m, d_e, k, train_size, test_size, stats_size)
