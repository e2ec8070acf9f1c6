"""Replay items from collected episodes: one item per movement, with the critic targets' data (section 6.4).

A movement is one policy call: n actions planned from its first state. Episodes arrive as [N, T] steps
and leave as [N * T/n] replay items of n steps each. Under `target.timing=insertion` (the thesis code) an item
holds its critic targets "target" [n], computed here, once, with the target networks of this moment; under
`sample` it holds where each step's target bootstraps ("boot_*"), and the critic step recomputes the target.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from components.agents.losses import SequenceTD3Loss
from components.targets import CriticTarget, NextStates


def next_states(episode: TensorDict, n: int) -> NextStates:
    """Per step t of [N, T] episodes: the state after it, and where the target action there is planned from.

    The state after step t continues the movement that started at its first state, or starts movement
    (t+1)/n itself (position 0) when t ends a movement; after the episode's last step that is the final state.
    """
    steps, device = episode["reward"].shape[1], episode["reward"].device
    movement_start = torch.arange(steps, device=device) // n * n
    next_start = torch.cat([movement_start[1:], torch.tensor([steps], device=device)])
    next_position = torch.arange(1, steps + 1, device=device) % n
    observations_with_last = torch.cat([episode["observation"], episode["next_observation"][:, -1:]], dim=1)
    return NextStates(
        observation=episode["next_observation"],
        goal=episode["goal"],
        plan_observation=observations_with_last[:, next_start],
        position=next_position.expand(episode.batch_size[0], -1),
    )


def target_fields(
    target_rule: CriticTarget,
    reward: torch.Tensor,
    lmbda: torch.Tensor,
    gamma: float,
    after: NextStates,
    next_value: torch.Tensor | None,
) -> dict[str, torch.Tensor]:
    """What items keep of the recursion over [episodes, steps]: the targets (eqs. 6.13, 6.20, 6.26) from the
    target networks' values `next_value` at the next states `after` (`timing=insertion`), or those next states
    at each step's bootstrapping point (`sample`, where `next_value` is None)."""
    if target_rule.timing == "insertion":
        return {"target": target_rule.targets(reward, next_value, lmbda, gamma)}
    return target_rule.sample_time_fields(reward, lmbda, gamma, after)


def movement_items(
    episode: TensorDict, n: int, target_rule: CriticTarget, gamma: float, loss_module: SequenceTD3Loss
) -> TensorDict:
    """Replay items of the per-step critics Q(s_i, g, v_i) (eqs. 6.15-6.17, 6.20): one per movement, [N * T/n]
    items of n steps. The recursion runs over the flattened episode (the sequences laid end to end), from the
    loss module's target networks' values at the next states (`SequenceTD3Loss.bootstrap_values`)."""
    after = next_states(episode, n)
    lmbda = target_rule.lambdas(target_rule.alphas(episode["explored"], episode["noise_norm"]))
    next_value = loss_module.bootstrap_values(after) if target_rule.timing == "insertion" else None
    fields = target_fields(target_rule, episode["reward"], lmbda, gamma, after, next_value)
    per_step = TensorDict(
        {"observation": episode["observation"], "action": episode["action"], "goal": episode["goal"], **fields},
        batch_size=episode.batch_size,
    )
    movements = per_step.reshape(-1, n)
    items = movements.exclude("goal")
    items.batch_size = movements.batch_size[:1]
    items["goal"] = movements["goal"][:, 0]
    return items
