"""TD3 building blocks (section 6.4.1) shared by `TD3Agent` (default, AS, BN) and `HTD3Agent` (two chained TD3s).

A movement is one policy call: n actions planned from its first state.  Episodes arrive as [N, T] steps
and leave as [N * T/n] replay items of n steps each.
"""
from __future__ import annotations

import math
from typing import Iterable

import torch
from tensordict import TensorDict
from torch import nn

from components.exploration import BernoulliGaussianNoise, truncated_normal
from components.targets import CriticTarget

ACTOR_SCHEDULES = ("every_other_round", "every_other_update")


def inputs(observation: torch.Tensor, goal: torch.Tensor, *rest: torch.Tensor) -> torch.Tensor:
    return torch.cat([observation, goal, *rest], dim=-1)


class UpdateSchedule:
    """How many updates a round gets and which of them train the actor (facts file, "Training schedule")."""

    def __init__(self, batch_size: int, critic_uses_per_item: float, actor_schedule: str):
        if actor_schedule not in ACTOR_SCHEDULES:
            raise ValueError(f"agent.actor_schedule: {actor_schedule!r} is not one of {', '.join(ACTOR_SCHEDULES)}")
        self.batch_size, self.critic_uses_per_item, self.actor_schedule = batch_size, critic_uses_per_item, actor_schedule

    def updates_due(self, items_collected: int, updates_done: int) -> int:
        """Critic steps until every item collected so far has been used `critic_uses_per_item` times on average."""
        return max(0, math.ceil(self.critic_uses_per_item * items_collected / self.batch_size) - updates_done)

    def trains_actor(self, round_index: int, update_index: int) -> bool:
        """The thesis trains the actor in every other round (about 4 uses per item); TD3 every other step."""
        if self.actor_schedule == "every_other_round":
            return round_index % 2 == 0
        return update_index % 2 == 0


@torch.no_grad()
def plan_movement(policy, exploration: BernoulliGaussianNoise, observation, goal, explore: bool) -> dict[str, torch.Tensor]:
    """One movement per env: [N, n, A] actions and z, plus the noise facts the targets need (eqs. 6.19, 6.23-6.24)."""
    x = inputs(observation, goal)
    if explore:
        return exploration(policy, x)
    z = policy.high(x)
    none = torch.zeros(x.shape[0], dtype=torch.bool)
    return {"action": policy.decode(z), "z": z, "explored": none, "on_z": none, "on_actions": none,
            "noise_norm": torch.zeros(x.shape[0], policy.n_actions)}


def plan_element(plan: torch.Tensor, position: torch.Tensor) -> torch.Tensor:
    """Element `position` [...] of each planned sequence [..., n, A] -> [..., A].

    The AS target action (eqs. 6.16-6.17, 6.29-6.31): at an intermediate state, the element of the
    sequence that the target policy planned from the movement's first state.
    """
    return plan.gather(-2, position[..., None, None].expand(*position.shape, 1, plan.shape[-1])).squeeze(-2)


def smoothed(action: torch.Tensor, std: float, generator: torch.Generator) -> torch.Tensor:
    """TD3's target policy smoothing: truncated-normal noise, clipped back to the tanh range."""
    return (action + truncated_normal(action.shape, std, generator)).clamp(-1.0, 1.0)


def twin_min(critic: nn.Module, x: torch.Tensor) -> torch.Tensor:
    """min_j Q_j(x) over the twin critics."""
    return critic(x).min(dim=0).values


@torch.no_grad()
def sequence_bootstrap(policy_target, critic_target, smoothing_std: float, generator: torch.Generator,
                       observation, goal, plan_observation, position) -> torch.Tensor:
    """min_j Q'_j(s, g, v') with v' = element `position` of pi'(plan_observation, g), smoothed (eqs. 6.16-6.17, 6.29-6.31)."""
    action = smoothed(plan_element(policy_target(inputs(plan_observation, goal)), position), smoothing_std, generator)
    return twin_min(critic_target, inputs(observation, goal, action))


