"""Pins the arm-and-buttons world's difficulty, so an edit that makes the task easier or harder fails here
instead of silently changing the experiment behind Table 6.1.

Measured with these exact seeds (80 episodes each). The default world (the Chapter 6 code's: sensor buttons,
upright home): doing nothing toggles nothing and succeeds only when the random initial buttons already match
the random goal (6.25%, chance 1/16); a uniformly random policy toggles 0.93 buttons per episode and toggles
at least once in 54% of episodes; the arm reaches every button's band. The previous world
(experiment=previous_defaults: mechanical buttons, bent home): 10.0%, 0.81 and 45%; its reach is pinned by
tests/test_arm_buttons.py (the arm presses each cap). The bands are wide enough for floating-point differences
between machines, narrow enough that a change of button geometry, home pose, reset randomisation or actuator
strength leaves them.
"""

from pathlib import Path

import pytest
from omegaconf import OmegaConf

from components.envs.arm_buttons import make_arm_buttons
from components.envs.arm_buttons.difficulty import buttons_reached, episode_statistics

# the world measured before the Chapter 6 code's details: the env block of experiment=previous_defaults
PREVIOUS_WORLD = OmegaConf.to_container(
    OmegaConf.load(Path(__file__).resolve().parents[1] / "conf" / "experiment" / "previous_defaults.yaml").env
)
# per world: (do-nothing success band, random toggles per episode band, random episodes-with-a-toggle band)
PINS = {
    "chapter6": ({}, (0.02, 0.15), (0.70, 1.20), (0.40, 0.70)),  # 0.0625, 0.925, 0.54 measured
    "previous": (PREVIOUS_WORLD, (0.02, 0.15), (0.55, 1.10), (0.30, 0.60)),  # 0.100, 0.81, 0.45 measured
}


@pytest.fixture(scope="module", params=list(PINS))
def world(request):
    overrides, *bands = PINS[request.param]
    result = {}
    for policy in ("nothing", "random"):
        env = make_arm_buttons(num_envs=40, seed=2024, **overrides)
        result[policy] = episode_statistics(env, policy, rounds=2, seed=5)
        env.close()
    return result, bands


def test_doing_nothing_toggles_nothing_and_succeeds_by_chance_only(world):
    statistics, (success, _, _) = world
    nothing = statistics["nothing"]
    assert nothing["toggles_per_episode"] == 0.0
    assert success[0] <= nothing["success"] <= success[1]  # 1/16 = 0.0625 in expectation
    assert nothing["success_final"] == nothing["success"]


def test_random_policy_toggle_rate_is_pinned(world):
    statistics, (_, toggles, any_toggle) = world
    random = statistics["random"]
    assert toggles[0] <= random["toggles_per_episode"] <= toggles[1]
    assert any_toggle[0] <= random["episodes_with_a_toggle"] <= any_toggle[1]
    assert random["success"] <= 0.25  # random flailing does not solve the task


def test_every_sensor_button_can_be_reached():
    env = make_arm_buttons(num_envs=4, seed=0)
    assert buttons_reached(env) == [True, True, True, True]
    env.close()
