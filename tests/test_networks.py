"""Network initialisation: Keras Dense's glorot-uniform with zero biases (the thesis's TensorFlow code), or nn.Linear's."""
import math

import pytest
import torch
from torch import nn

from components.networks import EnsembleLinear, SequencePolicy, TwinCritic, glorot_bound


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