def next_plan_points(episode: TensorDict, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Per step t of [N, T] episodes: the state whose plan holds the action after step t, and its position there.

    The state after step t continues the movement that started at its first state, or starts movement
    (t+1)/n itself (position 0) when t ends a movement; after the episode's last step that is the final state.
    """
    steps = episode["reward"].shape[1]
    movement_start = torch.arange(steps) // n * n
    next_start = torch.cat([movement_start[1:], torch.tensor([steps])])
    next_position = torch.arange(1, steps + 1) % n
    observations_with_last = torch.cat([episode["observation"], episode["next_observation"][:, -1:]], dim=1)
    return observations_with_last[:, next_start], next_position


def sequence_items(episode: TensorDict, n: int, target_rule: CriticTarget, gamma: float, bootstrap) -> TensorDict:
    """Replay items of the per-step critics Q(s_i, g, v_i): one per movement, [N * T/n] items of n steps.

    The recursion runs over the flattened episode (the sequences laid end to end); `bootstrap` is
    `sequence_bootstrap` with the agent's target networks.
    """
    num_envs = episode.batch_size[0]
    plan_observation, position = next_plan_points(episode, n)
    lmbda = target_rule.lambdas(episode["explored"], episode["noise_norm"])
    fields = target_rule.item_fields(
        episode["reward"], lmbda, gamma, bootstrap, episode["goal"],
        observation=episode["next_observation"], plan_observation=plan_observation, position=position.expand(num_envs, -1),
    )
    per_step = TensorDict({"observation": episode["observation"], "action": episode["action"], "goal": episode["goal"], **fields},
                          batch_size=episode.batch_size)
    movements = per_step.reshape(-1, n)
    items = movements.exclude("goal")
    items.batch_size = movements.batch_size[:1]
    items["goal"] = movements["goal"][:, 0]
    return items


def per_step_goal(batch: TensorDict, n: int) -> torch.Tensor:
    """The movement's goal [B, G] repeated over its n steps [B, n, G]."""
    return batch["goal"][:, None].expand(-1, n, -1)


def huber_critic_loss(q: torch.Tensor, target: torch.Tensor, delta: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Huber version of eqs. 6.15, 6.25, 6.28: q [2, B, n] against targets [B, n], summed over the n steps of a
    movement, averaged over the batch and the two critics. Also returns mean Q for the logs."""
    loss = nn.functional.huber_loss(q, target.expand_as(q), reduction="none", delta=delta).sum(-1).mean()
    return loss, q.detach().mean()


def twin_objective_loss(q: torch.Tensor) -> torch.Tensor:
    """Minus eqs. 6.11, 6.18, 6.32, 6.34: the mean of the two critics q [2, B, n], summed over the n steps."""
    return -q.mean(0).sum(-1).mean()


def optimize(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
    """One step on `optimizer`'s parameters only. Backpropagating to those alone skips, for an actor loss,
    the critic's weight gradients, which would be computed and thrown away (actor steps ~10% faster)."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward(inputs=[p for group in optimizer.param_groups for p in group["params"]])
    optimizer.step()


@torch.no_grad()
def soft_update(pairs: Iterable[tuple[nn.Module, nn.Module]], tau: float) -> None:
    """Eqs. 6.8-6.10: theta' <- tau theta + (1 - tau) theta' for each (target, online) pair."""
    for target, online in pairs:
        torch._foreach_lerp_(list(target.parameters()), list(online.parameters()), tau)


class Checkpointed:
    """state_dict / load_state_dict over the agent's `MODULES` (networks, optimisers) and its random generators."""

    MODULES: tuple[str, ...] = ()

    def _generators(self) -> dict[str, torch.Generator]:
        return {"exploration_generator": self.exploration.generator, "smoothing_generator": self.smoothing_generator}

    def state_dict(self) -> dict:
        return {**{name: getattr(self, name).state_dict() for name in self.MODULES},
                **{name: g.get_state() for name, g in self._generators().items()}}

    def load_state_dict(self, state: dict) -> None:
        for name in self.MODULES:
            getattr(self, name).load_state_dict(state[name])
        for name, generator in self._generators().items():
            generator.set_state(state[name])
