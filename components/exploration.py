"""Exploration of Chapter 6: Bernoulli-sparse Gaussian noise (eq. 6.19), on the actions or on z (eqs. 6.23-6.24).

Its Gaussian draws are those of TD3's target smoothing noise, `components.targets.truncated_normal` and `normal`.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase, TensorDictSequential
from torchrl.envs.utils import ExplorationType, exploration_type

from components.networks import PLAN, PRE_TANH, Z
from components.registry import register
from components.targets import normal, truncated_normal

NOISES = {"truncated_normal": truncated_normal, "normal": normal}
NOISE_NORMS = ("after_clip", "before_clip")


class BernoulliGaussianNoise(TensorDictModuleBase):
    """Eq. 6.19: per env and per policy call, explore with probability `p_explore`, else act greedily.

    An exploring call puts Gaussian noise (`noise`: truncated at 2 std as the thesis code, or untruncated) either
    on the bottleneck z (std `z_std`, z clipped to [-1, 1]) with probability `p_noise_on_z` (Table 6.1's
    p_explore,H; eq. 6.23) or on every action of the sequence (std `action_std`, drawn per action; eq. 6.24), then
    clips the actions to [-1, 1]. `noise_norm` is the ||noise_i|| that ada-step's soft alpha reads: of the executed
    deviation clip(a + e) - a (`after_clip`, the thesis code) or of the drawn e (`before_clip`).

    A TorchRL exploration module, like `AdditiveGaussianModule`: placed after a policy
    (`explorative(policy, decode)` = `TensorDictSequential(policy, self)`), it reads the greedy "z", "pre_tanh" and
    plan "action", overwrites "z" and "action" with the executed ones and writes "explored", "on_z", "on_actions" and
    "noise_norm"; under `set_exploration_type(DETERMINISTIC)` it leaves the plan greedy. It subclasses
    `TensorDictModuleBase` because TorchRL's additive modules put one noise on one action key: eq. 6.19 chooses per
    env whether and where the noise goes, and noise on z needs the policy's decoder to give its actions.
    """

    in_keys = [Z, PRE_TANH, PLAN]
    out_keys = [Z, PLAN, "explored", "on_z", "on_actions", "noise_norm"]

    def __init__(
        self,
        p_explore: float,
        action_std: float = 0.5,
        z_std: float = 0.2,
        p_noise_on_z: float = 0.0,
        noise: str = "truncated_normal",
        noise_norm: str = "after_clip",
    ):
        super().__init__()
        self.p_explore, self.action_std, self.z_std, self.p_noise_on_z = p_explore, action_std, z_std, p_noise_on_z
        self.noise, self.noise_norm = noise, noise_norm
        for key in ("p_explore", "p_noise_on_z"):
            value = getattr(self, key)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"exploration.{key}: a probability must be in [0, 1], got {value}")
        for key in ("action_std", "z_std"):
            if getattr(self, key) < 0:
                raise ValueError(f"exploration.{key}: a standard deviation must be >= 0, got {getattr(self, key)}")
        for key, allowed in (("noise", tuple(NOISES)), ("noise_norm", NOISE_NORMS)):
            if getattr(self, key) not in allowed:
                raise ValueError(f"exploration.{key}: {getattr(self, key)!r} is not one of {', '.join(allowed)}")
        self.generator = torch.Generator()
        self.decode = None  # the policy's z -> plan, set by `explorative`

    def seed(self, seed: int) -> None:
        self.generator.manual_seed(seed)

    def explorative(self, policy: TensorDictModuleBase, decode: Callable[[torch.Tensor], torch.Tensor]):
        """The exploring policy: `policy` (a TanhPolicy, or its halves), then this noise on its output; `decode`
        is the policy's z -> plan, for noise on z."""
        self.decode = decode
        return TensorDictSequential(policy, self)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Noisy action sequences [N, n, A] with what the critic targets and logs need to know about the noise;
        "pre_tanh" stays the greedy plan's output-layer pre-activation."""
        z, greedy = tensordict[Z], tensordict[PLAN]
        num_envs = z.shape[0]
        if exploration_type() not in (ExplorationType.RANDOM, None):
            none = torch.zeros(num_envs, dtype=torch.bool, device=z.device)
            noise_norm = torch.zeros(greedy.shape[:2], device=z.device)
            return tensordict.update({"explored": none, "on_z": none, "on_actions": none, "noise_norm": noise_norm})
        # drawn on the CPU from the CPU generator, then moved to the networks' device: the same draws on any device
        draw, device = NOISES[self.noise], z.device
        explored = (torch.rand(num_envs, generator=self.generator) < self.p_explore).to(device)
        on_z = explored & (torch.rand(num_envs, generator=self.generator) < self.p_noise_on_z).to(device)
        on_actions = explored & ~on_z

        z_noise = draw(z.shape, self.z_std, self.generator).to(device) * on_z.unsqueeze(-1)
        noisy_z = torch.where(
            on_z.unsqueeze(-1), (z + z_noise).clamp(-1.0, 1.0), z
        )  # a plain policy's z is not in [-1, 1]
        decoded = self.decode(noisy_z) if on_z.any() else greedy
        action_noise = draw(greedy.shape, self.action_std, self.generator).to(device) * on_actions.view(-1, 1, 1)
        action = (decoded + action_noise).clamp(-1.0, 1.0)
        # ||noise_i|| per executed step (soft alpha): the executed deviation from the greedy action, or the drawn noise
        # (noise on z has no drawn action noise: its deviation counts either way).
        deviation = (action - greedy).norm(dim=-1)
        noise_norm = (
            deviation
            if self.noise_norm == "after_clip"
            else torch.where(on_z.view(-1, 1), deviation, action_noise.norm(dim=-1))
        )
        return tensordict.update(
            {
                PLAN: action,
                Z: noisy_z,
                "explored": explored,
                "on_z": on_z,
                "on_actions": on_actions,
                "noise_norm": noise_norm,
            }
        )


@register(
    "exploration", "bernoulli_gaussian", "Bernoulli-sparse Gaussian noise on the actions or on z (eqs. 6.19, 6.23-6.24)"
)
def make_bernoulli_gaussian(
    p_explore: float,
    action_std: float = 0.5,
    z_std: float = 0.2,
    p_noise_on_z: float = 0.0,
    noise: str = "truncated_normal",
    noise_norm: str = "after_clip",
) -> BernoulliGaussianNoise:
    return BernoulliGaussianNoise(
        p_explore=p_explore,
        action_std=action_std,
        z_std=z_std,
        p_noise_on_z=p_noise_on_z,
        noise=noise,
        noise_norm=noise_norm,
    )
