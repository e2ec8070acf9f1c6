"""Prediction-based intrinsic motivation (section 4.2.2; Fig. 4.2 b, c): a forward model T(s, a) -> s_hat', trained
online on the agent's own transitions, and a reward made from its prediction error

    e = ||s' - s_hat'||_2                                   (Fig. 4.2 c)

measured on the true next state s' that the world returned. The reward modes of Fig. 4.1 (b-e), and the learning
progress of Fig. 4.2 (c):

    maximize   r = e
    minimize   r = -e
    target     r = -|e - e*|                                (e* = 0.01 or 0.015 in Fig. 4.1 c, d)
    progress   r = e_before - e_after                       (the error before minus after the model's update)

`target`: the thesis gives e* but not the form. -|e - e*| (not -(e - e*)^2) keeps the reward in units of the
error, as maximize and minimize are, so one learner's settings serve all modes; a square would shrink it to
~1e-4 near e* ~ 0.01, and its pull towards e* would vanish where the agent is.

Online: each call rewards a batch of fresh transitions with the model as it is, then takes `updates` Adam steps on
that batch (Schmidhuber 1991's predictor learns from every step as it happens), so a transition's reward is the
surprise the agent caused when it acted; a replay buffer keeps it as computed then.
"""

from __future__ import annotations

import dataclasses

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torchrl.modules import MLP

from components.registry import register

MODES = ("maximize", "minimize", "target", "progress")
OBSERVATION, ACTION = "observation", "action"
NEXT_OBSERVATION = ("next", "observation")
PREDICTED = "predicted_next_observation"
ERROR, REWARD = ("next", "prediction_error"), ("next", "reward")


def prediction_error(predicted: torch.Tensor, true_next: torch.Tensor) -> torch.Tensor:
    """e = ||s' - s_hat'||_2 over the last dimension (Fig. 4.2 c): [..., d] -> [...]."""
    return torch.linalg.vector_norm(true_next - predicted, dim=-1)


def intrinsic_reward(
    error: torch.Tensor, mode: str, target_error: float = 0.0, error_after: torch.Tensor | None = None
) -> torch.Tensor:
    """The reward of Fig. 4.1 (b-e) from the prediction error `error`; `progress` needs the error after the update
    (Fig. 4.2 c)."""
    if mode == "maximize":
        return error
    if mode == "minimize":
        return -error
    if mode == "target":
        return -(error - target_error).abs()
    if mode == "progress":
        if error_after is None:
            raise ValueError("intrinsic.mode: progress needs the error after the model's update")
        return error - error_after
    raise ValueError(f"intrinsic.mode: {mode!r} is not one of {', '.join(MODES)}")


class NextState(torch.nn.Module):
    """s_hat' = s + f([s, a]): the MLP predicts the change, which is small between control steps, so an untrained
    model already predicts 'nothing moves' rather than noise."""

    def __init__(self, observation_dim: int, action_dim: int, hidden: tuple[int, ...]):
        super().__init__()
        self.change = MLP(
            in_features=observation_dim + action_dim,
            out_features=observation_dim,
            num_cells=list(hidden),
            activation_class=torch.nn.ReLU,
        )

    def forward(self, observation: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return observation + self.change(torch.cat([observation, action], dim=-1))


class ForwardModel(TensorDictModule):
    """T(s, a) -> s_hat' (Fig. 4.2 b) as a TorchRL module: reads "observation" and "action", writes
    "predicted_next_observation"."""

    def __init__(self, observation_dim: int, action_dim: int, hidden: tuple[int, ...]):
        super().__init__(
            NextState(observation_dim, action_dim, hidden), in_keys=[OBSERVATION, ACTION], out_keys=[PREDICTED]
        )


@dataclasses.dataclass(frozen=True)
class IntrinsicConfig:
    """The reward rule and its forward model's training (conf/intrinsic/*.yaml)."""

    mode: str = "maximize"
    target_error: float = 0.01  # e*, read by mode=target only
    hidden: tuple = (256, 256)  # the forward model's hidden layers
    lr: float = 1e-3  # Adam
    updates: int = 1  # Adam steps on each batch of fresh transitions

    def __post_init__(self):
        object.__setattr__(self, "hidden", tuple(self.hidden))  # YAML gives a list
        if self.mode not in MODES:
            raise ValueError(f"intrinsic.mode: {self.mode!r} is not one of {', '.join(MODES)}")
        if not self.target_error >= 0:
            raise ValueError(f"intrinsic.target_error: an error is >= 0, got {self.target_error}")
        if not self.lr > 0:
            raise ValueError(f"intrinsic.lr: must be > 0, got {self.lr}")
        if self.updates < 1:
            raise ValueError(f"intrinsic.updates: must be >= 1, got {self.updates}")
        if not self.hidden or any(not isinstance(width, int) or width < 1 for width in self.hidden):
            raise ValueError(f"intrinsic.hidden: needs one or more layer widths >= 1, got {list(self.hidden)}")


class PredictionErrorReward(TensorDictModuleBase):
    """The online step of prediction-based IM on a batch of transitions (any batch shape, as `env.step` returns them:
    "observation", "action" and ("next", "observation")): reward each with the model's error on its true next
    state, then train the model on them. Writes ("next", "prediction_error") (before the update) and
    ("next", "reward"), replacing the world's reward."""

    in_keys = [OBSERVATION, ACTION, NEXT_OBSERVATION]
    out_keys = [ERROR, REWARD]

    def __init__(self, config: IntrinsicConfig, observation_dim: int, action_dim: int):
        super().__init__()
        self.config = config
        self.model = ForwardModel(observation_dim, action_dim, config.hidden)
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=config.lr)

    def _errors(self, transitions: TensorDictBase) -> torch.Tensor:
        # the model's network on the tensors themselves: a tensordict round trip costs more than the small MLP
        predicted = self.model.module(transitions[OBSERVATION], transitions[ACTION])
        return prediction_error(predicted, transitions[NEXT_OBSERVATION])

    def error(self, transitions: TensorDictBase) -> torch.Tensor:
        """e of each transition [*batch] under the model as it is (no update)."""
        with torch.no_grad():
            return self._errors(transitions)

    def learn(self, transitions: TensorDictBase) -> float:
        """`updates` Adam steps on the mean squared error e^2 over the batch; returns the last step's loss."""
        for _ in range(self.config.updates):
            loss = self._errors(transitions).square().mean()
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
        return loss.item()

    def forward(self, transitions: TensorDictBase) -> TensorDictBase:
        error = self.error(transitions)
        self.learn(transitions)
        after = self.error(transitions) if self.config.mode == "progress" else None
        reward = intrinsic_reward(error, self.config.mode, self.config.target_error, after)
        transitions.set(ERROR, error.unsqueeze(-1))
        transitions.set(REWARD, reward.unsqueeze(-1))
        return transitions


@register("intrinsic", "prediction_error", "prediction-error reward of a forward model T(s, a) (Figs. 4.1, 4.2 b-c)")
def make_prediction_error(config: IntrinsicConfig, observation_dim: int, action_dim: int) -> PredictionErrorReward:
    return PredictionErrorReward(config, observation_dim, action_dim)
