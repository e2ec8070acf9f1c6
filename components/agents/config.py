"""The keys of an agent of the TD3 family (conf/agent/td3.yaml), as the typed config its factory takes.

`platform.build` checks the YAML's keys and types against these fields before anything runs; each field's
comment says what it is, the thesis code's value (the default of conf/agent/td3.yaml, facts file) and TD3's
(Fujimoto et al. 2018, SB3). Checks only: the maths the options choose between is in `components.agents.losses`.
"""

from __future__ import annotations

import dataclasses
import math

from components.optimizers import check_optimizer, make_optimizer

ACTOR_SCHEDULES = ("every_other_round", "every_other_update", "td3_policy_delay")
SCHEDULES = ("rounds", "interleaved")
SMOOTHING_NOISES = ("truncated_normal", "clipped_normal")
CRITIC_LOSSES = ("huber", "mse")
ACTOR_CRITICS = ("mean", "q1")
REDUCTIONS = ("mean", "sum")
TARGET_UPDATES = ("every_step", "actor_steps")


def check_choice(key: str, value, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{key}: {value!r} is not one of {', '.join(allowed)}")


def check_at_least(key: str, value, lowest) -> None:
    if value < lowest:
        raise ValueError(f"{key}: must be >= {lowest}, got {value}")


@dataclasses.dataclass(frozen=True)
class UpdateSchedule:
    """When updates happen and which of them train the actor (facts file, "Training schedule"); the training loop
    reads these. Both schedules keep the replay ratio `critic_uses_per_item`."""

    batch_size: int  # items per update; thesis 256, TD3 256
    critic_uses_per_item: float  # critic steps until n_updates * batch_size / items collected >= this; thesis 8
    # every_other_round (thesis: the actor trains in every other round, about 4 uses per item); every_other_update
    # (updates 0, 2, 4, ...); td3_policy_delay (updates 1, 3, 5, ...: TD3's code and SB3, policy delay 2)
    actor_schedule: str
    actor_first_round: int  # no actor step in rounds before this one (a round is num_envs episodes); thesis 1, TD3 0
    # rounds (thesis: collect one round of num_envs episodes, then all its updates) or interleaved (TD3: updates
    # after every `update_every_steps` control steps of the world batch)
    schedule: str
    update_every_steps: int  # interleaved only: control steps of the world batch between update bursts
    random_warmup_steps: int  # uniform-random actions for the first K control steps; thesis 0, TD3 10000 env steps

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
    """The TD3 choices that the default agent and both levels of H-TD3 share. Eq. numbers: 6.8-6.10 (target
    updates), 6.11/6.18 (actor), 6.13/6.16 (target smoothing), 6.15 (critic)."""

    gamma: float  # discount per control step; thesis 0.965 (0.83666 per second), TD3 0.99
    tau: float  # soft target update, eqs. 6.8-6.10; thesis 0.01, TD3 0.005
    target_smoothing_std: float  # std of the noise on the target action (eqs. 6.13, 6.16); thesis 0.01, TD3 0.2
    # truncated_normal (thesis: truncated at 2 std, TensorFlow's) or clipped_normal (TD3: N(0, std) clipped at
    # +-target_smoothing_clip)
    target_smoothing_noise: str
    target_smoothing_clip: float  # clipped_normal only; TD3 0.5
    clip_smoothed_action: bool  # clip the smoothed target action to [-1, 1]: thesis false, TD3 true
    huber_delta: float  # critic loss huber: TensorFlow's default 1.0
    # huber (thesis: averaged over both critics) or mse (TD3: batch-mean squared error summed over both critics)
    critic_loss: str
    actor_critics: str  # the actor's objective: the mean of both critics (thesis) or q1 (TD3)
    actor_loss_reduction: str  # over the batch: sum (thesis code) or mean (TD3)
    target_update: str  # soft target updates after every update (every_step, thesis) or on actor_steps (TD3)
    # keras_adam (thesis: TensorFlow's Adam, eps 1e-7 added to sqrt of the uncorrected v) or torch_adam (eps 1e-8)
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

    def make_optimizer(self, params, lr: float):
        return make_optimizer(self.optimizer, params, lr)

    def updates_targets(self, train_actor: bool) -> bool:
        """Soft target updates (eqs. 6.8-6.10) after every update (the thesis code) or after actor updates only
        (TD3)."""
        return self.target_update == "every_step" or train_actor


@dataclasses.dataclass(frozen=True)
class TD3Config(TD3Options, UpdateSchedule):
    """The keys of conf/agent/td3.yaml: the TD3 options, the update schedule, and `n`."""

    n: int  # actions planned per movement (one policy call): 1 is `default`, more is AS (eq. 6.14)

    def __post_init__(self):
        check_at_least("agent.n", self.n, 1)
        TD3Options.__post_init__(self)
        UpdateSchedule.__post_init__(self)


@dataclasses.dataclass(frozen=True)
class HTD3Config(TD3Config):
    """H-TD3's keys (conf/agent/htd3.yaml): those of TD3, each for both levels; `n` is one high-level step's actions,
    and the high level's discount is gamma^n."""
