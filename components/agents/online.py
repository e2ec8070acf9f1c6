"""Goal-free learners for worlds without a task, rewarded from outside the world (Chapter 4's intrinsic rewards):
TorchRL's `SACLoss` (stochastic, Haarnoja et al. 2018) and `TD3Loss` (deterministic, Fujimoto et al. 2018), each
with its paper's and TorchRL's sota-implementations' standard settings, as section 4.2.2 compares "stochastic, as
well as deterministic Reinforcement Learning algorithms".

They act on "observation" and learn from TorchRL transitions ("observation", "action", ("next", "observation"),
("next", "reward"), ("next", "terminated")). The Chapter 6 learners (components/agents/td3.py, htd3.py) learn from
movements, goals and the thesis's targets instead; `td3` here has the settings of their `preset=reference`.

One update, top to bottom, is `OnlineLearner.update`: the critic step, then (every step for SAC, every
`policy_delay`-th for TD3) the actor step (SAC: and the entropy temperature's), then the soft target update.
"""

from __future__ import annotations

import abc
import dataclasses

import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, NormalParamExtractor, TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.data import Bounded
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MLP, AdditiveGaussianModule, ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import LossModule, SACLoss, SoftUpdate, TD3Loss

from components.registry import register

OBSERVATION, ACTION = "observation", "action"


@dataclasses.dataclass(frozen=True)
class OnlineConfig:
    """One learner's settings (conf/learner/*.yaml). Defaults: SAC's (Haarnoja et al. 2018; TorchRL's sota SAC)."""

    hidden: tuple = (256, 256)  # actor and critic hidden layers (ReLU)
    lr: float = 3e-4  # Adam, every network (and SAC's temperature)
    gamma: float = 0.99
    tau: float = 0.005  # soft target update
    batch_size: int = 256
    buffer_size: int = 1_000_000  # transitions
    random_steps: int = 250  # control steps of uniform-random actions before the first update
    updates_per_step: int = 1  # gradient updates per control step of the N worlds
    policy_delay: int = 1  # actor (and target) update every policy_delay-th critic update: TD3 2
    exploration_std: float = 0.1  # TD3: N(0, std) on every action; SAC samples its own policy
    smoothing_std: float = 0.2  # TD3's target policy smoothing
    smoothing_clip: float = 0.5
    alpha_init: float = 1.0  # SAC's entropy temperature, tuned towards the target entropy -dim(A)

    def __post_init__(self):
        object.__setattr__(self, "hidden", tuple(self.hidden))  # YAML gives a list
        for key in ("lr", "tau", "alpha_init"):
            if not getattr(self, key) > 0:
                raise ValueError(f"learner.{key}: must be > 0, got {getattr(self, key)}")
        if not 0 <= self.gamma <= 1:
            raise ValueError(f"learner.gamma: a discount in [0, 1], got {self.gamma}")
        for key in ("batch_size", "buffer_size", "updates_per_step", "policy_delay"):
            if getattr(self, key) < 1:
                raise ValueError(f"learner.{key}: must be >= 1, got {getattr(self, key)}")
        if self.random_steps < 0:
            raise ValueError(f"learner.random_steps: must be >= 0, got {self.random_steps}")
        if not self.hidden or any(not isinstance(width, int) or width < 1 for width in self.hidden):
            raise ValueError(f"learner.hidden: needs one or more layer widths >= 1, got {list(self.hidden)}")


def critic(observation_dim: int, action_dim: int, hidden: tuple) -> ValueOperator:
    """Q(s, a): one MLP on [s, a], writing "state_action_value" (the losses make their twin copies)."""
    net = MLP(
        in_features=observation_dim + action_dim, out_features=1, num_cells=list(hidden), activation_class=nn.ReLU
    )
    return ValueOperator(net, in_keys=[OBSERVATION, ACTION])


class OnlineLearner(abc.ABC):
    """A TorchRL loss module with its optimisers and soft target update. `actor` acts greedily under
    ExplorationType.DETERMINISTIC and explores under RANDOM (SAC: its policy's sample; TD3: plus Gaussian noise)."""

    def __init__(self, config: OnlineConfig, actor: nn.Module, loss: LossModule, optimizers: dict[str, list]):
        self.config, self.actor, self.loss = config, actor, loss
        self.loss.make_value_estimator(gamma=config.gamma)  # TD(0) targets
        self.target_update = SoftUpdate(loss, tau=config.tau)
        self.optimizers = {name: torch.optim.Adam(params, lr=config.lr) for name, params in optimizers.items()}
        self.updates = 0

    @torch.no_grad()
    def act(self, observation: torch.Tensor, explore: bool) -> torch.Tensor:
        kind = ExplorationType.RANDOM if explore else ExplorationType.DETERMINISTIC
        with set_exploration_type(kind):
            return self.actor(TensorDict({OBSERVATION: observation}, batch_size=observation.shape[:1]))[ACTION]

    def step(self, optimizer: str, loss: torch.Tensor) -> None:
        self.optimizers[optimizer].zero_grad(set_to_none=True)
        loss.backward()
        self.optimizers[optimizer].step()

    @abc.abstractmethod
    def update(self, batch: TensorDict) -> dict[str, float]:
        """One update on a batch of transitions; its losses (and SAC's temperature and entropy) as floats."""

    def state_dict(self) -> dict:
        return {
            "loss": self.loss.state_dict(),
            "optimizers": {name: optimizer.state_dict() for name, optimizer in self.optimizers.items()},
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict) -> None:
        self.loss.load_state_dict(state["loss"])
        for name, optimizer in self.optimizers.items():
            optimizer.load_state_dict(state["optimizers"][name])
        self.updates = state["updates"]


