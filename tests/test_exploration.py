"""BernoulliGaussianNoise (eq. 6.19, 6.23-6.24): how often it explores, how large and where the noise is."""
import math

import pytest
import torch

from components.exploration import BernoulliGaussianNoise
from components.networks import SequencePolicy

# Std of a normal truncated at +-2 sigma, relative to sigma: sqrt(1 - 2 * 2 phi(2) / (2 Phi(2) - 1)).
PHI2 = math.exp(-2.0) / math.sqrt(2 * math.pi)
TRUNCATED_STD_FACTOR = math.sqrt(1 - 4 * PHI2 / math.erf(2 / math.sqrt(2)))


def zero_policy(n_actions=3, bottleneck=5):
    """A real policy whose output is 0 (last layers zeroed): noise is then the whole action, never clipped."""
    policy = SequencePolicy(6, 4, n_actions, [8], bottleneck, [8], "glorot_uniform")
    torch.nn.init.zeros_(policy.low[-2].weight)
    torch.nn.init.zeros_(policy.low[-2].bias)
    return policy


def draw(noise, calls=4000, envs=10, n_actions=3):
    policy, x = zero_policy(n_actions), torch.randn(envs, 6)
    with torch.no_grad():
        outs = [noise(policy, x) for _ in range(calls)]
    return {key: torch.stack([o[key] for o in outs]) for key in outs[0]}


def test_explore_frequency_and_noise_std():
    noise = BernoulliGaussianNoise(p_explore=0.3, action_std=0.5)
    noise.seed(0)
    out = draw(noise)
    calls = out["explored"].numel()
    frequency = out["explored"].float().mean().item()
    assert abs(frequency - 0.3) < 4 * math.sqrt(0.3 * 0.7 / calls)
    exploring = out["action"][out["explored"]]
    greedy = out["action"][~out["explored"]]
    assert greedy.abs().max() == 0  # greedy calls carry no noise at all
    assert exploring.std().item() == pytest.approx(0.5 * TRUNCATED_STD_FACTOR, rel=0.02)
    assert exploring.abs().max() <= 1.0  # truncated at 2 std = 1.0
    # Noise is drawn per action of the sequence, not once per movement.
    assert not torch.equal(exploring[:, 0], exploring[:, 1])


def test_noise_placement_frequencies():
    noise = BernoulliGaussianNoise(p_explore=0.5, p_noise_on_z=0.25)
    noise.seed(1)
    out = draw(noise, calls=3000)
    calls = out["explored"].numel()
    for key, p in (("on_z", 0.5 * 0.25), ("on_actions", 0.5 * 0.75)):
        assert abs(out[key].float().mean().item() - p) < 4 * math.sqrt(p * (1 - p) / calls), key
    assert not (out["on_z"] & out["on_actions"]).any()


def test_same_seed_same_noise():
    a, b = BernoulliGaussianNoise(p_explore=0.5), BernoulliGaussianNoise(p_explore=0.5)
    a.seed(7), b.seed(7)
    assert torch.equal(draw(a, calls=20)["action"], draw(b, calls=20)["action"])


@pytest.mark.parametrize("key,value", [("p_explore", 1.5), ("p_explore", -0.1), ("p_noise_on_z", 2.0), ("action_std", -1.0)])
def test_out_of_range_values_name_their_key(key, value):
    with pytest.raises(ValueError, match=f"exploration.{key}"):
        BernoulliGaussianNoise(**{"p_explore": 0.1, key: value})
