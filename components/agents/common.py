"""TD3 building blocks (section 6.4.1) shared by `TD3Agent` (default, AS, BN) and `HTD3Agent` (two chained TD3s).

A movement is one policy call: n actions planned from its first state.  Episodes arrive as [N, T] steps
and leave as [N * T/n] replay items of n steps each.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable

import torch
from tensordict import TensorDict
from torch import nn
from torchrl.envs.utils import ExplorationType, set_exploration_type

from components.exploration import BernoulliGaussianNoise, normal, truncated_normal
from components.networks import GOAL, OBSERVATION, PRECISIONS, forward_precision
from components.optimizers import check_optimizer, make_optimizer
from components.targets import CriticTarget

ACTOR_SCHEDULES = ("every_other_round", "every_other_update", "td3_policy_delay")
SCHEDULES = ("rounds", "interleaved")
SMOOTHING_NOISES = ("truncated_normal", "clipped_normal")
CRITIC_LOSSES = ("huber", "mse")
ACTOR_CRITICS = ("mean", "q1")
REDUCTIONS = ("mean", "sum")
TARGET_UPDATES = ("every_step", "actor_steps")
# A run's seed s seeds the network initialisation; these streams get s + their offset (the buffer's: s + 3,
# `platform.train.BUFFER_SEED_OFFSET`), so no two of them draw the same numbers.
EXPLORATION_SEED_OFFSET = 1
SMOOTHING_SEED_OFFSET = 2


def check_choice(key: str, value, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{key}: {value!r} is not one of {', '.join(allowed)}")


def check_at_least(key: str, value, lowest) -> None:
    if value < lowest:
        raise ValueError(f"{key}: must be >= {lowest}, got {value}")


def inputs(observation: torch.Tensor, goal: torch.Tensor, *rest: torch.Tensor) -> torch.Tensor:
    return torch.cat([observation, goal, *rest], dim=-1)


@dataclasses.dataclass(frozen=True)
class UpdateSchedule:
    """When updates happen and which of them train the actor (facts file, "Training schedule").

    `schedule`: `rounds` (the thesis: collect one round of num_envs episodes, then all its updates) or
    `interleaved` (TD3: updates after every `update_every_steps` control steps of the world batch). Both keep the
    replay ratio `critic_uses_per_item`. The actor takes no step in rounds before `actor_first_round` (a round is
    num_envs episodes); from there it trains in every other round (the thesis), or every other update from the
    first (`every_other_update`: updates 0, 2, 4, ...) or from the second (`td3_policy_delay`: 1, 3, 5, ..., TD3).
    The first `random_warmup_steps` control steps act uniformly at random. The training loop reads these.
    """

    batch_size: int
    critic_uses_per_item: float
    actor_schedule: str
    actor_first_round: int
    schedule: str
    update_every_steps: int
    random_warmup_steps: int

    def __post_init__(self):
        check_choice("agent.actor_schedule", self.actor_schedule, ACTOR_SCHEDULES)
        check_choice("agent.schedule", self.schedule, SCHEDULES)
        check_at_least("agent.batch_size", self.batch_size, 1)
        check_at_least("agent.actor_first_round", self.actor_first_round, 0)
        check_at_least("agent.update_every_steps", self.update_every_steps, 1)
        check_at_least("agent.random_warmup_steps", self.random_warmup_steps, 0)
        if not self.critic_uses_per_item > 0:
            raise ValueError(f"agent.critic_uses_per_item: must be > 0, got {self.critic_uses_per_item}")

    def updates_due(self, items_collected: int, updates_done: int) -> int:
        """Critic steps until every item collected so far has been used `critic_uses_per_item` times on average."""
        return max(0, math.ceil(self.critic_uses_per_item * items_collected / self.batch_size) - updates_done)

    def trains_actor(self, round_index: int, update_index: int) -> bool:
        """The thesis trains the actor in every other round (about 4 uses per item), TD3 in every other update;
        neither before round `actor_first_round`. The thesis code's rounds count from 1 and train the actor when
        round % 2 == 0: 0-based rounds 1, 3, 5, ..., which is `actor_first_round` 1 (facts file)."""
        if round_index < self.actor_first_round:
            return False
        if self.actor_schedule == "every_other_round":
            return (round_index - self.actor_first_round) % 2 == 0
        # TD3's code (Fujimoto et al. 2018) and SB3 count updates from 1 and train the actor when the count is even:
        # 0-based updates 1, 3, 5, ..., so the first actor step sees a critic that has taken one step already.
        return update_index % 2 == (1 if self.actor_schedule == "td3_policy_delay" else 0)


@dataclasses.dataclass(frozen=True)
class TD3Options:
    """The TD3 choices that the default agent and both levels of H-TD3 share (conf/agent/td3.yaml says each one's
    thesis-code and TD3-paper values). Eq. numbers: 6.8-6.10 (targets), 6.11/6.18 (actor), 6.13/6.15 (critic)."""

    gamma: float
    tau: float
    target_smoothing_std: float
    target_smoothing_noise: str
    target_smoothing_clip: float
    clip_smoothed_action: bool
    huber_delta: float
    critic_loss: str
    actor_critics: str
    actor_loss_reduction: str
    target_update: str
    optimizer: str

    def __post_init__(self):
        check_choice("agent.target_smoothing_noise", self.target_smoothing_noise, SMOOTHING_NOISES)
        check_choice("agent.critic_loss", self.critic_loss, CRITIC_LOSSES)
        check_choice("agent.actor_critics", self.actor_critics, ACTOR_CRITICS)
        check_choice("agent.actor_loss_reduction", self.actor_loss_reduction, REDUCTIONS)
        check_choice("agent.target_update", self.target_update, TARGET_UPDATES)
        check_optimizer(self.optimizer)
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"agent.gamma: a discount must be in [0, 1], got {self.gamma}")
        if not 0.0 < self.tau <= 1.0:
            raise ValueError(f"agent.tau: must be in (0, 1], got {self.tau}")
        for key in ("target_smoothing_std", "target_smoothing_clip", "huber_delta"):
            check_at_least(f"agent.{key}", getattr(self, key), 0.0)

    def smoothing_noise(self, shape: torch.Size, generator: torch.Generator) -> torch.Tensor:
        """TD3's target policy smoothing noise (eqs. 6.13, 6.16): truncated at 2 std (the thesis code's TensorFlow
        truncated_normal) or N(0, std) clipped at +-`target_smoothing_clip` (TD3)."""
        if self.target_smoothing_noise == "truncated_normal":
            return truncated_normal(shape, self.target_smoothing_std, generator)
        return normal(shape, self.target_smoothing_std, generator).clamp(
            -self.target_smoothing_clip, self.target_smoothing_clip
        )

    def smooth(self, action: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """a' + noise, the sum clipped to [-1, 1] only with `clip_smoothed_action` (TD3 clips, the thesis code does
        not)."""
        action = action + noise
        return action.clamp(-1.0, 1.0) if self.clip_smoothed_action else action

    def critic_objective(self, q: torch.Tensor, target: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Eqs. 6.15, 6.25, 6.28 for q [2, B, n] against targets [B, n], summed over the n steps of a movement.

        `huber` (the thesis code): Huber with `huber_delta`, averaged over the batch and the two critics.
        `mse` (Fujimoto et al. 2018, SB3): squared error averaged over the batch, summed over the two critics.
        Also returns mean Q for the logs."""
        if self.critic_loss == "huber":
            loss = (
                nn.functional.huber_loss(q, target.expand_as(q), reduction="none", delta=self.huber_delta)
                .sum(-1)
                .mean()
            )
        else:
            loss = (q - target).square().sum(-1).mean(-1).sum(0)
        return loss, q.detach().mean()

    def actor_objective(self, q: torch.Tensor) -> torch.Tensor:
        """Minus eqs. 6.11, 6.18, 6.32, 6.34 for q [2, B, n]: the mean of both critics (the thesis) or Q1 only (TD3),
        summed over the n planned steps, then averaged (TD3) or summed (the thesis code) over the batch."""
        value = (q.mean(0) if self.actor_critics == "mean" else q[0]).sum(-1)
        return -(value.mean() if self.actor_loss_reduction == "mean" else value.sum())

    def make_optimizer(self, params: Iterable, lr: float) -> torch.optim.Optimizer:
        return make_optimizer(self.optimizer, params, lr)

    def updates_targets(self, train_actor: bool) -> bool:
        """Soft target updates (eqs. 6.8-6.10) after every update (the thesis code) or after actor updates only
        (TD3)."""
        return self.target_update == "every_step" or train_actor


