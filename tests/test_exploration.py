"""BernoulliGaussianNoise (eq. 6.19, 6.23-6.24): how often it explores, how large and where the noise is."""

import math

import pytest
import torch
from tensordict import TensorDict

from components.exploration import BernoulliGaussianNoise
from components.networks import SequencePolicy
from components.targets import truncated_normal

# Std of a normal truncated at +-2 sigma, relative to sigma: sqrt(1 - 2 * 2 phi(2) / (2 Phi(2) - 1)).
PHI2 = math.exp(-2.0) / math.sqrt(2 * math.pi)
TRUNCATED_STD_FACTOR = math.sqrt(1 - 4 * PHI2 / math.erf(2 / math.sqrt(2)))


def zero_policy(n_actions=3, bottleneck=5):
    """A real policy whose output is 0 (last layers zeroed): noise is then the whole action, never clipped."""
    policy = SequencePolicy(6, 4, n_actions, [8], bottleneck, [8], "glorot_uniform")
    torch.nn.init.zeros_(policy.low[-2].weight)
    torch.nn.init.zeros_(policy.low[-2].bias)
    return policy


def explore(noise, policy, x, calls=1):
    """`calls` calls of the exploring policy (TorchRL's TensorDictSequential(policy, noise)) on inputs x = (s, g)."""
    actor = noise.explorative(policy, policy.decode)
    with torch.no_grad():
        return [actor(TensorDict(observation=x, goal=x[:, :0], batch_size=x.shape[:1])) for _ in range(calls)]


def draw(noise, calls=4000, envs=10, n_actions=3):
    policy, x = zero_policy(n_actions), torch.randn(envs, 6)
    outs = explore(noise, policy, x, calls)
    return {key: torch.stack([o[key] for o in outs]) for key in outs[0].keys()}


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


@pytest.mark.parametrize(
    "key,value", [("p_explore", 1.5), ("p_explore", -0.1), ("p_noise_on_z", 2.0), ("action_std", -1.0)]
)
def test_out_of_range_values_name_their_key(key, value):
    with pytest.raises(ValueError, match=f"exploration.{key}"):
        BernoulliGaussianNoise(**{"p_explore": 0.1, key: value})


def test_normal_noise_is_untruncated():
    """exploration.noise=normal: N(0, 0.5^2) has |e| > 2 std = 1 in 4.6% of draws; the thesis's truncated noise
    never."""
    outs = {}
    for kind in ("normal", "truncated_normal"):
        noise = BernoulliGaussianNoise(p_explore=1.0, action_std=0.5, noise=kind, noise_norm="before_clip")
        noise.seed(0)
        outs[kind] = draw(noise, calls=500)
    # The zero policy's action is the noise itself, clipped to [-1, 1]; noise_norm (before_clip) is ||e|| of the
    # drawn e.
    beyond = (outs["normal"]["action"].abs() == 1.0).float().mean().item()
    assert beyond == pytest.approx(math.erfc(2 / math.sqrt(2)), abs=0.005)  # P(|e| > 2 sigma) = 0.0455
    assert (outs["truncated_normal"]["action"].abs() < 1.0).all()
    # ||e|| of 4 actions beyond 2 = ||(1, 1, 1, 1) x 2 std||, the most a truncated draw can reach (P = 0.3% here).
    assert outs["normal"]["noise_norm"].max() > 2.0 >= outs["truncated_normal"]["noise_norm"].max()
    assert math.sqrt(outs["normal"]["noise_norm"].square().mean().item() / 4) == pytest.approx(
        0.5, rel=0.02
    )  # E||e||^2 = 4 sigma^2


def test_noise_norm_after_clip_is_the_executed_deviation():
    """A policy that commands 0.9 everywhere: noise e moves it to clip(0.9 + e, -1, 1); after_clip measures
    ||clip(0.9 + e) - 0.9|| (the thesis code), before_clip ||e||. Same seed, same draws, so the same e."""
    policy = zero_policy(n_actions=1)
    torch.nn.init.constant_(policy.low[-2].bias, math.atanh(0.9))
    x = torch.randn(200, 6)
    results = {}
    for kind in ("after_clip", "before_clip"):
        noise = BernoulliGaussianNoise(p_explore=1.0, action_std=0.5, noise_norm=kind)
        noise.seed(3)
        (results[kind],) = explore(noise, policy, x)
    assert torch.equal(results["after_clip"]["action"], results["before_clip"]["action"])
    # Replay e: the call draws explore flags [N], noise-on-z flags [N], the z noise, then the action noise.
    generator = torch.Generator().manual_seed(3)
    torch.rand(200, generator=generator), torch.rand(200, generator=generator)
    truncated_normal((200, 5), 0.2, generator)
    e = truncated_normal((200, 1, 4), 0.5, generator)
    greedy = torch.full((200, 1, 4), 0.9)
    assert torch.allclose(results["before_clip"]["noise_norm"], e.norm(dim=-1), atol=1e-6)
    assert torch.allclose(
        results["after_clip"]["noise_norm"], ((greedy + e).clamp(-1, 1) - greedy).norm(dim=-1), atol=1e-6
    )
    clipped = ((greedy + e).abs() > 1).any(-1)
    assert clipped.float().mean() > 0.3  # e > 0.1 on one of 4 actions, often
    assert (results["after_clip"]["noise_norm"][clipped] < results["before_clip"]["noise_norm"][clipped] - 1e-4).all()


@pytest.mark.parametrize("key,value", [("noise", "uniform"), ("noise_norm", "sometimes")])
def test_unknown_noise_choices_name_their_key(key, value):
    with pytest.raises(ValueError, match=f"exploration.{key}: '{value}' is not one of"):
        BernoulliGaussianNoise(p_explore=0.1, **{key: value})
