"""H-TD3 (section 6.4.5, eqs. 6.25-6.35): the BN policy sliced at its bottleneck into two chained TD3s.

- High level H: (s, g) -> z = `policy.high` (eqs. 6.22, 6.33), twin critics Q_H(s, g, z) (eq. 6.25), one
  step per movement with discount gamma_H = gamma^n; its reward is the movement's n rewards summed
  (undiscounted, facts file).
- Low level L: z -> v_0..v_{n-1} = `policy.decode` (eq. 6.35), twin critics on (s_i, g, v_i) exactly like AS
  (eqs. 6.28-6.31), trained on the z that was executed (the stored, possibly noisy z).

Exploration is BN's: noise on z (std 0.2) or on the actions (std 0.5), one level at a time (eqs. 6.23-6.24).
Both levels learn from the same replay items (one per movement) in the same update steps, with the same TD3
options (losses, smoothing, optimiser, target updates; `components.agents.common.TD3Options`).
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
    twin_min,
)
from components.exploration import BernoulliGaussianNoise
from components.registry import register
from components.targets import CriticTarget


class HTD3Agent(Learner):
    """Two TD3s chained at z: own critics, target networks and optimisers per level; one policy network."""

    MODULES = (
        "policy",
        "critic_low",
        "critic_high",
        "policy_target",
        "critic_low_target",
        "critic_high_target",
        "policy_high_optimizer",
        "policy_low_optimizer",
        "critic_low_optimizer",
        "critic_high_optimizer",
    )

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
        self.policy: nn.Module = networks["policy"]  # .high is pi_theta_H, .low (via .decode) is pi_theta_L
        if self.policy.bottleneck is None:
            raise ValueError(
                "network.name: H-TD3 slices the policy at its bottleneck z, which this network does not have (use mlp)"
            )
        check_policy_fits(self.policy, exploration)
        self.critic_low: nn.Module = networks["critic"]
        self.critic_high: nn.Module = networks["make_critic"](self.policy.bottleneck)
        # One target copy of the policy holds both pi'_H (.high) and pi'_L (.low): eq. 6.10 per half.
        self.policy_target = copy.deepcopy(self.policy).requires_grad_(False)
        self.critic_low_target = copy.deepcopy(self.critic_low).requires_grad_(False)
        self.critic_high_target = copy.deepcopy(self.critic_high).requires_grad_(False)
        self.policy_high_optimizer = options.make_optimizer(self.policy.high.parameters(), networks["policy_lr"])
        self.policy_low_optimizer = options.make_optimizer(self.policy.low.parameters(), networks["policy_lr"])
        self.critic_low_optimizer = options.make_optimizer(self.critic_low.parameters(), networks["critic_lr"])
        self.critic_high_optimizer = options.make_optimizer(self.critic_high.parameters(), networks["critic_lr"])
        self.gamma_high = self.gamma**n_actions  # gamma_H = gamma^n: one high-level step lasts n low-level steps

    # -- critic targets -------------------------------------------------------------------------------
    def bootstrap_values(self, observation, goal, plan_observation, position) -> torch.Tensor:
        """Low level, eqs. 6.29-6.31: min_j Q'_L,j(s_{i+1}, g, v'_{i+1}), v' = pi'_L(pi'_H(plan_observation, g)).

        As in AS, the target action at an intermediate state is the element of the sequence planned from
        the movement's first state; at a movement boundary it is element 0 of a new plan.
        """
        return sequence_bootstrap(
            self.policy_target,
            self.critic_low_target,
            self.options,
            self.smoothing_generator,
            observation,
            goal,
            plan_observation,
            position,
        )

    @torch.no_grad()
    def bootstrap_values_high(self, observation, goal) -> torch.Tensor:
        """High level, eqs. 6.26-6.27: min_j Q'_H,j(s', g, z') with z' = pi'_H(s', g) plus target smoothing."""
        z = self.options.smoothed(self.policy_target.high(inputs(observation, goal)), self.smoothing_generator)
        return twin_min(self.critic_high_target, inputs(observation, goal, z))

    def high_level_steps(self, episode: TensorDict) -> tuple[torch.Tensor, torch.Tensor]:
        """Per movement [N, M]: the high-level reward and alpha_H of eq. 6.26.

        The reward is the undiscounted sum of the movement's n rewards. alpha_H = alpha_z * min_k alpha_k
        (facts file): alpha_z is 1 when the noise went on z, and alpha_k is the target rule's alpha of the
        executed step k, whose noise for noise on z is its deviation from the greedy action. So the high
        level bootstraps after its own exploration only; noise on the actions is, from its point of view,
        a stochastic world that ada-step accumulates through.
        """
        n = self.n_actions
        reward = episode["reward"].unflatten(1, (-1, n)).sum(-1)
        step_alpha = self.target_rule.alphas(episode["explored"], episode["noise_norm"]).unflatten(1, (-1, n))
        alpha = episode["on_z"][:, ::n].to(torch.float32) * step_alpha.min(-1).values
        return reward, alpha

    def make_items(self, episode: TensorDict) -> TensorDict:
        """Replay items, one per movement: the low level's n steps as in AS, plus the executed z and the high
        level's recursion (eq. 6.26 with the target rule's timing, flag and alpha) under "high"."""
        n = self.n_actions
        items = sequence_items(episode, n, self.target_rule, self.gamma, self.bootstrap_values)
        reward, alpha = self.high_level_steps(episode)
        high = self.target_rule.item_fields(
            reward,
            self.target_rule.lambdas_from_alphas(alpha),
            self.gamma_high,
            self.bootstrap_values_high,
            episode["goal"][:, ::n],
            observation=episode["next_observation"][:, n - 1 :: n],  # the state after each movement
        )
        items["z"] = episode["z"][:, ::n].flatten(0, 1)
        items["high"] = TensorDict(
            {key: value.flatten(0, 1) for key, value in high.items()}, batch_size=items.batch_size
        )
        return items

    def critic_targets(self, batch: TensorDict) -> torch.Tensor:
        """Low level [B, n]: stored at insertion, or eq. 6.29 re-evaluated with today's target networks."""
        return self.target_rule.item_targets(batch, self.bootstrap_values, per_step_goal(batch, self.n_actions))

    def critic_targets_high(self, batch: TensorDict) -> torch.Tensor:
        """High level [B]: stored at insertion, or eq. 6.26 re-evaluated with today's target networks."""
        return self.target_rule.item_targets(batch["high"], self.bootstrap_values_high, batch["goal"])

    # -- updates ----------------------------------------------------------------------------------------
    def critic_loss(self, batch: TensorDict) -> tuple[torch.Tensor, torch.Tensor]:
        """Low level, eq. 6.28 (Huber or MSE): Q_L(s_i, g, v_i) over the n executed steps."""
        q = self.critic_low(
            inputs(batch["observation"], per_step_goal(batch, self.n_actions), batch["action"])
        )  # [2, B, n]
        return self.options.critic_objective(q, self.critic_targets(batch))

    def critic_loss_high(self, batch: TensorDict) -> tuple[torch.Tensor, torch.Tensor]:
        """High level, eq. 6.25 (Huber or MSE): Q_H(s_0, g, z) with the executed z."""
        q = self.critic_high(inputs(batch["observation"][:, 0], batch["goal"], batch["z"]))  # [2, B]
        return self.options.critic_objective(q[..., None], self.critic_targets_high(batch)[..., None])

    def actor_loss_high(self, batch: TensorDict) -> torch.Tensor:
        """Minus eq. 6.32 with z = pi_H(s_0, g) (eq. 6.33); only theta_H is stepped with it."""
        observation, goal = batch["observation"][:, 0], batch["goal"]
        z = self.policy.high(inputs(observation, goal))
        return self.options.actor_objective(self.critic_high(inputs(observation, goal, z))[..., None])

    def actor_loss_low(self, batch: TensorDict) -> torch.Tensor:
        """Minus eq. 6.34 with v = pi_L(z) (eq. 6.35) for the stored z, at the real intermediate states s_i
        (as eq. 6.18 for AS); z is data here, so the gradient reaches theta_L only."""
        plan = self.policy.decode(batch["z"])  # [B, n, A]
        return self.options.actor_objective(
            self.critic_low(inputs(batch["observation"], per_step_goal(batch, self.n_actions), plan))
        )

    def update(self, batch: TensorDict, train_actor: bool) -> dict[str, float]:
        """One TD3 step of each level, then the soft target updates of both if `agent.target_update` says so.
        `critic_loss`, `mean_q` and `actor_loss` repeat the low level's values under the default agent's names,
        for dashboards that compare agents."""
        critic_loss_low, mean_q_low = self.critic_loss(batch)
        optimize(self.critic_low_optimizer, critic_loss_low)
        critic_loss_high, mean_q_high = self.critic_loss_high(batch)
        optimize(self.critic_high_optimizer, critic_loss_high)
        metrics = {
            "critic_loss_low": critic_loss_low.item(),
            "critic_loss_high": critic_loss_high.item(),
            "mean_q_low": mean_q_low.item(),
            "mean_q_high": mean_q_high.item(),
        }
        if train_actor:
            actor_loss_high = self.actor_loss_high(batch)
            optimize(self.policy_high_optimizer, actor_loss_high)
            actor_loss_low = self.actor_loss_low(batch)
            optimize(self.policy_low_optimizer, actor_loss_low)
            metrics.update(actor_loss_high=actor_loss_high.item(), actor_loss_low=actor_loss_low.item())
        if self.options.updates_targets(train_actor):
            self.soft_update_targets()
        metrics.update(
            {
                name: metrics[f"{name}_low"]
                for name in ("critic_loss", "mean_q", "actor_loss")
                if f"{name}_low" in metrics
            }
        )
        return metrics

    def soft_update_targets(self) -> None:
        """Eqs. 6.8-6.10 for both levels."""
        pairs = (
            (self.critic_low_target, self.critic_low),
            (self.critic_high_target, self.critic_high),
            (self.policy_target, self.policy),
        )
        soft_update(pairs, self.tau)


@register(
    "agent",
    "htd3",
    "H-TD3: the BN policy sliced at z into two chained TD3s, critics Q_H(s, g, z) and Q_L(s_i, g, v_i) (6.4.5)",
)
def make_htd3(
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
) -> HTD3Agent:
    """The keys of conf/agent/td3.yaml, for both levels (conf/agent/htd3.yaml)."""
    keys = {key: value for key, value in locals().items() if key not in ("networks", "exploration", "target", "n")}
    return HTD3Agent(networks, exploration, target, n, *learner_settings(keys))