@dataclasses.dataclass(frozen=True)
class TD3Config(TD3Options, UpdateSchedule):
    """The keys of an agent of the TD3 family (conf/agent/td3.yaml, which says each one's thesis-code and TD3
    values): the TD3 options, the update schedule, and `n`, the actions planned per movement (1: `default`, more:
    AS, eq. 6.14). The factory takes this, and `platform.build` checks the YAML's keys and types against it."""

    n: int

    def __post_init__(self):
        check_at_least("agent.n", self.n, 1)
        TD3Options.__post_init__(self)
        UpdateSchedule.__post_init__(self)


@dataclasses.dataclass(frozen=True)
class HTD3Config(TD3Config):
    """H-TD3's keys (conf/agent/htd3.yaml): those of TD3, each for both levels; `n` is one high-level step's actions,
    and the high level's discount is gamma^n."""


def plan_element(plan: torch.Tensor, position: torch.Tensor) -> torch.Tensor:
    """Element `position` [...] of each planned sequence [..., n, A] -> [..., A].

    The AS target action (eqs. 6.16-6.17, 6.29-6.31): at an intermediate state, the element of the
    sequence that the target policy planned from the movement's first state.
    """
    return plan.gather(-2, position[..., None, None].expand(*position.shape, 1, plan.shape[-1])).squeeze(-2)


