"""Prediction-based intrinsic rewards (Figs. 4.1, 4.2 b-c): the reward modes on hand-computed errors, the error
measured on the true next state, online learning of the forward model, and one-line config errors."""

import copy
from pathlib import Path
from platform.build import ConfigError, build

import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict

from components.intrinsic import (
    IntrinsicConfig,
    PredictionErrorReward,
    intrinsic_reward,
    prediction_error,
)

CONF = Path(__file__).resolve().parents[1] / "conf" / "intrinsic"
ERRORS = torch.tensor([0.0, 0.01, 0.02, 0.5])


@pytest.mark.parametrize(
    "mode, target, expected",
    [
        ("maximize", 0.0, [0.0, 0.01, 0.02, 0.5]),
        ("minimize", 0.0, [0.0, -0.01, -0.02, -0.5]),
        ("target", 0.01, [-0.01, 0.0, -0.01, -0.49]),
        ("target", 0.015, [-0.015, -0.005, -0.005, -0.485]),
    ],
)
def test_reward_modes_on_hand_computed_errors(mode, target, expected):
    assert torch.allclose(intrinsic_reward(ERRORS, mode, target), torch.tensor(expected), atol=1e-7)


def test_learning_progress_is_the_error_before_minus_after():
    before, after = torch.tensor([0.3, 0.2]), torch.tensor([0.1, 0.25])
    assert torch.allclose(intrinsic_reward(before, "progress", error_after=after), torch.tensor([0.2, -0.05]))


def test_the_error_is_the_euclidean_norm_of_the_difference():
    assert prediction_error(torch.tensor([[1.0, 1.0, 0.0]]), torch.tensor([[4.0, 5.0, 0.0]])).item() == 5.0


def transitions(observation, next_observation, action):
    n = observation.shape[0]
    return TensorDict(
        observation=observation,
        action=action,
        next=TensorDict(observation=next_observation, reward=torch.zeros(n, 1), batch_size=[n]),
        batch_size=[n],
    )


def identity_model(reward: PredictionErrorReward) -> PredictionErrorReward:
    """Zero the MLP's last layer: the model predicts s_hat' = s."""
    last = reward.model.module.change[-1]
    torch.nn.init.zeros_(last.weight)
    torch.nn.init.zeros_(last.bias)
    return reward


def test_the_error_is_measured_on_the_true_next_state():
    # s_hat' = s, so e = ||s' - s||: 5 for the (3, 4) step; 0 if it were measured against s, and something else if
    # the prediction were compared with anything but the next observation that the world returned
    reward = identity_model(PredictionErrorReward(IntrinsicConfig(mode="maximize"), observation_dim=3, action_dim=2))
    s = torch.tensor([[1.0, 2.0, -1.0], [0.5, 0.5, 0.5]])
    s_next = s + torch.tensor([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]])
    out = reward(transitions(s, s_next, torch.ones(2, 2)))
    assert torch.allclose(out["next", "prediction_error"], torch.tensor([[5.0], [0.0]]))
    assert torch.allclose(out["next", "reward"], torch.tensor([[5.0], [0.0]]))  # the error before the update


def test_each_call_trains_the_model_on_the_transitions_it_rewards():
    torch.manual_seed(0)
    config = IntrinsicConfig(mode="minimize", hidden=(32, 32), lr=3e-3)
    reward = PredictionErrorReward(config, observation_dim=4, action_dim=2)
    s, a = torch.randn(64, 4), torch.rand(64, 2) * 2 - 1
    s_next = s + 0.1 * torch.cat([a, -a], dim=1)  # a deterministic world: the change is linear in the action
    batch = transitions(s, s_next, a)
    first = reward.error(batch).mean().item()
    for _ in range(200):
        out = reward(batch.clone())
    assert reward.error(batch).mean().item() < 0.1 * first
    assert torch.allclose(out["next", "reward"], -out["next", "prediction_error"])


def test_progress_rewards_the_error_drop_of_the_update_on_the_same_transitions():
    torch.manual_seed(1)
    reward = PredictionErrorReward(IntrinsicConfig(mode="progress", updates=3), observation_dim=3, action_dim=1)
    twin = copy.deepcopy(reward)
    s, a = torch.randn(8, 3), torch.randn(8, 1)
    batch = transitions(s, s + a, a)
    before = twin.error(batch)
    twin.learn(batch)
    after = twin.error(batch)
    out = reward(batch.clone())
    assert torch.allclose(out["next", "prediction_error"].squeeze(-1), before)
    assert torch.allclose(out["next", "reward"].squeeze(-1), before - after)
    assert (before - after).mean() > 0  # three Adam steps on the batch lowered its error


@pytest.mark.parametrize("path", sorted(CONF.glob("*.yaml")), ids=lambda path: path.stem)
def test_every_intrinsic_yaml_builds(path):
    cfg = OmegaConf.to_container(OmegaConf.load(path))
    reward = build("intrinsic", "intrinsic", cfg, observation_dim=37, action_dim=4)
    assert reward.config.mode == path.stem and reward.config == IntrinsicConfig(
        **{k: cfg[k] for k in cfg if k != "name"}
    )


@pytest.mark.parametrize(
    "override, key",
    [
        ({"mode": "surprise"}, "intrinsic.mode"),
        ({"mode": "target", "target_error": -0.01}, "intrinsic.target_error"),
        ({"lr": 0.0}, "intrinsic.lr"),
        ({"hidden": []}, "intrinsic.hidden"),
        ({"horizon": 3}, "intrinsic.horizon"),
        ({"name": "curiosity"}, "intrinsic.name"),
    ],
)
def test_a_bad_value_is_one_line_naming_the_key(override, key):
    with pytest.raises(ConfigError) as error:
        build("intrinsic", "intrinsic", {"name": "prediction_error", **override}, observation_dim=3, action_dim=2)
    assert str(error.value).startswith(f"{key}:") and "\n" not in str(error.value)
