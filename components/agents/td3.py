"""TD3 as the thesis uses it (sections 6.4.1-6.4.4): `default` (n = 1), `AS` (n > 1) and `BN` (small z).

The pieces it is composed of live elsewhere: the networks (`components.networks`), the exploration
noise (`components.exploration`), the critic-target rule (`components.targets`), and the TD3 losses,
soft updates and episode-to-items bookkeeping that H-TD3 shares (`components.agents.common`).
"""
from __future__ import annotations

import copy

import torch
from tensordict import TensorDict
from torch import nn

from components.agents.common import (
    Checkpointed, UpdateSchedule, huber_critic_loss, inputs, optimize, per_step_goal, plan_movement,
    sequence_bootstrap, sequence_items, soft_update, twin_objective_loss,
)
from components.exploration import BernoulliGaussianNoise
from components.registry import register
from components.targets import CriticTarget


class TD3Agent(Checkpointed, UpdateSchedule):
    """Twin critics on (state, goal, one action); a policy that plans n actions from a movement's first state."""

    MODULES = ("policy", "critic", "policy_target", "critic_target", "policy_optimizer", "critic_optimizer")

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
        super().__init__(batch_size, critic_uses_per_item, actor_schedule)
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

    def seed(self, seed: int) -> None:
        self.exploration.seed(seed + 1)
        self.smoothing_generator.manual_seed(seed + 2)

    def act(self, observation: torch.Tensor, goal: torch.Tensor, explore: bool) -> dict[str, torch.Tensor]:
        """One movement per env: [N, n, A] actions, plus the noise facts the targets need."""
        return plan_movement(self.policy, self.exploration, observation, goal, explore)

    # -- critic targets -------------------------------------------------------------------------------
    def bootstrap_values(self, observation, goal, plan_observation, position) -> torch.Tensor:
        """min_j Q'_j(s, g, v') with v' = element `position` of pi'(plan_observation, g) plus smoothing noise.

        For AS, the target action at an intermediate state is the element of the sequence that the target
        policy plans from the movement's first state (eqs. 6.16-6.17); for n = 1 this is pi'(s, g).
        """
        return sequence_bootstrap(self.policy_target, self.critic_target, self.target_smoothing_std, self.smoothing_generator,
                                  observation, goal, plan_observation, position)

    def make_items(self, episode: TensorDict) -> TensorDict:
        """Turn collected episodes [N, T] into replay items, one per movement ([N * T/n] items of n steps).

        With `timing=insertion` the targets are computed here, once, by one backward pass per episode with
        the target networks of this moment (the thesis code). With `timing=sample` each step keeps where its
        recursion bootstraps, and the target is recomputed at every update.
        """
        return sequence_items(episode, self.n_actions, self.target_rule, self.gamma, self.bootstrap_values)

    def critic_targets(self, batch: TensorDict) -> torch.Tensor:
        """[B, n] targets: stored at insertion, or eq. 6.20 re-evaluated with today's target networks."""
        return self.target_rule.item_targets(batch, self.bootstrap_values, per_step_goal(batch, self.n_actions))

    # -- updates ----------------------------------------------------------------------------------------
    def critic_loss(self, batch: TensorDict) -> tuple[torch.Tensor, torch.Tensor]:
        """Huber version of eq. 6.15: summed over the n steps of a movement, averaged over the two critics."""
        q = self.critic(inputs(batch["observation"], per_step_goal(batch, self.n_actions), batch["action"]))  # [2, B, n]
        return huber_critic_loss(q, self.critic_targets(batch), self.huber_delta)

    def actor_loss(self, batch: TensorDict) -> torch.Tensor:
        """Minus eq. 6.18: the mean of the two critics, summed over the n planned steps at the real states."""
        plan = self.policy(inputs(batch["observation"][:, 0], batch["goal"]))  # [B, n, A]
        return twin_objective_loss(self.critic(inputs(batch["observation"], per_step_goal(batch, self.n_actions), plan)))

    def update(self, batch: TensorDict, train_actor: bool) -> dict[str, float]:
        critic_loss, mean_q = self.critic_loss(batch)
        optimize(self.critic_optimizer, critic_loss)
        metrics = {"critic_loss": critic_loss.item(), "mean_q": mean_q.item()}
        if train_actor:
            actor_loss = self.actor_loss(batch)
            optimize(self.policy_optimizer, actor_loss)
            metrics["actor_loss"] = actor_loss.item()
        self.soft_update_targets()
        return metrics

    def soft_update_targets(self) -> None:
        """Eqs. 6.8-6.10, after every training step."""
        soft_update(((self.critic_target, self.critic), (self.policy_target, self.policy)), self.tau)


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
