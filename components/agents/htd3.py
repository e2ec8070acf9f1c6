"""H-TD3 (section 6.4.5, eqs. 6.25-6.35): the BN policy sliced at its bottleneck into two chained TD3s.

- High level H: (s, g) -> z = `policy.high` (eqs. 6.22, 6.33), twin critics Q_H(s, g, z) (eq. 6.25), one
  step per movement with discount gamma_H = gamma^n; its reward is the movement's n rewards summed
  (undiscounted, facts file).
- Low level L: z -> v_0..v_{n-1} = `policy.decode` (eq. 6.35), twin critics on (s_i, g, v_i) exactly like AS
  (eqs. 6.28-6.31), trained on the z that was executed (the stored, possibly noisy z).

Exploration is BN's: noise on z (std 0.2) or on the actions (std 0.5), one level at a time (eqs. 6.23-6.24).
Both levels learn from the same replay items (one per movement) in the same update steps, with the same TD3
options (losses, smoothing, optimiser, target updates; `components.agents.config.HTD3Config`).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from components.agents.config import HTD3Config, TD3Config
from components.agents.learner import Learner, Step, check_policy_fits
from components.agents.losses import FusedSoftUpdate, HTD3Loss
from components.exploration import BernoulliGaussianNoise
from components.networks import Networks, TanhPolicy, TwinCritic
from components.registry import register
from components.targets import CriticTarget, NextStates


class HTD3Agent(Learner):
    """Two TD3s chained at z: own critics, target networks and optimisers per level; one policy network."""

    CRITIC_STEPS = (
        Step("value_loss", "critic_low_optimizer", "critic_loss_low", "mean_q_low"),  # eq. 6.28
        Step("value_loss_high", "critic_high_optimizer", "critic_loss_high", "mean_q_high"),  # eq. 6.25
    )
    ACTOR_STEPS = (
        Step("actor_loss_high", "policy_high_optimizer", "actor_loss_high"),  # eq. 6.32, theta_H only
        Step("actor_loss", "policy_low_optimizer", "actor_loss_low"),  # eq. 6.34, theta_L only
    )
    NETWORKS = ("policy", "critic_low", "critic_high", "policy_target", "critic_low_target", "critic_high_target")
    TARGETS = (
        ("policy_target", "policy"),
        ("critic_low_target", "critic_low"),
        ("critic_high_target", "critic_high"),
    )
    MODULES = (
        *NETWORKS,
        "policy_high_optimizer",
        "policy_low_optimizer",
        "critic_low_optimizer",
        "critic_high_optimizer",
    )
    # the low level's values also under the default agent's names, for dashboards that compare agents
    METRIC_ALIASES = {"critic_loss": "critic_loss_low", "mean_q": "mean_q_low", "actor_loss": "actor_loss_low"}

    def __init__(
        self,
        networks: Networks,
        exploration: BernoulliGaussianNoise,
        target_rule: CriticTarget,
        config: TD3Config,
        precision: str = "fp32",
    ):
        super().__init__(exploration, target_rule, config, networks.policy, precision)
        self.policy: TanhPolicy = networks.policy  # .high is pi_theta_H, .low (via .decode) is pi_theta_L
        if self.policy.bottleneck is None:
            raise ValueError(
                "network.name: H-TD3 slices the policy at its bottleneck z, which this network does not have (use mlp)"
            )
        check_policy_fits(self.policy, exploration)
        self.critic_low: TwinCritic = networks.critic
        self.critic_high: TwinCritic = networks.make_critic(self.policy.bottleneck)
        # pi_H then pi_L, one TorchRL module each, then the noise on z or on the actions (eqs. 6.23-6.24).
        self.actor = exploration.explorative(self.policy.halves(), self.policy.decode)
        self.loss_module = HTD3Loss(
            self.policy, self.critic_low, self.critic_high, config, target_rule, self.smoothing_generator
        )
        self.target_updater = FusedSoftUpdate(self.loss_module, tau=config.tau)  # eqs. 6.8-6.10 for both levels
        # One target copy of the policy holds both pi'_H (.high) and pi'_L (.low): eq. 6.10 per half.
        self.policy_target = self.loss_module.actor_target
        self.critic_low_target = self.loss_module.qvalue_target
        self.critic_high_target = self.loss_module.qvalue_high_target
        self.policy_high_optimizer = config.make_optimizer(self.policy.high.parameters(), networks.policy_lr)
        self.policy_low_optimizer = config.make_optimizer(self.policy.low.parameters(), networks.policy_lr)
        self.critic_low_optimizer = config.make_optimizer(self.critic_low.parameters(), networks.critic_lr)
        self.critic_high_optimizer = config.make_optimizer(self.critic_high.parameters(), networks.critic_lr)
        self.gamma_high = self.gamma**self.n_actions  # gamma_H = gamma^n: one high-level step lasts n low-level steps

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
        items = super().make_items(episode)
        with self.autocast():
            reward, alpha = self.high_level_steps(episode)
            # the state after each movement (eq. 6.26's s'), where z' = pi'_H(s', g) (eq. 6.27)
            after = NextStates(observation=episode["next_observation"][:, n - 1 :: n], goal=episode["goal"][:, ::n])
            rule, lmbda = self.target_rule, self.target_rule.lambdas(alpha)
            if rule.timing == "insertion":  # eq. 6.26 from the high level's target values at `after`
                next_value = self.loss_module.bootstrap_values_high(after)
                high = {"target": rule.targets(reward, next_value, lmbda, self.gamma_high)}
            else:
                high = rule.sample_time_fields(reward, lmbda, self.gamma_high, after)
        items["z"] = episode["z"][:, ::n].flatten(0, 1)
        items["high"] = TensorDict(
            {key: value.flatten(0, 1) for key, value in high.items()}, batch_size=items.batch_size
        )
        return items


@register(
    "agent",
    "htd3",
    "H-TD3: the BN policy sliced at z into two chained TD3s, critics Q_H(s, g, z) and Q_L(s_i, g, v_i) (6.4.5)",
)
def make_htd3(
    networks: Networks,
    exploration: BernoulliGaussianNoise,
    target: CriticTarget,
    config: HTD3Config,
    precision: str = "fp32",
) -> HTD3Agent:
    """The keys of conf/agent/td3.yaml, for both levels (conf/agent/htd3.yaml); `precision` is the run's (not an
    agent key)."""
    return HTD3Agent(networks, exploration, target, config, precision)
