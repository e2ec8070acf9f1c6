"""Critic targets of Chapter 6: 1-step TD (eqs. 6.12-6.13, 6.16) and ada-step TD (eq. 6.20).

Both are one recursion over an episode, with the action sequences of AS/BN laid end to end:

    T[last] = r[last] + gamma * Q'[last+1]
    T[i]    = r[i] + gamma * (alpha[i] * Q'[i+1] + (1 - alpha[i]) * T[i+1])

where Q'[i+1] is the target critics' minimum at the next state with the target policy's action.
1-step TD is alpha = 1 everywhere; ada-step TD sets alpha from the exploration noise, so greedy steps
accumulate rewards Monte-Carlo style until the next exploring step.  This is TD(lambda) with a per-step
lambda_i = 1 - alpha_i, which TorchRL's `td_lambda_return_estimate` computes (`CriticTarget.targets`).

A target is computed either once, when the episode is stored (`timing=insertion`, the thesis code), or
again at every update from the current target networks (`timing=sample`, standard TD3).  For sampling
time, each step stores where its recursion ends: with binary alpha the target is exactly
    T[i] = G[i] + gamma^m[i] * Q'[k(i)+1],
the discounted rewards G up to the first bootstrapping step k(i) >= i, and one bootstrap value.

Where the values Q' are taken is one typed structure, `NextStates`, on its way from an episode
(`components.agents.learner.movement_items`, when `Learner.make_items` makes its replay items) to the loss
modules' `bootstrap_values` and `value_loss` (`components.agents.losses`): evaluated there at insertion, or
kept in the items for sample time (`CriticTarget.sample_time_fields`). The target action there is smoothed by
TD3's target smoothing noise (eqs. 6.13, 6.16), whose draws are here (`truncated_normal`, the thesis code's, and
`normal`); the exploration of eq. 6.19 draws them too.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import torch
from torchrl.objectives.value.functional import td_lambda_return_estimate

from components.registry import register

ALPHAS = ("binary", "soft")
FLAGS = ("current", "next")
TIMINGS = ("insertion", "sample")


def one_step_targets(reward: torch.Tensor, next_value: torch.Tensor, gamma: float) -> torch.Tensor:
    """Eq. 6.13 / 6.16: T[i] = r[i] + gamma * Q'[i+1]. Tensors are [episodes, steps]."""
    return reward + gamma * next_value


def truncated_normal(shape, std: float, generator: torch.Generator) -> torch.Tensor:
    """Normal noise truncated at two standard deviations, as TensorFlow's truncated_normal of the thesis code; on the
    generator's device. The thesis's target smoothing noise (eqs. 6.13, 6.16; drawn by the loss modules'
    `smoothing_noise`) and its exploration noise (eq. 6.19, `components.exploration`)."""
    return torch.nn.init.trunc_normal_(
        torch.empty(shape, device=generator.device), 0.0, std, -2.0 * std, 2.0 * std, generator=generator
    )


def normal(shape, std: float, generator: torch.Generator) -> torch.Tensor:
    """Untruncated N(0, std^2) noise, as TD3's exploration and (clipped) target smoothing noise (Fujimoto et al.
    2018); on the generator's device."""
    return torch.randn(shape, generator=generator, device=generator.device) * std


def bootstrap_points(reward: torch.Tensor, lmbda: torch.Tensor, gamma: float):
    """For binary lambda: per step i, the step k(i) whose next state bootstraps, G[i] and gamma^m[i].

    T[i] = G[i] + discount[i] * Q'[k(i)+1]; k(i) is the first step j >= i with lambda_j = 0.
    """
    episodes, steps = reward.shape
    index = torch.empty(episodes, steps, dtype=torch.long, device=reward.device)
    partial_return = torch.empty_like(reward)
    discount = torch.empty_like(reward)
    for i in reversed(range(steps)):
        cut = lmbda[:, i] == 0
        if i == steps - 1:
            index[:, i], partial_return[:, i], discount[:, i] = i, reward[:, i], gamma
            continue
        index[:, i] = torch.where(cut, i, index[:, i + 1])
        partial_return[:, i] = reward[:, i] + torch.where(cut, 0.0, gamma * partial_return[:, i + 1])
        discount[:, i] = torch.where(cut, gamma, gamma * discount[:, i + 1])
    return index, partial_return, discount


