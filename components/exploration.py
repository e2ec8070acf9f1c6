"""Exploration of Chapter 6: Bernoulli-sparse Gaussian noise (eq. 6.19), on the actions or on z (eqs. 6.23-6.24)."""
from __future__ import annotations

import dataclasses

import torch

from components.registry import register


def truncated_normal(shape, std: float, generator: torch.Generator) -> torch.Tensor:
    """Normal noise truncated at two standard deviations, as TensorFlow's truncated_normal of the thesis code."""
    return torch.nn.init.trunc_normal_(torch.empty(shape), 0.0, std, -2.0 * std, 2.0 * std, generator=generator)


@dataclasses.dataclass
class BernoulliGaussianNoise:
    """Eq. 6.19: per env and per policy call, explore with probability `p_explore`, else act greedily.

    An exploring call puts truncated-normal noise either on the bottleneck z (std `z_std`, z clipped to
    [-1, 1]) with probability `p_noise_on_z` (Table 6.1's p_explore,H; eq. 6.23) or on every action of the
    sequence (std `action_std`, drawn per action; eq. 6.24), then clips the actions to [-1, 1].
    """

    p_explore: float
    action_std: float = 0.5
    z_std: float = 0.2
    p_noise_on_z: float = 0.0
    generator: torch.Generator = dataclasses.field(default_factory=torch.Generator, repr=False)

    def __post_init__(self):
        for key in ("p_explore", "p_noise_on_z"):
            value = getattr(self, key)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"exploration.{key}: a probability must be in [0, 1], got {value}")
        for key in ("action_std", "z_std"):
            if getattr(self, key) < 0:
                raise ValueError(f"exploration.{key}: a standard deviation must be >= 0, got {getattr(self, key)}")

    def seed(self, seed: int) -> None:
        self.generator.manual_seed(seed)

    def __call__(self, policy, observation_goal: torch.Tensor) -> dict[str, torch.Tensor]:
        """Noisy action sequences [N, n, A] with what the critic targets and logs need to know about the noise."""
        num_envs = observation_goal.shape[0]
        z = policy.high(observation_goal)
        greedy = policy.decode(z)
        explored = torch.rand(num_envs, generator=self.generator) < self.p_explore
        on_z = explored & (torch.rand(num_envs, generator=self.generator) < self.p_noise_on_z)
        on_actions = explored & ~on_z

        z_noise = truncated_normal(z.shape, self.z_std, self.generator) * on_z.unsqueeze(-1)
        noisy_z = (z + z_noise).clamp(-1.0, 1.0)
        decoded = policy.decode(noisy_z) if on_z.any() else greedy
        action_noise = truncated_normal(greedy.shape, self.action_std, self.generator) * on_actions.view(-1, 1, 1)
        action = (decoded + action_noise).clamp(-1.0, 1.0)
        # ||noise_i|| per executed step (soft alpha): the drawn noise, or the deviation that noise on z caused.
        noise_norm = torch.where(on_z.view(-1, 1), (action - greedy).norm(dim=-1), action_noise.norm(dim=-1))
        return {"action": action, "z": noisy_z, "explored": explored, "on_z": on_z, "on_actions": on_actions, "noise_norm": noise_norm}


@register("exploration", "bernoulli_gaussian", "Bernoulli-sparse Gaussian noise on the actions or on z (eqs. 6.19, 6.23-6.24)")
def make_bernoulli_gaussian(p_explore: float, action_std: float = 0.5, z_std: float = 0.2, p_noise_on_z: float = 0.0) -> BernoulliGaussianNoise:
    return BernoulliGaussianNoise(p_explore=p_explore, action_std=action_std, z_std=z_std, p_noise_on_z=p_noise_on_z)
