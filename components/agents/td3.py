"""TD3 as the thesis uses it (sections 6.4.1-6.4.4): `default` (n = 1), `AS` (n > 1) and `BN` (small z).

The pieces it is composed of live elsewhere: the networks (`components.networks`), the exploration
noise (`components.exploration`), the critic-target rule (`components.targets`).  This file holds the
TD3 losses and the bookkeeping that turns a collected episode into replay items.
"""
from __future__ import annotations

import copy
import math

import torch
from tensordict import TensorDict
from torch import nn

from components.exploration import BernoulliGaussianNoise, truncated_normal
from components.registry import register
from components.targets import CriticTarget, bootstrap_points


ACTOR_SCHEDULES = ("every_other_round", "every_other_update")


def inputs(observation: torch.Tensor, goal: torch.Tensor, *rest: torch.Tensor) -> torch.Tensor:
    return torch.cat([observation, goal, *rest], dim=-1)


class TD3Agent:
    """Twin critics on (state, goal, one action); a policy that plans n actions from a movement's first state."""

    def __init__(
        self,
        networks: dict,
        exploration: BernoulliGaussianNoise,
        target_rule: CriticTarget,
        n_actions: int,
        gamma: float,
        tau: float,
        target_smoothing_std: float,
        huber_delta: float,
        batch_size: int,
        critic_uses_per_item: float,
        actor_schedule: str,
    ):
        self.policy: nn.Module = networks["policy"]
        self.critic: nn.Module = networks["critic"]
        self.policy_target = copy.deepcopy(self.policy).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.policy_optimizer = torch.optim.Adam(self.policy.parameters(), lr=networks["policy_lr"])
        self.critic_optimizer = torch.optim.Adam(self.critic.parameters(), lr=networks["critic_lr"])
        self.exploration, self.target_rule = exploration, target_rule
        self.n_actions, self.gamma, self.tau = n_actions, gamma, tau
        self.target_smoothing_std, self.huber_delta = target_smoothing_std, huber_delta
        self.smoothing_generator = torch.Generator()
        if actor_schedule not in ACTOR_SCHEDULES:
            raise ValueError(f"agent.actor_schedule: {actor_schedule!r} is not one of {', '.join(ACTOR_SCHEDULES)}")
        self.batch_size, self.critic_uses_per_item, self.actor_schedule = batch_size, critic_uses_per_item, actor_schedule

    # -- schedule (facts file, "Training schedule") ----------------------------------------------------
    def updates_due(self, items_collected: int, updates_done: int) -> int:
        """Critic steps until every item collected so far has been used `critic_uses_per_item` times on average."""
        return max(0, math.ceil(self.critic_uses_per_item * items_collected / self.batch_size) - updates_done)

    def trains_actor(self, round_index: int, update_index: int) -> bool:
        """The thesis trains the actor in every other round (about 4 uses per item); TD3 every other step."""
        if self.actor_schedule == "every_other_round":
            return round_index % 2 == 0
        return update_index % 2 == 0

    def seed(self, seed: int) -> None:
        self.exploration.seed(seed + 1)
        self.smoothing_generator.manual_seed(seed + 2)

    # -- acting -------------------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, observation: torch.Tensor, goal: torch.Tensor, explore: bool) -> dict[str, torch.Tensor]:
        """One movement per env: [N, n, A] actions, plus the noise facts the targets need."""
        x = inputs(observation, goal)
        if explore:
            return self.exploration(self.policy, x)
        z = self.policy.high(x)
        none = torch.zeros(x.shape[0], dtype=torch.bool)
        return {"action": self.policy.decode(z), "z": z, "explored": none, "on_z": none, "on_actions": none,
                "noise_norm": torch.zeros(x.shape[0], self.n_actions)}

    # -- critic targets -------------------------------------------------------------------------------
    @torch.no_grad()
    def bootstrap_values(self, observation, goal, plan_observation, position) -> torch.Tensor:
        """min_j Q'_j(s, g, v') with v' = element `position` of pi'(plan_observation, g) plus smoothing noise.

        For AS, the target action at an intermediate state is the element of the sequence that the target
        policy plans from the movement's first state (eqs. 6.16-6.17); for n = 1 this is pi'(s, g).
        """
        plan = self.policy_target(inputs(plan_observation, goal))  # [..., n, A]
        action = plan.gather(-2, position[..., None, None].expand(*position.shape, 1, plan.shape[-1])).squeeze(-2)
        noise = truncated_normal(action.shape, self.target_smoothing_std, self.smoothing_generator)
        action = (action + noise).clamp(-1.0, 1.0)
        return self.critic_target(inputs(observation, goal, action)).min(dim=0).values

    def make_items(self, episode: TensorDict) -> TensorDict:
        """Turn collected episodes [N, T] into replay items, one per movement ([N * T/n] items of n steps).

        With `timing=insertion` the targets are computed here, once, by one backward pass per episode with
        the target networks of this moment (the thesis code). With `timing=sample` each step keeps where its
        recursion bootstraps, and the target is recomputed at every update.
        """
        n = self.n_actions
        num_envs, steps = episode["reward"].shape
        movement_start = torch.arange(steps) // n * n
        # The state after step t starts movement (t+1)//n, or the next movement after the episode's end.
        next_start = torch.cat([movement_start[1:], torch.tensor([steps])])
        next_position = (torch.arange(1, steps + 1)) % n
        observations_with_last = torch.cat([episode["observation"], episode["next_observation"][:, -1:]], dim=1)
        next_plan_observation = observations_with_last[:, next_start]
        goal = episode["goal"]
        lmbda = self.target_rule.lambdas(episode["explored"], episode["noise_norm"])

        items = {
            "observation": episode["observation"],
            "action": episode["action"],
            "goal": goal,
        }
        if self.target_rule.timing == "insertion":
            next_value = self.bootstrap_values(episode["next_observation"], goal, next_plan_observation, next_position.expand(num_envs, -1))
            items["target"] = self.target_rule.targets(episode["reward"], next_value, lmbda, self.gamma)
        else:
            index, partial_return, discount = bootstrap_points(episode["reward"], lmbda, self.gamma)
            rows = torch.arange(num_envs)[:, None]
            items.update(
                boot_observation=episode["next_observation"][rows, index],
                boot_plan_observation=next_plan_observation[rows, index],
                boot_position=next_position[index],
                boot_return=partial_return,
                boot_discount=discount,
            )
        # [N, T, ...] -> [N * M, n, ...]: one item per movement.
        per_step = TensorDict(items, batch_size=[num_envs, steps])
        return self._movements(per_step)

    def _movements(self, per_step: TensorDict) -> TensorDict:
        num_envs, steps = per_step.batch_size
        movements = per_step.reshape(num_envs * steps // self.n_actions, self.n_actions)
        items = movements.exclude("goal")
        items.batch_size = movements.batch_size[:1]
        items["goal"] = movements["goal"][:, 0]
        return items

    def critic_targets(self, batch: TensorDict) -> torch.Tensor:
        """[B, n] targets: stored at insertion, or eq. 6.20 re-evaluated with today's target networks."""
        if self.target_rule.timing == "insertion":
            return batch["target"]
        goal = batch["goal"][:, None].expand(-1, self.n_actions, -1)
        value = self.bootstrap_values(batch["boot_observation"], goal, batch["boot_plan_observation"], batch["boot_position"])
        return batch["boot_return"] + batch["boot_discount"] * value

    # -- updates ----------------------------------------------------------------------------------------
    def critic_loss(self, batch: TensorDict) -> tuple[torch.Tensor, torch.Tensor]:
        """Huber version of eq. 6.15: summed over the n steps of a movement, averaged over the two critics."""
        goal = batch["goal"][:, None].expand(-1, self.n_actions, -1)
        q = self.critic(inputs(batch["observation"], goal, batch["action"]))  # [2, B, n]
        target = self.critic_targets(batch).expand_as(q)
        loss = nn.functional.huber_loss(q, target, reduction="none", delta=self.huber_delta).sum(-1).mean()
        return loss, q.detach().mean()

    def actor_loss(self, batch: TensorDict) -> torch.Tensor:
        """Minus eq. 6.18: the mean of the two critics, summed over the n planned steps at the real states."""
        goal = batch["goal"][:, None].expand(-1, self.n_actions, -1)
        plan = self.policy(inputs(batch["observation"][:, 0], batch["goal"]))  # [B, n, A]
        q = self.critic(inputs(batch["observation"], goal, plan))  # [2, B, n]
        return -q.mean(0).sum(-1).mean()

    def update(self, batch: TensorDict, train_actor: bool) -> dict[str, float]:
        critic_loss, mean_q = self.critic_loss(batch)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()
        metrics = {"critic_loss": critic_loss.item(), "mean_q": mean_q.item()}
        if train_actor:
            actor_loss = self.actor_loss(batch)
            self.policy_optimizer.zero_grad(set_to_none=True)
            actor_loss.backward()
            self.policy_optimizer.step()
            metrics["actor_loss"] = actor_loss.item()
        self.soft_update_targets()
        return metrics

    @torch.no_grad()
    def soft_update_targets(self) -> None:
        """Eqs. 6.8-6.10, after every training step."""
        for target, online in ((self.critic_target, self.critic), (self.policy_target, self.policy)):
            torch._foreach_lerp_(list(target.parameters()), list(online.parameters()), self.tau)

    # -- checkpoints --------------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "policy": self.policy.state_dict(),
            "critic": self.critic.state_dict(),
            "policy_target": self.policy_target.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "policy_optimizer": self.policy_optimizer.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            "exploration_generator": self.exploration.generator.get_state(),
            "smoothing_generator": self.smoothing_generator.get_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        for name in ("policy", "critic", "policy_target", "critic_target", "policy_optimizer", "critic_optimizer"):
            getattr(self, name).load_state_dict(state[name])
        self.exploration.generator.set_state(state["exploration_generator"])
        self.smoothing_generator.set_state(state["smoothing_generator"])


@register("agent", "td3", "TD3 family of Chapter 6: default (n=1), AS (n>1), BN (small bottleneck, noise on z or actions)")
def make_td3(
    networks: dict,
    exploration: BernoulliGaussianNoise,
    target: CriticTarget,
    n: int,
    gamma: float,
    tau: float,
    target_smoothing_std: float,
    huber_delta: float,
    batch_size: int,
    critic_uses_per_item: float,
    actor_schedule: str,
) -> TD3Agent:
    return TD3Agent(networks, exploration, target, n, gamma, tau, target_smoothing_std, huber_delta, batch_size, critic_uses_per_item, actor_schedule)