@dataclasses.dataclass
class NextStates:
    """Where the targets bootstrap: per step, what the target networks' value min_j Q'_j(s', g, a') is taken of.

    `observation` is the state s' after the step and `goal` the episode's g. The target action a' there is the
    target policy's (eqs. 6.13, 6.27): for action sequences, element `position` of the plan that pi' makes at
    `plan_observation`, the movement's first state (eqs. 6.16-6.17; H-TD3's high level has neither). `noise` is
    the target smoothing noise, drawn before the update's steps for sample-time targets, and drawn by the loss
    when it is None. The loss modules' `bootstrap_values` take this; a replay item keeps it as "boot_<field>".
    """

    observation: torch.Tensor
    goal: torch.Tensor
    plan_observation: torch.Tensor | None = None
    position: torch.Tensor | None = None
    noise: torch.Tensor | None = None

    STORED: ClassVar[tuple[str, ...]] = ("observation", "plan_observation", "position", "noise")  # goal: the item's

    def at(self, rows: torch.Tensor, index: torch.Tensor) -> dict[str, torch.Tensor]:
        """The fields an item keeps for sample time: each step's next states at its bootstrapping step k(i)."""
        stored = ((name, getattr(self, name)) for name in self.STORED)
        return {f"boot_{name}": value[rows, index] for name, value in stored if value is not None}

    @classmethod
    def of_item(cls, item, goal: torch.Tensor) -> NextStates:
        """The next states that sampled items kept (`at`), with the goal [B, ...] they are judged under."""
        return cls(goal=goal, **{name: item[f"boot_{name}"] for name in cls.STORED if f"boot_{name}" in item.keys()})