class SACLearner(OnlineLearner):
    """Soft actor-critic: tanh-squashed Gaussian policy, twin Q, entropy temperature alpha tuned to -dim(A)."""

    def update(self, batch: TensorDict) -> dict[str, float]:
        # One backward of the sum, as TorchRL's sota SAC: the actor loss reads detached Q parameters and the
        # temperature's a detached log-prob, so each loss moves only its own parameters (one Adam is per parameter).
        losses = self.loss(batch)
        self.step("all", losses["loss_qvalue"] + losses["loss_actor"] + losses["loss_alpha"])
        self.target_update.step()
        self.updates += 1
        return {
            "loss_critic": losses["loss_qvalue"].item(),
            "loss_actor": losses["loss_actor"].item(),
            "alpha": losses["alpha"].item(),
            "entropy": losses["entropy"].item(),
        }


class TD3Learner(OnlineLearner):
    """TD3: twin Q with clipped double-Q targets and target policy smoothing; the actor and targets move every
    `policy_delay`-th update."""

    def update(self, batch: TensorDict) -> dict[str, float]:
        critic_loss, _ = self.loss.value_loss(batch)
        self.step("critic", critic_loss)
        metrics = {"loss_critic": critic_loss.item()}
        self.updates += 1
        if self.updates % self.config.policy_delay == 0:
            actor_loss, _ = self.loss.actor_loss(batch)
            self.step("actor", actor_loss)
            self.target_update.step()
            metrics["loss_actor"] = actor_loss.item()
        return metrics


def action_spec(action_dim: int) -> Bounded:
    return Bounded(-1.0, 1.0, shape=(action_dim,))


@register("learner", "sac", "SAC from TorchRL's SACLoss: stochastic policy, twin Q, tuned entropy (Ch. 4)")
def make_sac(config: OnlineConfig, observation_dim: int, action_dim: int) -> SACLearner:
    net = nn.Sequential(
        MLP(in_features=observation_dim, out_features=2 * action_dim, num_cells=list(config.hidden)),
        NormalParamExtractor(scale_mapping="biased_softplus_1.0", scale_lb=0.1),  # TorchRL's sota SAC
    )
    actor = ProbabilisticActor(
        TensorDictModule(net, in_keys=[OBSERVATION], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"],
        spec=action_spec(action_dim),
        distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        default_interaction_type=InteractionType.RANDOM,
    )
    loss = SACLoss(
        actor,
        critic(observation_dim, action_dim, config.hidden),
        num_qvalue_nets=2,
        loss_function="l2",
        alpha_init=config.alpha_init,
        action_spec=action_spec(action_dim),
    )
    return SACLearner(config, actor, loss, {"all": list(loss.parameters())})


@register("learner", "td3", "TD3 from TorchRL's TD3Loss, the Chapter 6 preset=reference settings (Ch. 4)")
def make_td3(config: OnlineConfig, observation_dim: int, action_dim: int) -> TD3Learner:
    policy = TensorDictModule(
        nn.Sequential(
            MLP(in_features=observation_dim, out_features=action_dim, num_cells=list(config.hidden)), nn.Tanh()
        ),
        in_keys=[OBSERVATION],
        out_keys=[ACTION],
    )
    noise = AdditiveGaussianModule(
        action_spec(action_dim), sigma_init=config.exploration_std, sigma_end=config.exploration_std
    )
    loss = TD3Loss(
        policy,
        critic(observation_dim, action_dim, config.hidden),
        action_spec=action_spec(action_dim),
        num_qvalue_nets=2,
        policy_noise=config.smoothing_std,
        noise_clip=config.smoothing_clip,
        loss_function="l2",
    )
    optimizers = {
        "critic": list(loss.qvalue_network_params.flatten_keys().values()),
        "actor": list(loss.actor_network_params.flatten_keys().values()),
    }
    return TD3Learner(config, TensorDictSequential(policy, noise), loss, optimizers)
