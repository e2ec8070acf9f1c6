"""The critic and actor losses of Chapter 6 as TorchRL `LossModule`s, with TorchRL's target parameters.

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
from torchrl.objectives import LossModule, SoftUpdate

from components.agents.common import TD3Config, inputs, per_step_goal, plan_element
from components.targets import CriticTarget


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


def twin_min(critic: torch.nn.Module, x: torch.Tensor) -> torch.Tensor:
    """min_j Q_j(x) over the twin critics."""
    return critic(x).min(dim=0).values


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
        return self.config.smoothing_noise(shape, self.smoothing_generator)

    def with_smoothing_noise(self, batch: TensorDictBase) -> TensorDictBase:
        """The sampled batch with the target smoothing noise of its sample-time targets as "boot_noise", drawn
        from this learner's generator before any step: the losses are then pure functions of (parameters,
        batch), which is what lets K learners' steps run as one vmapped call (`components.agents.stacked`)."""
        if self.target_rule.timing == "sample":
            batch["boot_noise"] = self.smoothing_noise((*batch["boot_position"].shape, self.actor_network.action_dim))
        return batch

    @torch.no_grad()
    def bootstrap_values(self, observation, goal, plan_observation, position, noise=None) -> torch.Tensor:
        """min_j Q'_j(s, g, v') with v' = element `position` of pi'(plan_observation, g), smoothed (eqs. 6.16-6.17)
        by `noise` (drawn here when not given).

        For AS, the target action at an intermediate state is the element of the sequence that the target policy
        plans from the movement's first state; for n = 1 this is pi'(s, g)."""
        action = plan_element(self.actor_target(inputs(plan_observation, goal)), position)
        noise = self.smoothing_noise(action.shape) if noise is None else noise
        return twin_min(self.qvalue_target, inputs(observation, goal, self.config.smooth(action, noise)))

    def critic_targets(self, batch: TensorDictBase) -> torch.Tensor:
        """[B, n] targets: stored at insertion, or eq. 6.20 re-evaluated with today's target networks."""
        return self.target_rule.item_targets(batch, self.bootstrap_values, per_step_goal(batch, self.n_actions))

    def value_loss(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Eq. 6.15 (Huber or MSE, `agent.critic_loss`) summed over the n steps of a movement; and mean Q."""
        q = self.qvalue_network(inputs(batch["observation"], per_step_goal(batch, self.n_actions), batch["action"]))
        loss, mean_q = self.config.critic_objective(q, self.critic_targets(batch))  # q: [2, B, n]
        return loss, {"mean_q": mean_q}

    def actor_loss(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Minus eq. 6.18: the critics' value (both or Q1) of the n planned steps at the real states."""
        plan = self.actor_network(inputs(batch["observation"][:, 0], batch["goal"]))  # [B, n, A]
        q = self.qvalue_network(inputs(batch["observation"], per_step_goal(batch, self.n_actions), plan))
        return self.config.actor_objective(q), {}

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
    def bootstrap_values_high(self, observation, goal, noise=None) -> torch.Tensor:
        """High level, eqs. 6.26-6.27: min_j Q'_H,j(s', g, z') with z' = pi'_H(s', g) plus target smoothing."""
        z = self.actor_target.high(inputs(observation, goal))
        noise = self.smoothing_noise(z.shape) if noise is None else noise
        return twin_min(self.qvalue_high_target, inputs(observation, goal, self.config.smooth(z, noise)))

    def critic_targets_high(self, batch: TensorDictBase) -> torch.Tensor:
        """High level [B]: stored at insertion, or eq. 6.26 re-evaluated with today's target networks."""
        return self.target_rule.item_targets(batch["high"], self.bootstrap_values_high, batch["goal"])

    def value_loss_high(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """High level, eq. 6.25 (Huber or MSE): Q_H(s_0, g, z) with the executed z."""
        q = self.qvalue_high_network(inputs(batch["observation"][:, 0], batch["goal"], batch["z"]))  # [2, B]
        loss, mean_q = self.config.critic_objective(q[..., None], self.critic_targets_high(batch)[..., None])
        return loss, {"mean_q": mean_q}

    def actor_loss_high(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Minus eq. 6.32 with z = pi_H(s_0, g) (eq. 6.33); only theta_H is stepped with it."""
        observation, goal = batch["observation"][:, 0], batch["goal"]
        z = self.actor_network.high(inputs(observation, goal))
        return self.config.actor_objective(self.qvalue_high_network(inputs(observation, goal, z))[..., None]), {}

    def actor_loss(self, batch: TensorDictBase) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Low level: minus eq. 6.34 with v = pi_L(z) (eq. 6.35) for the stored z, at the real intermediate states
        s_i (as eq. 6.18 for AS); z is data here, so the gradient reaches theta_L only."""
        plan = self.actor_network.decode(batch["z"])  # [B, n, A]
        q = self.qvalue_network(inputs(batch["observation"], per_step_goal(batch, self.n_actions), plan))
        return self.config.actor_objective(q), {}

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