@dataclasses.dataclass(frozen=True)
class CriticTarget:
    """The configured target rule: which recursion, which alpha, whose flag decides, and when it is computed."""

    name: str
    alpha: str = "binary"
    alpha_limit: float = 0.01
    flag: str = "current"
    timing: str = "insertion"

    def __post_init__(self):
        for key, value, allowed in (
            ("alpha", self.alpha, ALPHAS),
            ("flag", self.flag, FLAGS),
            ("timing", self.timing, TIMINGS),
        ):
            if value not in allowed:
                raise ValueError(f"target.{key}: {value!r} is not one of {', '.join(allowed)}")
        if self.alpha_limit <= 0:
            raise ValueError(f"target.alpha_limit: must be > 0, got {self.alpha_limit}")
        if self.timing == "sample" and self.name == "ada_step" and self.alpha != "binary":
            raise ValueError("target.alpha: timing=sample recomputes ada-step targets exactly only for alpha=binary")

    def alphas(self, explored: torch.Tensor, noise_norm: torch.Tensor) -> torch.Tensor:
        """alpha_i of eq. 6.20 from the noise on step i [episodes, steps]: 1 on exploring steps, 0 on greedy ones.

        `binary` is the Bernoulli flag of eq. 6.19; `soft` is the thesis code's 1 - exp(-||noise_i|| / limit),
        which is practically binary for the limit 0.01 of the ada-step runs.
        """
        if self.alpha == "binary":
            return explored.to(torch.float32)
        return 1.0 - torch.exp(-noise_norm / self.alpha_limit)

    def lambdas(self, alpha: torch.Tensor) -> torch.Tensor:
        """Per-step lambda [episodes, steps] from the alphas [episodes, steps] (`alphas`; H-TD3's high level has its
        own): all zeros for 1-step TD, else lambda_i = 1 - alpha_i (`flag=current`, the thesis) or 1 - alpha_{i+1}
        (`next`, on-policy truncation). The last step of an episode always bootstraps: episodes end by time limit
        only."""
        if self.name == "one_step":
            return torch.zeros(alpha.shape, dtype=torch.float32, device=alpha.device)
        decider = alpha if self.flag == "current" else torch.cat([alpha[:, 1:], torch.ones_like(alpha[:, :1])], dim=1)
        lmbda = 1.0 - decider
        lmbda[:, -1] = 0.0
        return lmbda

    def targets(
        self, reward: torch.Tensor, next_value: torch.Tensor, lmbda: torch.Tensor, gamma: float
    ) -> torch.Tensor:
        """The recursion over [episodes, steps]: eq. 6.13/6.16 (`one_step`) or eq. 6.20 (`ada_step`), from the target
        networks' values Q'[i+1] at each step's next state and the per-step lambda of `lambdas`.

        Eq. 6.20 is TD(lambda) with that per-step lambda, which TorchRL's `td_lambda_return_estimate` computes
        (TorchRL's `TDLambdaEstimator` takes one lambda for all steps; here it changes from step to step with the
        exploration noise). The next values are given, not one value network's output at the next state: they are
        the target critics' minimum at the target policy's action, which for action sequences is an element of the
        plan made at the movement's first state (eqs. 6.16-6.17). Episodes end by time limit only, so the last step
        bootstraps ("done" without "terminated")."""
        if self.name == "one_step":
            return one_step_targets(reward, next_value, gamma)
        done = torch.zeros((*reward.shape, 1), dtype=torch.bool, device=reward.device)
        done[:, -1] = True
        returns = td_lambda_return_estimate(
            gamma, lmbda[..., None], next_value[..., None], reward[..., None], done, torch.zeros_like(done)
        )
        return returns.squeeze(-1)

    def sample_time_fields(
        self, reward: torch.Tensor, lmbda: torch.Tensor, gamma: float, next_states: NextStates
    ) -> dict[str, torch.Tensor]:
        """What an item keeps under `timing=sample` instead of its target: per step i [episodes, steps], the next
        states at its bootstrapping step k(i) ("boot_<field>"), G[i] ("boot_return") and gamma^m[i]
        ("boot_discount"), so that `sampled_targets` rebuilds T[i] = G[i] + gamma^m[i] * Q'[k(i)+1]."""
        index, partial_return, discount = bootstrap_points(reward, lmbda, gamma)
        rows = torch.arange(reward.shape[0], device=reward.device)[:, None]
        return {**next_states.at(rows, index), "boot_return": partial_return, "boot_discount": discount}

    @staticmethod
    def sampled_targets(item, next_value: torch.Tensor) -> torch.Tensor:
        """Sample time: T = G + gamma^m * Q' with Q' the target networks' values today at the item's stored
        next states (`NextStates.of_item`)."""
        return item["boot_return"] + item["boot_discount"] * next_value


@register("target", "one_step", "1-step TD target r + gamma min Q'(s', pi'(s')) (eqs. 6.12-6.13, 6.16)")
def make_one_step(
    alpha: str = "binary", alpha_limit: float = 0.01, flag: str = "current", timing: str = "insertion"
) -> CriticTarget:
    """`alpha` and `flag` are accepted so presets can set them for any target; 1-step TD ignores them (alpha = 1)."""
    return CriticTarget("one_step", alpha=alpha, alpha_limit=alpha_limit, flag=flag, timing=timing)


@register(
    "target",
    "ada_step",
    "ada-step TD: Monte-Carlo accumulation over greedy steps, bootstrap at exploring ones (eq. 6.20)",
)
def make_ada_step(
    alpha: str = "binary", alpha_limit: float = 0.01, flag: str = "current", timing: str = "insertion"
) -> CriticTarget:
    return CriticTarget("ada_step", alpha=alpha, alpha_limit=alpha_limit, flag=flag, timing=timing)
