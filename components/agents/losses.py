"""The critic and actor losses of Chapter 6 as TorchRL `LossModule`s, with TorchRL's target parameters, and their
maths: target smoothing, the critic and actor objectives (the options of `components.agents.config.TD3Options`).

`SequenceTD3Loss` is TD3 for a policy that plans n actions per movement (default n = 1, AS, BN; eqs. 6.13-6.18);
`HTD3Loss` adds H-TD3's high-level critics on z (eqs. 6.25-6.35). Each network goes through
`convert_to_functional(..., create_target_params=True)`, so the targets are TorchRL's `target_*_params` and
`torchrl.objectives.SoftUpdate` updates them (eqs. 6.8-6.10; `FusedSoftUpdate`, the same in one fused call). A
target network is also kept as a module whose tensors are those target parameters (`target_module`), so the
targets are evaluated by a plain call.

They subclass `LossModule` rather than use `TD3Loss` because TD3Loss judges one action per state: the thesis's
critics judge each of the n planned actions at its own intermediate state, and the target action there is an
element of the plan made at the movement's first state (eqs. 6.16-6.17); its targets may also be stored at
insertion (`timing=insertion`), its losses are Huber or MSE summed over the plan, and its actor objective is the
mean of both critics summed over the batch. With `preset=reference` and n = 1 they are TD3Loss's losses
(tests/test_torchrl_modules.py checks this).
"""

from __future__ import annotations

import copy

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase, TensorDictParams
from torch import nn
from torchrl.objectives import LossModule, SoftUpdate

from components.agents.config import TD3Config, TD3Options
from components.targets import CriticTarget, NextStates, normal, truncated_normal


def inputs(observation: torch.Tensor, goal: torch.Tensor, *rest: torch.Tensor) -> torch.Tensor:
    """The networks' input: (s, g[, action or z]) concatenated. For the n steps of a movement, s [B, n, S], the
    movement's goal [B, G] is repeated over them: each step is judged under its movement's g (eqs. 6.15-6.18)."""
    if goal.dim() < observation.dim():
        goal = goal[:, None].expand(-1, observation.shape[1], -1)
    return torch.cat([observation, goal, *rest], dim=-1)


