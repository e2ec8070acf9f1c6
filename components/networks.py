"""Actor and critic networks of Chapter 6 (section 6.5.3 and the facts file's real layer layout).

One policy class covers the thesis's three actors: plain (n = 1), action-sequence (n > 1, eq. 6.14) and
bottleneck (small d_z, eqs. 6.21-6.22).  It is always two halves around a tanh layer z:
`high` maps (s, g) to z and `low` maps z to n actions, so H-TD3 can train the halves separately.
"""
from __future__ import annotations

import math

import torch
from torch import nn

from components.registry import register


INITIALISATIONS = ("glorot_uniform", "torch_default")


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


class SequencePolicy(nn.Module):
    """pi_theta(s, g) = pi_L(pi_H(s, g)) -> n actions in [-1, 1] (eqs. 6.14, 6.21-6.22).

    Thesis layout: Dense 200 ReLU, 200 ReLU, d_z tanh (the bottleneck z), 200 ReLU, 200 ReLU, tanh output.
    """

    def __init__(
        self, input_dim: int, action_dim: int, n_actions: int, hidden_high: list[int], bottleneck: int, hidden_low: list[int], init: str
    ):
        super().__init__()
        check_initialisation(init)
        self.action_dim, self.n_actions, self.bottleneck = action_dim, n_actions, bottleneck
        self.high = mlp([input_dim, *hidden_high, bottleneck], nn.Tanh, init)
        self.low = mlp([bottleneck, *hidden_low, action_dim * n_actions], nn.Tanh, init)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        """z [..., d_z] -> action sequence [..., n, action_dim]."""
        return self.low(z).unflatten(-1, (self.n_actions, self.action_dim))

    def forward(self, observation_goal: torch.Tensor) -> torch.Tensor:
        return self.decode(self.high(observation_goal))


class EnsembleLinear(nn.Module):
    """`members` independent linear layers applied in one batched matmul (the twin critics of TD3)."""

    def __init__(self, members: int, fan_in: int, fan_out: int, init: str):
        super().__init__()
        glorot = init == "glorot_uniform"  # else torch_default: nn.Linear's U(+-1/sqrt(fan_in)) for both, per member
        bound = glorot_bound(fan_in, fan_out) if glorot else 1.0 / math.sqrt(fan_in)
        self.weight = nn.Parameter(torch.empty(members, fan_in, fan_out).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.zeros(members, 1, fan_out) if glorot else torch.empty(members, 1, fan_out).uniform_(-bound, bound))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.baddbmm(self.bias, x, self.weight)


class TwinCritic(nn.Module):
    """Q_w0, Q_w1 (s, g, a): 4 x Dense 500 ReLU + linear output each (the text's "5 layers").

    Both critics run in one batched matmul per layer, which is what makes critic updates, two thirds of
    a run's time, about twice as fast on a CPU as two separate networks.
    """

    def __init__(self, input_dim: int, hidden: list[int], init: str, members: int = 2):
        super().__init__()
        check_initialisation(init)
        sizes = [input_dim, *hidden, 1]
        self.members = members
        self.layers = nn.ModuleList(EnsembleLinear(members, a, b, init) for a, b in zip(sizes[:-1], sizes[1:]))

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        """inputs [..., input_dim] -> values [members, ...]."""
        batch_shape = inputs.shape[:-1]
        x = inputs.reshape(1, -1, inputs.shape[-1]).expand(self.members, -1, -1)
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i < len(self.layers) - 1:
                x = torch.relu(x)
        return x.reshape(self.members, *batch_shape)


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
) -> dict:
    """Returns the policy, the twin critics (on state, goal, one action) and their learning rates.

    `make_critic(d)` builds more twin critics of the same layout on (state, goal, d values), for agents
    whose critics judge something other than one action: H-TD3's Q_H(s, g, z) (eq. 6.25).
    """
    policy = SequencePolicy(
        observation_dim + goal_dim, action_dim, n_actions, list(policy_hidden_high), bottleneck, list(policy_hidden_low), init
    )

    def make_critic(judged_dim: int) -> TwinCritic:
        return TwinCritic(observation_dim + goal_dim + judged_dim, list(critic_hidden), init)

    return {"policy": policy, "critic": make_critic(action_dim), "make_critic": make_critic, "policy_lr": policy_lr, "critic_lr": critic_lr}