def next_plan_points(episode: TensorDict, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Per step t of [N, T] episodes: the state whose plan holds the action after step t, and its position there.

    The state after step t continues the movement that started at its first state, or starts movement
    (t+1)/n itself (position 0) when t ends a movement; after the episode's last step that is the final state.
    """
    steps, device = episode["reward"].shape[1], episode["reward"].device
    movement_start = torch.arange(steps, device=device) // n * n
    next_start = torch.cat([movement_start[1:], torch.tensor([steps], device=device)])
    next_position = torch.arange(1, steps + 1, device=device) % n
    observations_with_last = torch.cat([episode["observation"], episode["next_observation"][:, -1:]], dim=1)
    return observations_with_last[:, next_start], next_position


def sequence_items(episode: TensorDict, n: int, target_rule: CriticTarget, gamma: float, bootstrap) -> TensorDict:
    """Replay items of the per-step critics Q(s_i, g, v_i): one per movement, [N * T/n] items of n steps.

    The recursion runs over the flattened episode (the sequences laid end to end); `bootstrap` is
    the loss module's `bootstrap_values` with the target networks of this moment.
    """
    num_envs = episode.batch_size[0]
    plan_observation, position = next_plan_points(episode, n)
    lmbda = target_rule.lambdas(episode["explored"], episode["noise_norm"])
    fields = target_rule.item_fields(
        episode["reward"],
        lmbda,
        gamma,
        bootstrap,
        episode["goal"],
        observation=episode["next_observation"],
        plan_observation=plan_observation,
        position=position.expand(num_envs, -1),
    )
    per_step = TensorDict(
        {"observation": episode["observation"], "action": episode["action"], "goal": episode["goal"], **fields},
        batch_size=episode.batch_size,
    )
    movements = per_step.reshape(-1, n)
    items = movements.exclude("goal")
    items.batch_size = movements.batch_size[:1]
    items["goal"] = movements["goal"][:, 0]
    return items


def per_step_goal(batch: TensorDict, n: int) -> torch.Tensor:
    """The movement's goal [B, G] repeated over its n steps [B, n, G]."""
    return batch["goal"][:, None].expand(-1, n, -1)


def with_aliases(metrics: dict, aliases: dict[str, str]) -> dict:
    return {**metrics, **{alias: metrics[name] for alias, name in aliases.items() if name in metrics}}


def optimize(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
    """One step on `optimizer`'s parameters only. Backpropagating to those alone skips, for an actor loss,
    the critic's weight gradients, which would be computed and thrown away (actor steps ~10% faster)."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward(inputs=[p for group in optimizer.param_groups for p in group["params"]])
    optimizer.step()


@dataclasses.dataclass(frozen=True)
class Step:
    """One optimiser step of an update: the loss module's method `loss`, the agent's optimiser `optimizer` over the
    parameters that loss moves, and the names its loss (and mean Q, for a critic) are logged under."""

    loss: str
    optimizer: str
    metric: str
    mean_q_metric: str | None = None


def clone_tensors(state):
    if isinstance(state, torch.Tensor):
        return state.clone()
    if isinstance(state, dict):
        return {key: clone_tensors(value) for key, value in state.items()}
    if isinstance(state, list):
        return [clone_tensors(value) for value in state]
    return state


class Checkpointed:
    """state_dict / load_state_dict over the agent's `MODULES` (networks, optimisers) and its random generators."""

    MODULES: tuple[str, ...] = ()

    def _generators(self) -> dict[str, torch.Generator]:
        return {"exploration_generator": self.exploration.generator, "smoothing_generator": self.smoothing_generator}

    def state_dict(self) -> dict:
        return {
            # copies: a stacked learner's tensors are views of the whole stack, which torch.save would write out
            **{name: clone_tensors(getattr(self, name).state_dict()) for name in self.MODULES},
            **{name: g.get_state() for name, g in self._generators().items()},
        }

    def load_state_dict(self, state: dict, generators: bool = True) -> None:
        """`generators=False` restores the networks and optimisers only: a state written on another device
        type, whose generators (CPU Mersenne Twister, CUDA Philox) do not fit these, still films."""
        for name in self.MODULES:
            getattr(self, name).load_state_dict(state[name])
        for name, generator in self._generators().items() if generators else ():
            generator.set_state(state[name])


class Learner(Checkpointed):
    """What TD3 and H-TD3 share: the config, the exploration, the target rule, and what the training loop needs
    from an agent (`platform.train.Agent`).

    An agent declares its update as data, which `update` runs and `components.agents.stacked` runs for K learners
    at once: `CRITIC_STEPS` and `ACTOR_STEPS` in order, the modules that hold parameters (`NETWORKS`), and the
    (target, source) pairs of the soft target update (`TARGETS`).

    The networks, their targets and optimisers live on `device` (the policy's); so does the target smoothing's
    generator, which the updates draw from. The exploration draws on the CPU when acting (`BernoulliGaussianNoise`).
    `precision` is the networks' forward passes' (`components.networks.forward_precision`)."""

    CRITIC_STEPS: tuple[Step, ...] = ()
    ACTOR_STEPS: tuple[Step, ...] = ()
    NETWORKS: tuple[str, ...] = ()
    TARGETS: tuple[tuple[str, str], ...] = ()
    # metrics repeated under other names (H-TD3 logs its low level's values under the default agent's names too)
    METRIC_ALIASES: dict[str, str] = {}

    def __init__(
        self,
        exploration: BernoulliGaussianNoise,
        target_rule: CriticTarget,
        config: TD3Config,
        policy: nn.Module,
        precision: str,
    ):
        check_choice("precision", precision, PRECISIONS)
        self.exploration, self.target_rule, self.config = exploration, target_rule, config
        self.n_actions, self.gamma, self.tau = config.n, config.gamma, config.tau
        self.batch_size, self.schedule = config.batch_size, config.schedule
        self.update_every_steps, self.random_warmup_steps = config.update_every_steps, config.random_warmup_steps
        self.updates_due, self.trains_actor = config.updates_due, config.trains_actor
        self.device, self.precision = next(policy.parameters()).device, precision
        self.smoothing_generator = torch.Generator(device=self.device)

    def autocast(self):
        """The context of the networks' forward passes under this run's `precision`."""
        return forward_precision(self.device, self.precision)

    def seed(self, seed: int) -> None:
        self.exploration.seed(seed + EXPLORATION_SEED_OFFSET)
        self.smoothing_generator.manual_seed(seed + SMOOTHING_SEED_OFFSET)

    def steps(self, train_actor: bool) -> tuple[Step, ...]:
        return self.CRITIC_STEPS + (self.ACTOR_STEPS if train_actor else ())

    def update(self, batch: TensorDict, train_actor: bool) -> dict[str, torch.Tensor]:
        """One update: each critic step, each actor step if `train_actor` (every loss is computed after the step
        before it), then the soft target update (eqs. 6.8-6.10) if `agent.target_update` says so. The smoothing
        noise of sample-time targets is drawn first, from this learner's generator."""
        batch = self.loss_module.with_smoothing_noise(batch)
        metrics = {}
        for step in self.steps(train_actor):
            with self.autocast():
                loss, metadata = getattr(self.loss_module, step.loss)(batch)
            optimize(getattr(self, step.optimizer), loss)
            metrics[step.metric] = loss.detach()  # on the device: reading it would wait for the device
            if step.mean_q_metric:
                metrics[step.mean_q_metric] = metadata["mean_q"]
        if self.config.updates_targets(train_actor):
            self.target_updater.step()
        return with_aliases(metrics, self.METRIC_ALIASES)

    @torch.no_grad()
    def act(self, observation: torch.Tensor, goal: torch.Tensor, explore: bool) -> TensorDict:
        """One movement per env: the exploring policy `actor` (TorchRL's policy, then eq. 6.19's noise) on
        "observation" and "goal"; greedy under `explore=False`. Gives [N, n, A] actions, the noise facts the
        targets need, and the greedy plan's output-layer pre-activation "pre_tanh" [N, n, A] (H-TD3: the low
        level's). The observation and goal go to the networks' device in one copy, the plan comes back to the CPU,
        where the worlds are."""
        tensordict = TensorDict({OBSERVATION: observation, GOAL: goal}, batch_size=observation.shape[:1])
        tensordict = tensordict.to(self.device)
        exploration_type = ExplorationType.RANDOM if explore else ExplorationType.DETERMINISTIC
        with set_exploration_type(exploration_type), self.autocast():
            # `actor`'s modules in its order, without TensorDictSequential's per-call key selection (about 50 us of
            # a 40-world call): the same tensordict out
            for module in self.actor.module:
                tensordict = module(tensordict)
        return tensordict.to("cpu")


def check_policy_fits(policy, exploration: BernoulliGaussianNoise) -> None:
    """Noise on z (BN, H-TD3) needs a bottleneck z; a plain policy has none."""
    if policy.bottleneck is None and exploration.p_noise_on_z > 0:
        raise ValueError(
            f"exploration.p_noise_on_z: {exploration.p_noise_on_z} puts noise on a bottleneck z, "
            "which a policy without one (network=plain, shallow) does not have"
        )