def critic_objective(options: TD3Options, q: torch.Tensor, target: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Eqs. 6.15, 6.25, 6.28 for q [2, B, n] against targets [B, n], summed over the n steps of a movement.

    `huber` (the thesis code): Huber with `huber_delta`, averaged over the batch and the two critics.
    `mse` (Fujimoto et al. 2018, SB3): squared error averaged over the batch, summed over the two critics.
    Also returns mean Q for the logs."""
    if options.critic_loss == "huber":
        loss = (
            nn.functional.huber_loss(q, target.expand_as(q), reduction="none", delta=options.huber_delta).sum(-1).mean()
        )
    else:
        loss = (q - target).square().sum(-1).mean(-1).sum(0)
    return loss, q.detach().mean()


def actor_objective(options: TD3Options, q: torch.Tensor) -> torch.Tensor:
    """Minus eqs. 6.11, 6.18, 6.32, 6.34 for q [2, B, n]: the mean of both critics (the thesis) or Q1 only (TD3),
    summed over the n planned steps, then averaged (TD3) or summed (the thesis code) over the batch."""
    value = (q.mean(0) if options.actor_critics == "mean" else q[0]).sum(-1)
    return -(value.mean() if options.actor_loss_reduction == "mean" else value.sum())


def target_module(network: torch.nn.Module, target_params: TensorDictParams) -> torch.nn.Module:
    """A copy of `network` whose tensors are `target_params` (shared storage, no gradient): theta' as a module.
    (Read through `_modules`, since the loss's attribute warns until a target updater is attached.)"""
    target = copy.deepcopy(network)
    target_params.to_module(target)
    return target.requires_grad_(False)


class FusedSoftUpdate(SoftUpdate):
    """TorchRL's `SoftUpdate` (eqs. 6.8-6.10: theta' <- theta' + tau (theta - theta'), as `lerp` with weight
    1 - eps = tau) with its step done by one fused `torch._foreach_lerp_` over every parameter of the loss module.

    The same arithmetic, but SoftUpdate's step walks the parameters through tensordict lookups, which took 156 us
    per update here against 9 us fused: about 1% of a thesis critic step, at every update. It finds the target
    parameters by TorchRL's convention for them, `target_<network>_params` beside `<network>_params`."""

    def __init__(self, loss_module: LossModule, tau: float):
        super().__init__(loss_module, tau=tau)
        self.targets, self.sources = [], []
        for name, target in loss_module.named_children():
            if name.startswith("target_") and name.endswith("_params"):
                source = getattr(loss_module, name[len("target_") :])
                for key in source.keys(True, True):
                    self.targets.append(target.get(key).data)
                    self.sources.append(source.get(key).data)

    @torch.no_grad()
    def step(self) -> None:
        torch._foreach_lerp_(self.targets, self.sources, 1 - self.eps)


class SequenceTD3Loss(LossModule):
    """TD3's critic loss (`value_loss`, eqs. 6.15/6.20) and actor loss (`actor_loss`, minus eq. 6.18) for n-action
    plans. Items are movements: "observation" [B, n, S], "action" [B, n, A], "goal" [B, G], and the target
    fields of `target_rule` (stored "target" [B, n] or the sample-time "boot_*" fields)."""

    actor_network: TensorDictModuleBase
    qvalue_network: TensorDictModuleBase
    actor_network_params: TensorDictParams
    qvalue_network_params: TensorDictParams
    target_actor_network_params: TensorDictParams
    target_qvalue_network_params: TensorDictParams

    def __init__(
        self,
        actor_network: TensorDictModuleBase,
        qvalue_network: TensorDictModuleBase,
        config: TD3Config,
        target_rule: CriticTarget,
        smoothing_generator: torch.Generator,
    ):
        super().__init__()
        self.convert_to_functional(actor_network, "actor_network", create_target_params=True)
        self.convert_to_functional(qvalue_network, "qvalue_network", create_target_params=True)
        self.__dict__["actor_target"] = target_module(actor_network, self._modules["target_actor_network_params"])
        self.__dict__["qvalue_target"] = target_module(qvalue_network, self._modules["target_qvalue_network_params"])
        self.config, self.target_rule, self.n_actions = config, target_rule, config.n
        self.smoothing_generator = smoothing_generator

    def smoothing_noise(self, shape: torch.Size) -> torch.Tensor:
        """TD3's target policy smoothing noise (eqs. 6.13, 6.16) from this learner's generator: truncated at 2 std
        (the thesis code's TensorFlow truncated_normal) or N(0, std) clipped at +-`target_smoothing_clip` (TD3)."""
        options, generator = self.config, self.smoothing_generator
        if options.target_smoothing_noise == "truncated_normal":
            return truncated_normal(shape, options.target_smoothing_std, generator)
        return normal(shape, options.target_smoothing_std, generator).clamp(
            -options.target_smoothing_clip, options.target_smoothing_clip
        )

    def smoothed(self, action: torch.Tensor, noise: torch.Tensor | None) -> torch.Tensor:
        """TD3's target policy smoothing (eqs. 6.13, 6.16) of a target action a': a' + noise, the noise drawn here
        (`smoothing_noise`) when the next states bring none, the sum clipped to [-1, 1] only with
        `clip_smoothed_action` (TD3 clips, the thesis code does not)."""
        action = action + (self.smoothing_noise(action.shape) if noise is None else noise)
        return action.clamp(-1.0, 1.0) if self.config.clip_smoothed_action else action

    def with_smoothing_noise(self, batch: TensorDictBase) -> TensorDictBase:
        """The sampled batch with the target smoothing noise of its sample-time targets as "boot_noise", drawn
        from this learner's generator before any step: the losses are then pure functions of (parameters,
        batch), which is what lets K learners' steps run as one vmapped call (`components.agents.stacked`)."""
        if self.target_rule.timing == "sample":
            batch["boot_noise"] = self.smoothing_noise((*batch["boot_position"].shape, self.actor_network.action_dim))
        return batch

    @torch.no_grad()
    def bootstrap_values(self, next_states: NextStates) -> torch.Tensor:
        """Eqs. 6.16-6.17: min_j Q'_j(s', g, v') with v' = element `position` of pi'(plan_observation, g), smoothed
        by the next states' `noise` (`smoothed`: drawn there when they have none).

        For AS, the target action at an intermediate state is the element of the sequence that the target policy
        plans from the movement's first state; for n = 1 this is pi'(s', g) (eq. 6.13)."""
        s, g = next_states.observation, next_states.goal
        plan = self.actor_target(inputs(next_states.plan_observation, g))  # [..., n, A]
        action = torch.take_along_dim(plan, next_states.position[..., None, None], dim=-2).squeeze(-2)
        return self.qvalue_target(inputs(s, g, self.smoothed(action, next_states.noise))).min(dim=0).values

    def value_loss(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Eq. 6.15 (Huber or MSE, `agent.critic_loss`) summed over the n steps of a movement; and mean Q.

        The [B, n] targets are the stored "target" (`timing=insertion`), or eq. 6.20 re-evaluated from the items'
        next states with today's target networks (`sample`)."""
        if self.target_rule.timing == "insertion":
            target = batch["target"]
        else:
            next_values = self.bootstrap_values(NextStates.of_item(batch, batch["goal"]))
            target = self.target_rule.sampled_targets(batch, next_values)
        q = self.qvalue_network(inputs(batch["observation"], batch["goal"], batch["action"]))  # [2, B, n]
        loss, mean_q = critic_objective(self.config, q, target)
        return loss, {"mean_q": mean_q}

    def actor_loss(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Minus eq. 6.18: the critics' value (both or Q1) of the n planned steps at the real states."""
        plan = self.actor_network(inputs(batch["observation"][:, 0], batch["goal"]))  # [B, n, A]
        q = self.qvalue_network(inputs(batch["observation"], batch["goal"], plan))
        return actor_objective(self.config, q), {}

    def forward(self, batch: TensorDictBase) -> TensorDict:
        """Both losses on one batch, as TorchRL losses return them (the training step takes them one at a time:
        the actor's loss is computed after the critic's step)."""
        loss_qvalue, metadata = self.value_loss(batch)
        loss_actor, _ = self.actor_loss(batch)
        return TensorDict({"loss_qvalue": loss_qvalue, "loss_actor": loss_actor, **metadata})


class HTD3Loss(SequenceTD3Loss):
    """H-TD3 (section 6.4.5): the low level is `SequenceTD3Loss` on Q_L(s_i, g, v_i) (eqs. 6.28-6.31), whose
    target plan is pi'_L(pi'_H(s, g)); the high level has its own critics Q_H(s, g, z) (`qvalue_high_network`,
    eqs. 6.25-6.27) with discount gamma^n, and each level's actor loss moves its own half of the policy."""

    qvalue_high_network: TensorDictModuleBase
    qvalue_high_network_params: TensorDictParams
    target_qvalue_high_network_params: TensorDictParams

    def __init__(
        self,
        actor_network: TensorDictModuleBase,
        qvalue_network: TensorDictModuleBase,
        qvalue_high_network: TensorDictModuleBase,
        config: TD3Config,
        target_rule: CriticTarget,
        smoothing_generator: torch.Generator,
    ):
        super().__init__(actor_network, qvalue_network, config, target_rule, smoothing_generator)
        self.convert_to_functional(qvalue_high_network, "qvalue_high_network", create_target_params=True)
        self.__dict__["qvalue_high_target"] = target_module(
            qvalue_high_network, self._modules["target_qvalue_high_network_params"]
        )

    def with_smoothing_noise(self, batch: TensorDictBase) -> TensorDictBase:
        """Both levels' smoothing noise, the low level's first (the order of the update's critic steps)."""
        batch = super().with_smoothing_noise(batch)
        if self.target_rule.timing == "sample":
            states = batch["high", "boot_observation"].shape[:-1]
            batch["high", "boot_noise"] = self.smoothing_noise((*states, self.actor_network.bottleneck))
        return batch

    @torch.no_grad()
    def bootstrap_values_high(self, next_states: NextStates) -> torch.Tensor:
        """High level, eqs. 6.26-6.27: min_j Q'_H,j(s', g, z') with z' = pi'_H(s', g) plus target smoothing."""
        s, g = next_states.observation, next_states.goal
        z = self.actor_target.high(inputs(s, g))
        return self.qvalue_high_target(inputs(s, g, self.smoothed(z, next_states.noise))).min(dim=0).values

    def value_loss_high(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """High level, eq. 6.25 (Huber or MSE): Q_H(s_0, g, z) with the executed z, against the [B] targets: the
        stored "high" "target", or eq. 6.26 re-evaluated with today's target networks."""
        high = batch["high"]
        if self.target_rule.timing == "insertion":
            target = high["target"]
        else:
            next_values = self.bootstrap_values_high(NextStates.of_item(high, batch["goal"]))
            target = self.target_rule.sampled_targets(high, next_values)
        q = self.qvalue_high_network(inputs(batch["observation"][:, 0], batch["goal"], batch["z"]))  # [2, B]
        loss, mean_q = critic_objective(self.config, q[..., None], target[..., None])
        return loss, {"mean_q": mean_q}

    def actor_loss_high(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Minus eq. 6.32 with z = pi_H(s_0, g) (eq. 6.33); only theta_H is stepped with it."""
        observation, goal = batch["observation"][:, 0], batch["goal"]
        z = self.actor_network.high(inputs(observation, goal))
        return actor_objective(self.config, self.qvalue_high_network(inputs(observation, goal, z))[..., None]), {}

    def actor_loss(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Low level: minus eq. 6.34 with v = pi_L(z) (eq. 6.35) for the stored z, at the real intermediate states
        s_i (as eq. 6.18 for AS); z is data here, so the gradient reaches theta_L only."""
        plan = self.actor_network.decode(batch["z"])  # [B, n, A]
        q = self.qvalue_network(inputs(batch["observation"], batch["goal"], plan))
        return actor_objective(self.config, q), {}

    def forward(self, batch: TensorDictBase) -> TensorDict:
        losses = super().forward(batch)
        loss_qvalue_high, metadata = self.value_loss_high(batch)
        loss_actor_high, _ = self.actor_loss_high(batch)
        return losses.update(
            {
                "loss_qvalue_high": loss_qvalue_high,
                "loss_actor_high": loss_actor_high,
                "mean_q_high": metadata["mean_q"],
            }
        )
