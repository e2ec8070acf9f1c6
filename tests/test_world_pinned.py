"""Pins the arm-and-buttons world's difficulty, so an edit that makes the task easier or harder fails here
instead of silently changing the experiment behind Table 6.1.

Measured with these exact seeds (80 episodes each, WorldSpec defaults): doing nothing toggles nothing and
succeeds only when the random initial buttons already match the random goal (10.0%, chance 1/16); a
uniformly random policy toggles 0.81 buttons per episode and toggles at least once in 45% of episodes.
The bands are wide enough for floating-point differences between machines, narrow enough that a change of
button size, height, travel, home pose, reset randomisation or actuator strength leaves them.
Reachability of every button is pinned by tests/test_arm_buttons.py (the arm presses each one).
"""
import pytest

from components.envs.arm_buttons import make_arm_buttons
from components.envs.arm_buttons.difficulty import episode_statistics


@pytest.fixture(scope="module")
def statistics():
    result = {}
    for policy in ("nothing", "random"):
        env = make_arm_buttons(num_envs=40, seed=2024)
        result[policy] = episode_statistics(env, policy, rounds=2, seed=5)
        env.close()
    return result


def test_doing_nothing_toggles_nothing_and_succeeds_by_chance_only(statistics):
    nothing = statistics["nothing"]
    assert nothing["toggles_per_episode"] == 0.0
    assert 0.02 <= nothing["success"] <= 0.15  # 1/16 = 0.0625 in expectation; 0.100 measured on these seeds
    assert nothing["success_final"] == nothing["success"]


def test_random_policy_toggle_rate_is_pinned(statistics):
    random = statistics["random"]
    assert 0.55 <= random["toggles_per_episode"] <= 1.1  # 0.81 measured
    assert 0.30 <= random["episodes_with_a_toggle"] <= 0.60  # 0.45 measured
    assert random["success"] <= 0.25  # random flailing does not solve the task
