"""Critic-target maths (eqs. 6.13, 6.20) against values computed by hand.

The episode: 4 steps, gamma = 0.5, rewards r = [1, 2, 3, 4], bootstrap values Q'[i+1] = [10, 20, 30, 40],
explore mask [1, 0, 0, 1].
"""

import math

import pytest
import torch

from components.targets import CriticTarget, bootstrap_points, one_step_targets

GAMMA = 0.5
REWARD = torch.tensor([[1.0, 2.0, 3.0, 4.0]])
NEXT_VALUE = torch.tensor([[10.0, 20.0, 30.0, 40.0]])
EXPLORED = torch.tensor([[True, False, False, True]])


def rule(name, **kw):
    return CriticTarget(name, **kw)


def targets_of(target: CriticTarget, explored=EXPLORED, noise_norm=None):
    noise_norm = torch.zeros(explored.shape) if noise_norm is None else noise_norm
    return target.targets(REWARD, NEXT_VALUE, target.lambdas(target.alphas(explored, noise_norm)), GAMMA)


def test_one_step_by_hand():
    # r + gamma Q' = [1 + 5, 2 + 10, 3 + 15, 4 + 20]
    assert one_step_targets(REWARD, NEXT_VALUE, GAMMA).tolist() == [[6.0, 12.0, 18.0, 24.0]]
    assert targets_of(rule("one_step")).tolist() == [[6.0, 12.0, 18.0, 24.0]]


def test_ada_step_current_flag_by_hand():
    # T3 = 4 + .5*40 = 24 (episode end bootstraps); T2 = 3 + .5*T3 = 15 (greedy: carry on);
    # T1 = 2 + .5*T2 = 9.5; T0 = 1 + .5*10 = 6 (exploring: bootstrap).
    assert targets_of(rule("ada_step", alpha="binary")).tolist() == [[6.0, 9.5, 15.0, 24.0]]


def test_ada_step_next_flag_by_hand():
    # lambda_i = 1 - alpha_{i+1} = [1, 1, 0, 0]: T3 = 24, T2 = 3 + .5*30 = 18, T1 = 2 + .5*18 = 11, T0 = 1 + .5*11 = 6.5
    assert targets_of(rule("ada_step", alpha="binary", flag="next")).tolist() == [[6.5, 11.0, 18.0, 24.0]]


def test_ada_step_soft_alpha_by_hand():
    # alpha0 = 1 - exp(-0.02 / 0.01); T0 = 1 + .5 * (alpha0 * 10 + (1 - alpha0) * 9.5)
    noise = torch.tensor([[0.02, 0.0, 0.0, 0.01]])
    alpha0 = 1 - math.exp(-2.0)
    expected = [1 + 0.5 * (alpha0 * 10 + (1 - alpha0) * 9.5), 9.5, 15.0, 24.0]
    got = targets_of(rule("ada_step", alpha="soft", alpha_limit=0.01), noise_norm=noise)
    assert got[0].tolist() == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("flag", ["current", "next"])
def test_ada_step_equals_one_step_when_every_step_explores(flag):
    all_explore = torch.ones(3, 150, dtype=torch.bool)
    reward, value = torch.randn(3, 150), torch.randn(3, 150)
    ada = rule("ada_step", alpha="binary", flag=flag)
    got = ada.targets(reward, value, ada.lambdas(ada.alphas(all_explore, torch.ones(3, 150))), 0.965)
    assert torch.equal(got, one_step_targets(reward, value, 0.965))


def test_last_step_always_bootstraps():
    lmbda = rule("ada_step", flag="current").lambdas(torch.zeros(2, 5))  # all greedy
    assert lmbda[:, -1].eq(0).all() and lmbda[:, :-1].eq(1).all()


def test_bootstrap_points_by_hand():
    binary = rule("ada_step", alpha="binary")
    lmbda = binary.lambdas(binary.alphas(EXPLORED, torch.zeros(1, 4)))  # [0, 1, 1, 0]
    index, partial_return, discount = bootstrap_points(REWARD, lmbda, GAMMA)
    assert index.tolist() == [[0, 3, 3, 3]]
    assert partial_return.tolist() == [[1.0, 2 + 0.5 * 3 + 0.25 * 4, 3 + 0.5 * 4, 4.0]]
    assert discount.tolist() == [[0.5, 0.125, 0.25, 0.5]]


def test_sample_time_form_equals_recursion_for_binary_alpha():
    torch.manual_seed(0)
    explored = torch.rand(5, 150) < 0.1
    reward, value = torch.randn(5, 150), torch.randn(5, 150)
    for flag in ("current", "next"):
        ada = rule("ada_step", alpha="binary", flag=flag)
        lmbda = ada.lambdas(ada.alphas(explored, torch.zeros(5, 150)))
        index, partial_return, discount = bootstrap_points(reward, lmbda, 0.965)
        rebuilt = partial_return + discount * value.gather(1, index)
        assert torch.allclose(rebuilt, ada.targets(reward, value, lmbda, 0.965), atol=1e-5)


@pytest.mark.parametrize("bad", [dict(alpha="fuzzy"), dict(flag="later"), dict(timing="never"), dict(alpha_limit=0.0)])
def test_bad_target_options_name_their_key(bad):
    with pytest.raises(ValueError, match=f"target.{next(iter(bad))}"):
        rule("ada_step", **bad)


def test_sample_timing_needs_binary_alpha():
    with pytest.raises(ValueError, match="target.alpha"):
        rule("ada_step", alpha="soft", timing="sample")
