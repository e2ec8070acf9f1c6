"""The learner base of the TD3 family: what `TD3Agent` (default, AS, BN) and `HTD3Agent` share, and what the
training loop needs from an agent (`platform.train.Agent`): acting, replay items with their critic targets' data,
one update, checkpointing, seeding.

An agent declares its update as data (`Step`s), which `Learner.update` runs and `components.agents.stacked` runs for
K learners at once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools

import torch
from tensordict import TensorDict
from torch import nn
from torchrl.envs.utils import ExplorationType, set_exploration_type

from components.agents.config import TD3Config, check_choice
from components.agents.losses import SequenceTD3Loss
from components.exploration import BernoulliGaussianNoise
from components.networks import GOAL, OBSERVATION, PRECISIONS
from components.targets import CriticTarget, NextStates

# A run's seed s seeds the network initialisation; these streams get s + their offset (the buffer's: s + 3,
# `platform.train.BUFFER_SEED_OFFSET`), so no two of them draw the same numbers.
EXPLORATION_SEED_OFFSET = 1
SMOOTHING_SEED_OFFSET = 2


def with_aliases(metrics: dict, aliases: dict[str, str]) -> dict:
    return {**metrics, **{alias: metrics[name] for alias, name in aliases.items() if name in metrics}}


def own_parameters(optimizer: torch.optim.Optimizer) -> list[torch.Tensor]:
    """The parameters `optimizer` steps: a loss is backpropagated to those alone, which skips, for an actor loss,
    the critic's weight gradients, which would be computed and thrown away (actor steps ~10% faster)."""
    return [p for group in optimizer.param_groups for p in group["params"]]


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


def movement_items(
    episode: TensorDict, n: int, target_rule: CriticTarget, gamma: float, loss_module: SequenceTD3Loss
) -> TensorDict:
    """Replay items of the per-step critics Q(s_i, g, v_i) (eqs. 6.15-6.17, 6.20) from collected episodes [N, T]:
    one per movement, [N * T/n] items of n steps, with the critic targets' data of each step.

    The recursion runs over the flattened episode (the sequences laid end to end). With `timing=insertion` (the
    thesis code) the targets "target" [n] are computed here, once, from the target networks of this moment
    (`loss_module.bootstrap_values`, `components.agents.losses`); with `timing=sample` each step keeps where its
    recursion bootstraps ("boot_*"), and the critic step recomputes its target at every update."""
    reward = episode["reward"]
    # s' = s_{t+1} after step t, where the target action is element (t + 1) mod n of the plan made at the first
    # state of the movement s' is in (eqs. 6.16-6.17): step t's, or, when t ends it, the one s' starts (position 0);
    # after the episode's last step, the final state (episodes are whole movements)
    after_step = torch.arange(1, reward.shape[1] + 1, device=reward.device)
    states = torch.cat([episode["observation"], episode["next_observation"][:, -1:]], dim=1)  # s_0 .. s_T
    after = NextStates(
        observation=episode["next_observation"],
        goal=episode["goal"],
        plan_observation=states[:, after_step // n * n],
        position=(after_step % n).expand(reward.shape[0], -1),
    )
    lmbda = target_rule.lambdas(target_rule.alphas(episode["explored"], episode["noise_norm"]))
    if target_rule.timing == "insertion":  # eqs. 6.13, 6.20 from the target networks' values Q' at `after`
        next_value = loss_module.bootstrap_values(after)
        fields = {"target": target_rule.targets(reward, next_value, lmbda, gamma)}
    else:
        fields = target_rule.sample_time_fields(reward, lmbda, gamma, after)
    per_step = TensorDict(
        {"observation": episode["observation"], "action": episode["action"], "goal": episode["goal"], **fields},
        batch_size=episode.batch_size,
    )
    movements = per_step.reshape(-1, n)
    items = movements.exclude("goal")
    items.batch_size = movements.batch_size[:1]
    items["goal"] = movements["goal"][:, 0]  # one goal per movement
    return items


class Learner(Checkpointed):
    """What TD3 and H-TD3 share: the config, the exploration, the target rule, and what the training loop needs
    from an agent (`platform.train.Agent`).

    An agent declares its update as data, which `update` runs and `components.agents.stacked` runs for K learners
    at once: `CRITIC_STEPS` and `ACTOR_STEPS` in order, the modules that hold parameters (`NETWORKS`), and the
    (target, source) pairs of the soft target update (`TARGETS`).

    The networks, their targets and optimisers live on `device` (the policy's); so does the target smoothing's
    generator, which the updates draw from. The exploration draws on the CPU when acting (`BernoulliGaussianNoise`).
    `precision` is the networks' forward passes' (`autocast`)."""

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
        self.device = next(policy.parameters()).device
        self.smoothing_generator = torch.Generator(device=self.device)
        # `with self.autocast():` the networks' forward passes under this run's `precision`, fixed at construction:
        # `fp32` as they are, or `bf16` under torch.autocast(bfloat16), whose matmuls run in bfloat16 on fp32
        # parameters (the optimisers' states stay fp32 too). The networks give their outputs (values,
        # pre-activations, plans) in their parameters' dtype either way, so losses and targets are computed in fp32.
        self.autocast = (
            contextlib.nullcontext
            if precision == "fp32"
            else functools.partial(torch.autocast, self.device.type, dtype=torch.bfloat16)
        )

    def seed(self, seed: int) -> None:
        self.exploration.seed(seed + EXPLORATION_SEED_OFFSET)
        self.smoothing_generator.manual_seed(seed + SMOOTHING_SEED_OFFSET)

    def make_items(self, episode: TensorDict) -> TensorDict:
        """Replay items from collected episodes [N, T] (`movement_items`), under this run's `precision`."""
        with self.autocast():
            return movement_items(episode, self.n_actions, self.target_rule, self.gamma, self.loss_module)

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
            optimizer = getattr(self, step.optimizer)
            optimizer.zero_grad(set_to_none=True)
            loss.backward(inputs=own_parameters(optimizer))
            optimizer.step()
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
