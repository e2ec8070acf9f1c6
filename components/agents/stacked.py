"""K learners of one config updated as one (`seeds_per_process=K`): stacked parameters, one vmapped call per step.

Seeds of one config differ only in their numbers, so their updates can run as one. Every network's tensors of
the K learners are stacked along a new leading dimension, and each learner's own modules are re-pointed at their
slice of the stack, so acting, storing items and checkpointing still see one learner each. Each step of the
agent's update (`Learner.CRITIC_STEPS`, `ACTOR_STEPS`) then runs once for all K: the loss module's method under
`torch.func.vmap`, with the learner's parameters swapped in by tensordict's `to_module` (as TorchRL's losses vmap
their critic ensembles), and the same optimiser over the stacked tensors. Adam is elementwise, so each slice of
its state is that learner's Adam; the soft target update is one fused lerp over the stack.

The numbers differ from K separate learners only in rounding: a batched matmul may sum in another order than K
single ones (tests/test_stacked.py measures how far they drift).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from components.agents.learner import Learner, own_parameters, with_aliases


def stacked_tensors(modules: list[torch.nn.Module], trainable: bool) -> tuple[TensorDict, list[TensorDict]]:
    """The modules' tensors stacked [K, ...] as new leaf tensors, and each module's own tensors (the objects
    its forward reads), re-pointed at its slice of the stack."""
    own = [TensorDict.from_module(module) for module in modules]
    stack = torch.stack([tensors.detach() for tensors in own]).clone()
    stack.apply_(lambda tensor: tensor.requires_grad_(trainable))
    for k, tensors in enumerate(own):
        for key, tensor in tensors.items(True, True):
            tensor.data = stack.get(key).data[k]
    return stack, own


class StackedLearners:
    """K learners of one agent class and config, each with its own networks, optimiser states, generators and
    data, whose updates run as one (`update`). Build it after the learners are restored from their checkpoints,
    update them through it only, and call `write_back` before reading their optimiser states (checkpoints)."""

    def __init__(self, learners: list[Learner]):
        if len({type(learner) for learner in learners}) != 1 or len({learner.config for learner in learners}) != 1:
            raise ValueError("seeds_per_process: stacked learners must share one agent and one config")
        self.learners, self.template = learners, learners[0]
        template = self.template
        stacks, stacked_of = {}, {}
        for name in template.NETWORKS:
            modules = [getattr(learner, name) for learner in learners]
            trainable = any(p.requires_grad for p in modules[0].parameters())
            stacks[name], own = stacked_tensors(modules, trainable)
            for tensors in own:  # a learner's tensor -> the stack that holds it, for its optimisers
                for key, tensor in tensors.items(True, True):
                    stacked_of[id(tensor)] = stacks[name].get(key)
        self.params = TensorDict(stacks, batch_size=[len(learners)])
        self.optimizers = {
            step.optimizer: self._stacked_optimizer(step.optimizer, stacked_of)
            for step in template.CRITIC_STEPS + template.ACTOR_STEPS
        }
        self.lerp_targets, self.lerp_sources = [], []
        for target, source in template.TARGETS:
            for key in stacks[source].keys(True, True):
                self.lerp_targets.append(stacks[target].get(key))
                self.lerp_sources.append(stacks[source].get(key).detach())
        # FusedSoftUpdate's weight, computed the same way, so the stack rounds as a single learner does
        self.lerp_weight = 1 - template.target_updater.eps
        self.losses = {
            step.loss: torch.func.vmap(self._one_learner_loss(step.loss))
            for step in template.CRITIC_STEPS + template.ACTOR_STEPS
        }

    def _one_learner_loss(self, method: str):
        template = self.template

        def loss(params: TensorDict, batch: TensorDict):
            modules = [getattr(template, name) for name in template.NETWORKS]
            own = [params[name].to_module(module, return_swap=True) for name, module in zip(template.NETWORKS, modules)]
            try:
                return getattr(template.loss_module, method)(batch)
            finally:
                for tensors, module in zip(own, modules):
                    tensors.to_module(module)

        return loss

    def _stacked_optimizer(self, name: str, stacked_of: dict) -> torch.optim.Optimizer:
        """The learners' optimiser `name` as one over the stacked tensors, its state stacked from theirs."""
        own = [getattr(learner, name) for learner in self.learners]
        (group,) = own[0].param_groups
        stacked = [stacked_of[id(p)] for p in group["params"]]
        optimizer = self.template.config.make_optimizer(stacked, group["lr"])
        for i, stacked_param in enumerate(stacked):
            states = [o.state[o.param_groups[0]["params"][i]] for o in own]
            if states[0]:  # a learner restored from a checkpoint; its step counts equal the others'
                optimizer.state[stacked_param] = {
                    key: torch.stack([s[key] for s in states]) if per_element(value, stacked_param[0]) else _copy(value)
                    for key, value in states[0].items()
                }
        return optimizer

    def write_back(self) -> None:
        """Each learner's optimisers get their slice of the stacked states (before a checkpoint reads them)."""
        for name, optimizer in self.optimizers.items():
            for k, learner in enumerate(self.learners):
                own = getattr(learner, name)
                for stacked_param, param in zip(optimizer.param_groups[0]["params"], own.param_groups[0]["params"]):
                    state = optimizer.state.get(stacked_param)
                    if state:
                        own.state[param] = {
                            key: value[k].clone() if per_element(value, stacked_param) else _copy(value)
                            for key, value in state.items()
                        }

    def update(self, batches: list[TensorDict], train_actor: bool) -> list[dict[str, torch.Tensor]]:
        """One update of each learner on its own batch (`Learner.update`'s steps, all K at once); returns each
        learner's metrics."""
        batch = torch.stack([learner.loss_module.with_smoothing_noise(b) for learner, b in zip(self.learners, batches)])
        metrics = {}
        for step in self.template.steps(train_actor):
            with self.template.autocast():
                loss, metadata = self.losses[step.loss](self.params, batch)  # [K] losses
            optimizer = self.optimizers[step.optimizer]
            optimizer.zero_grad(set_to_none=True)
            loss.sum().backward(inputs=own_parameters(optimizer))  # the sum's gradient on slice k is loss k's
            optimizer.step()
            metrics[step.metric] = loss.detach()
            if step.mean_q_metric:
                metrics[step.mean_q_metric] = metadata["mean_q"]
        if self.template.config.updates_targets(train_actor):
            with torch.no_grad():
                torch._foreach_lerp_(self.lerp_targets, self.lerp_sources, self.lerp_weight)
        return [  # on the device, as a learner's own update leaves them
            with_aliases({name: value[k] for name, value in metrics.items()}, self.template.METRIC_ALIASES)
            for k in range(len(self.learners))
        ]


def per_element(value, param: torch.Tensor) -> bool:
    """An optimiser state entry with one value per element of `param` (Adam's moments), not a step count."""
    return isinstance(value, torch.Tensor) and value.shape == param.shape


def _copy(value):
    return value.clone() if isinstance(value, torch.Tensor) else value
