"""Actor and critic networks of Chapter 6 (section 6.5.3 and the facts file's real layer layout), and TD3's.

Every policy is two halves around a layer z: `high` maps (s, g) to z and `low` maps z to n actions through a
tanh output layer, so agents plan, explore and read the output layer's pre-activation the same way for all.
`SequencePolicy` covers the thesis's three actors: plain (n = 1), action-sequence (n > 1, eq. 6.14) and
bottleneck (small d_z, eqs. 6.21-6.22); its z is a tanh layer, so H-TD3 can train the halves separately.
`PlainPolicy` is an MLP with no such layer (TD3's actor, and Table 6.1's "shallow" of the thesis code).

Policies and critics are TorchRL modules (tensordict's `TensorDictModuleBase`): a policy reads "observation" and
"goal" and writes "z", the action plan "action" [..., n, A] and its pre-activation "pre_tanh"; `halves()` is the
same policy as a `TensorDictSequential` of pi_H and pi_L (H-TD3's two levels). The twin critics read
"observation", "goal", "action" and write "state_action_value" [..., members]. Called on a plain tensor, both
take the concatenated (s, g[, a]) and return tensors: that is the path the losses take on every update.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn

from components.registry import register

OBSERVATION, GOAL, Z, PLAN, PRE_TANH = "observation", "goal", "z", "action", "pre_tanh"
STATE_ACTION_VALUE = "state_action_value"

INITIALISATIONS = ("glorot_uniform", "torch_default")
PRECISIONS = ("fp32", "bf16")  # of the forward passes: `components.agents.learner.Learner.autocast`


def glorot_bound(fan_in: int, fan_out: int) -> float:
    """Keras Dense's default kernel initialiser: W ~ U(-b, b), b = sqrt(6 / (fan_in + fan_out)); biases start at 0.

    The thesis code was TensorFlow (the author's CV: "preferred ML libs: TensorFlow"; the facts file's layers are
    Keras "Dense"), so this is the thesis's initialisation. `torch_default` (nn.Linear: W, b ~ U(+-1/sqrt(fan_in)))
    is what the runs measured before this option existed used.
    """
    return math.sqrt(6.0 / (fan_in + fan_out))


def check_initialisation(init: str) -> None:
    if init not in INITIALISATIONS:
        raise ValueError(f"network.init: {init!r} is not one of {', '.join(INITIALISATIONS)}")


def linear(fan_in: int, fan_out: int, init: str) -> nn.Linear:
    layer = nn.Linear(fan_in, fan_out)
    if init == "glorot_uniform":
        bound = glorot_bound(fan_in, fan_out)
        with torch.no_grad():
            layer.weight.uniform_(-bound, bound)
            layer.bias.zero_()
    return layer


def mlp(sizes: list[int], out_activation: type[nn.Module] | None, init: str) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(linear(fan_in, fan_out, init))
        last = i == len(sizes) - 2
        if not last:
            layers.append(nn.ReLU())
        elif out_activation is not None:
            layers.append(out_activation())
    return nn.Sequential(*layers)


class ObservationGoalEncoder(nn.Module):
    """pi_H as a module of (observation, goal): z = high(s, g) (eqs. 6.22, 6.33)."""

    def __init__(self, high: nn.Sequential):
        super().__init__()
        self.high = high

    def forward(self, observation: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        return self.high(torch.cat([observation, goal], dim=-1))


class PlanDecoder(nn.Module):
    """pi_L as a module of z: the output layer's pre-activation and the plan tanh(pre_tanh) [..., n, A] (eq. 6.35)."""

    def __init__(self, low: nn.Sequential, n_actions: int, action_dim: int):
        super().__init__()
        self.low, self.n_actions, self.action_dim = low, n_actions, action_dim

    def forward(self, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        *layers, _tanh = self.low
        for layer in layers:
            z = layer(z)
        # in the parameters' dtype out of a bf16 autocast
        pre_tanh = z.unflatten(-1, (self.n_actions, self.action_dim)).to(layers[-1].weight.dtype)
        return pre_tanh, torch.tanh(pre_tanh)


class TanhPolicy(TensorDictModuleBase):
    """pi(s, g) = tanh(output layer(z)), z = `high`(s, g): n actions in [-1, 1], as [..., n, action_dim].

    `low` ends with the output layer and its tanh; `pre_tanh` is that layer's pre-activation, where a saturated
    policy shows: float32 tanh is exactly +-1 beyond about 9, and its gradient there is exactly zero.
    """

    in_keys = [OBSERVATION, GOAL]
    out_keys = [Z, PRE_TANH, PLAN]

    def __init__(
        self, high: nn.Sequential, low: nn.Sequential, action_dim: int, n_actions: int, bottleneck: int | None
    ):
        super().__init__()
        self.high, self.low = high, low
        self.action_dim, self.n_actions, self.bottleneck = action_dim, n_actions, bottleneck

    def pre_tanh(self, z: torch.Tensor) -> torch.Tensor:
        """z [..., d_z] -> the output layer's pre-activation [..., n, action_dim]."""
        *layers, _tanh = self.low
        for layer in layers:
            z = layer(z)
        # in the parameters' dtype out of a bf16 autocast
        return z.unflatten(-1, (self.n_actions, self.action_dim)).to(layers[-1].weight.dtype)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        """z [..., d_z] -> action sequence [..., n, action_dim]."""
        return torch.tanh(self.pre_tanh(z))

    def forward(self, inputs: TensorDictBase | torch.Tensor) -> TensorDictBase | torch.Tensor:
        """A tensordict with "observation" and "goal" gets "z", "pre_tanh" and the plan "action"; a tensor
        (s, g) [..., obs + goal] gives the plan [..., n, A]."""
        if not isinstance(inputs, TensorDictBase):
            return self.decode(self.high(inputs))
        z = self.high(torch.cat([inputs[OBSERVATION], inputs[GOAL]], dim=-1))
        pre_tanh = self.pre_tanh(z)
        inputs.update({Z: z, PRE_TANH: pre_tanh, PLAN: torch.tanh(pre_tanh)})
        return inputs

    def halves(self) -> TensorDictSequential:
        """The same policy (the same parameters) as pi_H then pi_L, one TensorDictModule each (H-TD3, 6.4.5)."""
        return TensorDictSequential(
            TensorDictModule(ObservationGoalEncoder(self.high), in_keys=[OBSERVATION, GOAL], out_keys=[Z]),
            TensorDictModule(
                PlanDecoder(self.low, self.n_actions, self.action_dim), in_keys=[Z], out_keys=[PRE_TANH, PLAN]
            ),
        )


class SequencePolicy(TanhPolicy):
    """pi_theta(s, g) = pi_L(pi_H(s, g)) -> n actions in [-1, 1] (eqs. 6.14, 6.21-6.22).

    Thesis layout: Dense 200 ReLU, 200 ReLU, d_z tanh (the bottleneck z), 200 ReLU, 200 ReLU, tanh output.
    """

    def __init__(
        self,
        input_dim: int,
        action_dim: int,
        n_actions: int,
        hidden_high: list[int],
        bottleneck: int,
        hidden_low: list[int],
        init: str,
    ):
        check_initialisation(init)
        super().__init__(
            mlp([input_dim, *hidden_high, bottleneck], nn.Tanh, init),
            mlp([bottleneck, *hidden_low, action_dim * n_actions], nn.Tanh, init),
            action_dim,
            n_actions,
            bottleneck,
        )


class PlainPolicy(TanhPolicy):
    """An MLP policy without a bottleneck layer: Dense ReLU layers, then the tanh output layer.

    TD3's actor (Fujimoto et al. 2018: 400 ReLU, 300 ReLU, tanh) and the thesis code's "shallow" policy (Dense 200
    ReLU, Dense 200 ReLU, output tanh; facts file). z is the last hidden layer's ReLU output; `bottleneck` is None,
    so agents that need a bottleneck (noise on z, H-TD3) can refuse it.
    """

    def __init__(self, input_dim: int, action_dim: int, n_actions: int, hidden: list[int], init: str):
        check_initialisation(init)
        if not hidden:
            raise ValueError("network.policy_hidden: a plain policy needs at least one hidden layer")
        super().__init__(
            mlp([input_dim, *hidden], nn.ReLU, init),
            mlp([hidden[-1], action_dim * n_actions], nn.Tanh, init),
            action_dim,
            n_actions,
            None,
        )


class EnsembleLinear(nn.Module):
    """`members` independent linear layers applied in one batched matmul (the twin critics of TD3)."""

    def __init__(self, members: int, fan_in: int, fan_out: int, init: str):
        super().__init__()
        glorot = init == "glorot_uniform"  # else torch_default: nn.Linear's U(+-1/sqrt(fan_in)) for both, per member
        bound = glorot_bound(fan_in, fan_out) if glorot else 1.0 / math.sqrt(fan_in)
        self.weight = nn.Parameter(torch.empty(members, fan_in, fan_out).uniform_(-bound, bound))
        self.bias = nn.Parameter(
            torch.zeros(members, 1, fan_out) if glorot else torch.empty(members, 1, fan_out).uniform_(-bound, bound)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.baddbmm(self.bias, x, self.weight)


class TwinCritic(TensorDictModuleBase):
    """Q_w0, Q_w1 (s, g, a): 4 x Dense 500 ReLU + linear output each (the text's "5 layers").

    Both critics run in one batched matmul per layer, which is what makes critic updates, two thirds of
    a run's time, about twice as fast on a CPU as two separate networks. A TorchRL value module: from a
    tensordict it writes "state_action_value" [..., members]; TorchRL's own critics are one network vmapped over
    stacked parameters, which is the same computation.
    """

    in_keys = [OBSERVATION, GOAL, PLAN]
    out_keys = [STATE_ACTION_VALUE]

    def __init__(self, input_dim: int, hidden: list[int], init: str, members: int = 2):
        super().__init__()
        check_initialisation(init)
        sizes = [input_dim, *hidden, 1]
        self.members = members
        self.layers = nn.ModuleList(EnsembleLinear(members, a, b, init) for a, b in zip(sizes[:-1], sizes[1:]))

    def forward(self, inputs: TensorDictBase | torch.Tensor) -> TensorDictBase | torch.Tensor:
        """A tensor (s, g, a) [..., input_dim] -> values [members, ...]; a tensordict gets "state_action_value"."""
        if isinstance(inputs, TensorDictBase):
            values = self.values(torch.cat([inputs[key] for key in self.in_keys], dim=-1))
            inputs[STATE_ACTION_VALUE] = values.movedim(0, -1)
            return inputs
        return self.values(inputs)

    def values(self, inputs: torch.Tensor) -> torch.Tensor:
        """inputs [..., input_dim] -> values [members, ...]."""
        batch_shape = inputs.shape[:-1]
        x = inputs.reshape(1, -1, inputs.shape[-1]).expand(self.members, -1, -1)
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i < len(self.layers) - 1:
                x = torch.relu(x)
        return x.reshape(self.members, *batch_shape).to(self.layers[-1].weight.dtype)  # out of a bf16 autocast


@register("network", "mlp", "thesis MLPs: policy 200-200-d_z(tanh)-200-200-tanh, twin critics 4x500 (section 6.5.3)")
def make_mlp_networks(
    observation_dim: int,
    goal_dim: int,
    action_dim: int,
    n_actions: int,
    bottleneck: int,
    policy_hidden_high: list[int],
    policy_hidden_low: list[int],
    critic_hidden: list[int],
    policy_lr: float,
    critic_lr: float,
    init: str,
) -> Networks:
    """The policy with its bottleneck z, the twin critics and their learning rates."""
    policy = SequencePolicy(
        observation_dim + goal_dim,
        action_dim,
        n_actions,
        list(policy_hidden_high),
        bottleneck,
        list(policy_hidden_low),
        init,
    )
    return networks(policy, observation_dim + goal_dim, action_dim, critic_hidden, init, policy_lr, critic_lr)


@dataclasses.dataclass(frozen=True)
class Networks:
    """What agents take from a network choice: the policy, the twin critics on (state, goal, one action) and the
    learning rates. `make_critic(d)` builds more twin critics of the same layout on (state, goal, d values), for
    agents whose critics judge something other than one action: H-TD3's Q_H(s, g, z) (eq. 6.25)."""

    policy: TanhPolicy
    critic: TwinCritic
    make_critic: Callable[[int], TwinCritic]
    policy_lr: float
    critic_lr: float

    def to(self, device: torch.device) -> Networks:
        """The same networks on `device`, and critics that `make_critic` builds there."""
        make_critic = self.make_critic
        return dataclasses.replace(
            self,
            policy=self.policy.to(device),
            critic=self.critic.to(device),
            make_critic=lambda judged_dim: make_critic(judged_dim).to(device),
        )


def networks(
    policy: TanhPolicy,
    observation_goal_dim: int,
    action_dim: int,
    critic_hidden: list[int],
    init: str,
    policy_lr: float,
    critic_lr: float,
) -> Networks:
    """`policy` with twin critics of the layout `critic_hidden` (section 6.5.3) and the learning rates."""

    def make_critic(judged_dim: int) -> TwinCritic:
        return TwinCritic(observation_goal_dim + judged_dim, list(critic_hidden), init)

    return Networks(policy, make_critic(action_dim), make_critic, policy_lr, critic_lr)


# The default and AS agents' d_z (facts file: "`default` and AS use the same network with d_z = 200"): a z as wide as
# the hidden layers, no bottleneck. A network without a z layer accepts this value only.
NO_BOTTLENECK = 200


@register(
    "network",
    "plain",
    "MLP policy without a bottleneck layer (ReLU layers, tanh output) and twin critics: "
    "TD3's, or the thesis code's shallow",
)
def make_plain_networks(
    observation_dim: int,
    goal_dim: int,
    action_dim: int,
    n_actions: int,
    bottleneck: int,
    policy_hidden: list[int],
    critic_hidden: list[int],
    policy_lr: float,
    critic_lr: float,
    init: str,
) -> Networks:
    """`bottleneck` is the agent's d_z, which this network does not have: BN (d_z = 5) and H-TD3 need `mlp`."""
    if bottleneck != NO_BOTTLENECK:
        raise ValueError(
            f"agent.bottleneck: network 'plain' has no bottleneck layer for d_z = {bottleneck} "
            f"(BN and H-TD3 need network=mlp, low_lr or shallow_bottleneck)"
        )
    policy = PlainPolicy(observation_dim + goal_dim, action_dim, n_actions, list(policy_hidden), init)
    return networks(policy, observation_dim + goal_dim, action_dim, critic_hidden, init, policy_lr, critic_lr)
