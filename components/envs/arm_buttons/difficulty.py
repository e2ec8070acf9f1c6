"""What sets the world's difficulty (issue: evidence that the world is as learnable as the thesis's):
how often a policy that does nothing, or a uniformly random one, toggles buttons and succeeds."""
from __future__ import annotations

import torch
from tensordict import TensorDict


def episode_statistics(env, policy: str, rounds: int, seed: int = 0) -> dict[str, float]:
    """`policy` is "nothing" (zero velocity commands) or "random" (uniform in [-1, 1] every step).

    Runs `rounds` synchronous episodes of all `env.num_envs` worlds. Success is reported both ways:
    at any observation including the first (thesis code) and at the last step (thesis text).
    """
    generator = torch.Generator().manual_seed(seed)
    toggles, any_toggle, success_any, success_final = [], [], [], []
    for _ in range(rounds):
        td = env.reset()
        reached = td["success"].squeeze(-1).clone()
        count = torch.zeros(env.num_envs)
        for _ in range(env.episode_steps):
            if policy == "nothing":
                action = torch.zeros(env.num_envs, env.action_dim)
            else:
                action = torch.rand(env.num_envs, env.action_dim, generator=generator) * 2 - 1
            nxt = env.step(TensorDict(action=action, batch_size=env.batch_size))["next"]
            count += nxt["toggles"].squeeze(-1)
            reached |= nxt["success"].squeeze(-1)
        toggles.append(count)
        any_toggle.append(count > 0)
        success_any.append(reached)
        success_final.append(nxt["success"].squeeze(-1))
    mean = lambda parts: torch.cat(parts).float().mean().item()  # noqa: E731
    return {"toggles_per_episode": mean(toggles), "episodes_with_a_toggle": mean(any_toggle),
            "success": mean(success_any), "success_final": mean(success_final), "episodes": rounds * env.num_envs}
