"""The specs that the batched worlds share: per world, one reward and the done, terminated and truncated flags of
TorchRL's convention, and for the MuJoCo worlds with motors an action in [-1, 1] per actuator."""

from __future__ import annotations

import torch
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase


def set_control_specs(env: EnvBase, n: int, action_dim: int) -> None:
    """`env`'s action, reward and done specs for `n` worlds with `action_dim` actuators."""
    env.action_spec = Bounded(-1.0, 1.0, (n, action_dim), dtype=torch.float32)
    set_reward_done_specs(env, n)


def set_reward_done_specs(env: EnvBase, n: int) -> None:
    """`env`'s reward and done specs for `n` worlds (a world with another action spec sets that itself)."""
    flag = dict(n=2, dtype=torch.bool)
    env.reward_spec = Unbounded((n, 1), dtype=torch.float32)
    env.done_spec = Composite(
        done=Categorical(shape=(n, 1), **flag),
        terminated=Categorical(shape=(n, 1), **flag),
        truncated=Categorical(shape=(n, 1), **flag),
        shape=(n,),
    )
