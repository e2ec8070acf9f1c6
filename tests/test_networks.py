"""Network initialisation: Keras Dense's glorot-uniform with zero biases (the thesis's TensorFlow code), or
nn.Linear's."""

import math

import pytest
import torch
from torch import nn

from components.networks import EnsembleLinear, PlainPolicy, SequencePolicy, TwinCritic, glorot_bound


def layers_of(policy: SequencePolicy, critic: TwinCritic):
    """(weight [.., fan_in, fan_out] view, bias, fan_in, fan_out) of every layer, policy and critics alike."""
    for layer in policy.modules():
        if isinstance(layer, nn.Linear):
            yield layer.weight.T, layer.bias, layer.in_features, layer.out_features
    for layer in critic.layers:
        yield layer.weight, layer.bias, layer.weight.shape[1], layer.weight.shape[2]


def test_glorot_bound_is_keras_limit():
    assert glorot_bound(500, 500) == pytest.approx(math.sqrt(6 / 1000))
    assert glorot_bound(13, 7) == pytest.approx(math.sqrt(0.3))


def test_glorot_uniform_initialises_every_layer_with_zero_biases():
    torch.manual_seed(0)
    policy = SequencePolicy(30, 7, 5, [200, 200], 5, [200, 200], "glorot_uniform")
    critic = TwinCritic(37, [500, 500, 500, 500], "glorot_uniform")
    for weight, bias, fan_in, fan_out in layers_of(policy, critic):
        bound = math.sqrt(6 / (fan_in + fan_out))
        assert bias.abs().max().item() == 0.0
        assert weight.abs().max().item() <= bound
        if weight.numel() > 10000:  # U(-b, b) has std b / sqrt(3)
            assert weight.std().item() == pytest.approx(bound / math.sqrt(3), rel=0.03)


def test_torch_default_is_exactly_nn_linear():
    """Same seed, same draws as plain nn.Linear layers: the runs measured before the option existed are reproduced."""
    torch.manual_seed(3)
    policy = SequencePolicy(6, 2, 3, [8], 4, [8], "torch_default")
    torch.manual_seed(3)
    reference = [nn.Linear(6, 8), nn.Linear(8, 4), nn.Linear(4, 8), nn.Linear(8, 6)]
    ours = [layer for layer in policy.modules() if isinstance(layer, nn.Linear)]
    for mine, theirs in zip(ours, reference, strict=True):
        assert torch.equal(mine.weight, theirs.weight) and torch.equal(mine.bias, theirs.bias)


def test_torch_default_ensemble_layer_uses_nn_linear_bounds():
    torch.manual_seed(0)
    layer = EnsembleLinear(2, 400, 300, "torch_default")
    bound = 1 / math.sqrt(400)
    for tensor in (layer.weight, layer.bias):
        assert tensor.abs().max().item() <= bound
    assert layer.weight.std().item() == pytest.approx(bound / math.sqrt(3), rel=0.03)
    assert layer.bias.abs().min().item() > 0  # drawn, not zero


def test_unknown_initialisation_is_refused():
    with pytest.raises(ValueError, match="network.init: 'xavier' is not one of glorot_uniform, torch_default"):
        TwinCritic(4, [8], "xavier")


def layout(module: nn.Sequential):
    """(kind, size) per layer: ("Linear", out_features) or (activation name, None)."""
    return [(type(m).__name__, m.out_features if isinstance(m, nn.Linear) else None) for m in module]


def composed_networks(network, **dims):
    from platform.build import build
    from platform.paths import CONFIG_DIR

    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        cfg = compose("config", overrides=[f"network={network}"])
    return cfg, build(
        "network", "network", cfg.network, observation_dim=25, goal_dim=4, action_dim=7, n_actions=1, bottleneck=200
    )


def test_plain_network_is_td3s_400_300_without_a_bottleneck():
    cfg, networks = composed_networks("plain")
    policy, critic = networks.policy, networks.critic
    assert isinstance(policy, PlainPolicy) and policy.bottleneck is None
    assert layout(policy.high) == [("Linear", 400), ("ReLU", None), ("Linear", 300), ("ReLU", None)]
    assert layout(policy.low) == [("Linear", 7), ("Tanh", None)]  # the output layer, no z layer before it
    assert [layer.weight.shape[2] for layer in critic.layers] == [400, 300, 1] and critic.layers[0].weight.shape[
        1
    ] == 29 + 7
    assert cfg.network.init == "torch_default" and policy.high[0].bias.abs().min() > 0  # nn.Linear's, biases drawn


def test_shallow_network_is_the_thesis_codes_200_relu_200_relu_tanh():
    cfg, networks = composed_networks("shallow")
    policy, critic = networks.policy, networks.critic
    assert layout(policy.high) == [("Linear", 200), ("ReLU", None), ("Linear", 200), ("ReLU", None)]
    assert layout(policy.low) == [("Linear", 7), ("Tanh", None)]
    assert [layer.weight.shape[2] for layer in critic.layers] == [500, 500, 500, 500, 1]
    assert cfg.network.init == "glorot_uniform" and all(
        m.bias.abs().max() == 0 for m in policy.modules() if isinstance(m, nn.Linear)
    )
    # The platform's earlier shallow, with a tanh z layer, is still there under its own name.
    _, earlier = composed_networks("shallow_bottleneck")
    assert layout(earlier.policy.high) == [("Linear", 200), ("ReLU", None), ("Linear", 200), ("Tanh", None)]
    assert layout(earlier.policy.low) == [("Linear", 7), ("Tanh", None)]


@pytest.mark.parametrize(
    "policy",
    [SequencePolicy(6, 3, 2, [16], 5, [16], "glorot_uniform"), PlainPolicy(6, 3, 2, [16, 12], "torch_default")],
)
def test_pre_tanh_is_the_output_layers_pre_activation(policy):
    torch.manual_seed(0)
    x = torch.randn(64, 6) * 3
    with torch.no_grad():
        z = policy.high(x)
        pre_tanh, action = policy.pre_tanh(z), policy(x)
        assert pre_tanh.shape == action.shape == (64, 2, 3)
        assert torch.equal(torch.tanh(pre_tanh), action)
        by_hand = policy.low[:-1](z)  # up to the last Linear's output
        assert torch.equal(pre_tanh, by_hand.unflatten(-1, (2, 3)))
        unsaturated = action.abs() < 0.999
        assert unsaturated.float().mean() > 0.5
        assert torch.allclose(pre_tanh[unsaturated], torch.atanh(action[unsaturated]), atol=1e-3)
