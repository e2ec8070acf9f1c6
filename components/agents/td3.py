"""TD3 as the thesis uses it (sections 6.4.1-6.4.4): `default` (n = 1), `AS` (n > 1) and `BN` (small z).

The pieces it is composed of live elsewhere: the networks (`components.networks`), the exploration
noise (`components.exploration`), the critic-target rule (`components.targets`), and the TD3 options, losses,
soft updates and episode-to-items bookkeeping that H-TD3 shares (`components.agents.common`).
"""

from __future__ import annotations

import copy

import torch
from tensordict import TensorDict
from torch import nn

from components.agents.common import (
    Learner,
    TD3Options,
    UpdateSchedule,
    check_policy_fits,
    inputs,
    learner_settings,
    optimize,
    per_step_goal,
    sequence_bootstrap,
    sequence_items,
    soft_update,
)
from components.exploration import BernoulliGaussianNoise
from components.registry import register
from components.targets import CriticTarget


class TD3Agent(Learner):
    """Twin critics on (state, goal, one action); a policy that plans n actions from a movement's first state."""

    MODULES = ("policy", "critic", "policy_target", "critic_target", "policy_optimizer", "critic_optimizer")

    def __init__(
        self,
        networks: dict,
        exploration: BernoulliGaussianNoise,
        target_rule: CriticTarget,
        n_actions: int,
        options: TD3Options,
        update_schedule: UpdateSchedule,
    ):
        super().__init__(exploration, target_rule, n_actions, options, update_schedule)
        self.policy: nn.Module = networks["policy"]
        check_policy_fits(self.policy, exploration)
        self.critic: nn.Module = networks["critic"]
        self.policy_target = copy.deepcopy(self.policy).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.policy_optimizer = options.make_optimizer(self.policy.parameters(), networks["policy_lr"])
        self.critic_optimizer = options.make_optimizer(self.critic.parameters(), networks["critic_lr"])

    # -- critic targets -------------------------------------------------------------------------------
    def bootstrap_values(self, observation, goal, plan_observation, position) -> torch.Tensor:
        """min_j Q'_j(s, g, v') with v' = element `position` of pi'(plan_observation, g) plus smoothing noise.

        For AS, the target action at an intermediate state is the element of the sequence that the target
        policy plans from the movement's first state (eqs. 6.16-6.17); for n = 1 this is pi'(s, g).
        """
        return sequence_bootstrap(
            self.policy_target,
            self.critic_target,
            self.options,
            self.smoothing_generator,
            observation,
            goal,
            plan_observation,
            position,
        )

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
        """Eq. 6.15 (Huber or MSE, `agent.critic_loss`): summed over the n steps of a movement."""
        q = self.critic(
            inputs(batch["observation"], per_step_goal(batch, self.n_actions), batch["action"])
        )  # [2, B, n]
        return self.options.critic_objective(q, self.critic_targets(batch))

    def actor_loss(self, batch: TensorDict) -> torch.Tensor:
        """Minus eq. 6.18: the critics' value (both or Q1) of the n planned steps at the real states."""
        plan = self.policy(inputs(batch["observation"][:, 0], batch["goal"]))  # [B, n, A]
        return self.options.actor_objective(
            self.critic(inputs(batch["observation"], per_step_goal(batch, self.n_actions), plan))
        )

    def update(self, batch: TensorDict, train_actor: bool) -> dict[str, float]:
        """One critic step, an actor step if `train_actor`, then the soft target update if `agent.target_update` says so."""
        critic_loss, mean_q = self.critic_loss(batch)
        optimize(self.critic_optimizer, critic_loss)
        metrics = {"critic_loss": critic_loss.item(), "mean_q": mean_q.item()}
        if train_actor:
            actor_loss = self.actor_loss(batch)
            optimize(self.policy_optimizer, actor_loss)
            metrics["actor_loss"] = actor_loss.item()
        if self.options.updates_targets(train_actor):
            self.soft_update_targets()
        return metrics

    def soft_update_targets(self) -> None:
        """Eqs. 6.8-6.10."""
        soft_update(((self.critic_target, self.critic), (self.policy_target, self.policy)), self.tau)


@register(
    "agent", "td3", "TD3 family of Chapter 6: default (n=1), AS (n>1), BN (small bottleneck, noise on z or actions)"
)
def make_td3(
    networks: dict,
    exploration: BernoulliGaussianNoise,
    target: CriticTarget,
    n: int,
    gamma: float,
    tau: float,
    target_smoothing_std: float,
    target_smoothing_noise: str,
    target_smoothing_clip: float,
    clip_smoothed_action: bool,
    huber_delta: float,
    critic_loss: str,
    actor_critics: str,
    actor_loss_reduction: str,
    target_update: str,
    optimizer: str,
    batch_size: int,
    critic_uses_per_item: float,
    actor_schedule: str,
    actor_first_round: int,
    schedule: str,
    update_every_steps: int,
    random_warmup_steps: int,
) -> TD3Agent:
    """The keys of conf/agent/td3.yaml (what each one is, and its thesis-code and TD3 values, are said there)."""
    keys = {key: value for key, value in locals().items() if key not in ("networks", "exploration", "target", "n")}
    return TD3Agent(networks, exploration, target, n, *learner_settings(keys))
