"""TD3 as the thesis uses it (sections 6.4.1-6.4.4): `default` (n = 1), `AS` (n > 1) and `BN` (small z).

The pieces it is composed of live elsewhere, all TorchRL objects but the config: the networks
(`components.networks`), the exploration noise (`components.exploration`), the critic-target rule and its value
estimator (`components.targets`), the losses with their target parameters (`components.agents.losses`); and, shared
with H-TD3, the config (`components.agents.config`) and the learner base with the replay items
(`components.agents.learner`).
"""

from __future__ import annotations

from components.agents.config import TD3Config
from components.agents.learner import Learner, Step, check_policy_fits
from components.agents.losses import FusedSoftUpdate, SequenceTD3Loss
from components.exploration import BernoulliGaussianNoise
from components.networks import Networks, TanhPolicy, TwinCritic
from components.registry import register
from components.targets import CriticTarget


class TD3Agent(Learner):
    """Twin critics on (state, goal, one action); a policy that plans n actions from a movement's first state.

    TorchRL objects: the policy and critics (`components.networks`), the exploring policy `actor`
    (TensorDictSequential(policy, BernoulliGaussianNoise)), the losses `loss_module` (`SequenceTD3Loss`, holding
    the target parameters) and `target_updater` (TorchRL's `SoftUpdate`, fused)."""

    CRITIC_STEPS = (Step("value_loss", "critic_optimizer", "critic_loss", "mean_q"),)  # eq. 6.15
    ACTOR_STEPS = (Step("actor_loss", "policy_optimizer", "actor_loss"),)  # eq. 6.18
    NETWORKS = ("policy", "critic", "policy_target", "critic_target")
    TARGETS = (("policy_target", "policy"), ("critic_target", "critic"))
    MODULES = (*NETWORKS, "policy_optimizer", "critic_optimizer")

    def __init__(
        self,
        networks: Networks,
        exploration: BernoulliGaussianNoise,
        target_rule: CriticTarget,
        config: TD3Config,
        precision: str = "fp32",
    ):
        super().__init__(exploration, target_rule, config, networks.policy, precision)
        self.policy: TanhPolicy = networks.policy
        check_policy_fits(self.policy, exploration)
        self.critic: TwinCritic = networks.critic
        self.actor = exploration.explorative(self.policy, self.policy.decode)
        self.loss_module = SequenceTD3Loss(self.policy, self.critic, config, target_rule, self.smoothing_generator)
        self.target_updater = FusedSoftUpdate(self.loss_module, tau=config.tau)  # eqs. 6.8-6.10
        self.policy_target, self.critic_target = self.loss_module.actor_target, self.loss_module.qvalue_target
        self.policy_optimizer = config.make_optimizer(self.policy.parameters(), networks.policy_lr)
        self.critic_optimizer = config.make_optimizer(self.critic.parameters(), networks.critic_lr)


@register(
    "agent", "td3", "TD3 family of Chapter 6: default (n=1), AS (n>1), BN (small bottleneck, noise on z or actions)"
)
def make_td3(
    networks: Networks,
    exploration: BernoulliGaussianNoise,
    target: CriticTarget,
    config: TD3Config,
    precision: str = "fp32",
) -> TD3Agent:
    """The keys of conf/agent/td3.yaml (what each one is, and its thesis-code and TD3 values, are said there);
    `precision` is the run's (not an agent key)."""
    return TD3Agent(networks, exploration, target, config, precision)
