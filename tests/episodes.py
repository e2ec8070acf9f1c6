"""Fixed episodes for tests, in the layout `platform.train.EpisodeRecord.episode()` gives `agent.make_items`."""

from __future__ import annotations

import torch
from tensordict import TensorDict


def synthetic_episode(
    explored: torch.Tensor,
    n: int,
    dims: tuple[int, int, int],
    generator: torch.Generator,
    on_z: torch.Tensor | None = None,
    reward: torch.Tensor | None = None,
    d_z: int = 5,
) -> TensorDict:
    """N episodes of M movements of n steps with random states, actions, binary goals and z. `explored` and `on_z`
    ([N, M] bool) say which movements had noise and which had it on z (default: none); where there was noise its
    norm is 0.5. `dims` is the (observation, goal, action) width; `reward` [N, n * M] defaults to uniform in [0, 1)."""
    worlds, movements = explored.shape
    steps = n * movements
    obs_dim, goal_dim, action_dim = dims
    states = torch.randn(worlds, steps + 1, obs_dim, generator=generator)
    explored_steps = explored.repeat_interleave(n, 1)
    return TensorDict(
        {
            "observation": states[:, :-1],
            "next_observation": states[:, 1:],
            "action": torch.rand(worlds, steps, action_dim, generator=generator) * 2 - 1,
            "reward": torch.rand(worlds, steps, generator=generator) if reward is None else reward,
            "goal": torch.randint(0, 2, (worlds, 1, goal_dim), generator=generator).to(states).expand(-1, steps, -1),
            "explored": explored_steps,
            "on_z": torch.zeros_like(explored_steps) if on_z is None else on_z.repeat_interleave(n, 1),
            "noise_norm": explored_steps.to(states) * 0.5,
            "z": (torch.rand(worlds, movements, d_z, generator=generator) * 2 - 1).repeat_interleave(n, 1),
        },
        batch_size=[worlds, steps],
    )
