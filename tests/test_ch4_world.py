"""The Chapter 4 world (two arms with skin, three cubes): contact classes on hand-placed bodies, determinism,
physics sanity (still at rest, cubes pushable), specs and its config."""

from pathlib import Path
from platform.build import ConfigError, build

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from components.envs.two_arms_cubes import ArenaSpec, TwoArmsCubesEnv
from components.envs.two_arms_cubes.env import OBSERVATION_DIM
from components.envs.two_arms_cubes.model import CUBES, JOINTS

CONF = Path(__file__).resolve().parents[1] / "conf" / "env" / "two_arms_cubes.yaml"
SHORT = ArenaSpec(episode_steps=30)
LINK = {"arm0 upper": 0, "arm0 fore": 1, "arm1 upper": 2, "arm1 fore": 3}
CUBE, ARM = 0, 1  # contact classes


def place(env, shoulders_elbows, cubes):
    """Every world at rest with arm joints (arm 0 shoulder, elbow, arm 1 shoulder, elbow; rad, arm 1 measured in its
    own frame, which faces -x) and cube poses (x, y, yaw)."""
    env.reset()
    qpos = env.model.qpos0.copy()
    qpos[env.layout.arm_qpos] = shoulders_elbows
    qpos[env.layout.cube_qpos.reshape(-1)] = np.asarray(cubes, dtype=float).reshape(-1)
    env.worlds.set(np.tile(qpos, (env.num_envs, 1)), np.zeros((env.num_envs, env.model.nv)))


def act(env, action):
    """One step of every world with the same action [JOINTS]; returns the step's output."""
    actions = torch.as_tensor(action, dtype=torch.float32).expand(env.num_envs, JOINTS)
    return env.step(TensorDict(action=actions, batch_size=[env.num_envs]))["next"]


def still_step(env):
    return act(env, [0.0] * JOINTS)


@pytest.fixture(scope="module")
def env():
    world = TwoArmsCubesEnv(num_envs=2, seed=0, spec=SHORT, num_threads=1)
    yield world
    world.close()


# Arm 0's shoulder is at (-0.25, 0), arm 1's at (+0.25, 0); links 0.2 m, capsules of radius 0.02; 6 cm cubes.
FAR_CUBES = [(-0.6, -0.35, 0.0), (0.6, -0.35, 0.0), (0.0, -0.35, 0.0)]


def test_an_arm_touching_a_cube_is_an_arm_cube_contact(env):
    # arm 0 straight along +x (forearm x in [-0.05, 0.15] at y = 0), arm 1 straight along +x, away from it; cube 0
    # centred 0.049 m above arm 0's forearm: 1 mm into it (0.02 capsule + 0.03 half edge)
    place(env, [0.0, 0.0, np.pi, 0.0], [(0.05, 0.049, 0.0), *FAR_CUBES[:2]])
    out = still_step(env)
    expected = torch.zeros(2, 4, 2, dtype=torch.bool)
    expected[:, LINK["arm0 fore"], CUBE] = True
    assert torch.equal(out["contacts"], expected)
    assert out["cube_contact"].all() and not out["self_contact"].any()
    skin = out["observation"][:, -4:]
    assert torch.equal(skin, torch.tensor([[0.0, 1.0, 0.0, 0.0]] * 2))


def test_an_arm_touching_the_other_arm_is_an_arm_arm_contact(env):
    # both arms straight, mirrored, at 47.6 deg up from the x axis: the tips' centres are 0.039 m apart, the caps
    # (radius 0.02 each) 1 mm into each other; the rest of the arms diverge downwards
    alpha = np.arccos((0.25 + 0.0195) / 0.4)
    place(env, [alpha, 0.0, -alpha, 0.0], FAR_CUBES)
    out = still_step(env)
    expected = torch.zeros(2, 4, 2, dtype=torch.bool)
    expected[:, [LINK["arm0 fore"], LINK["arm1 fore"]], ARM] = True
    assert torch.equal(out["contacts"], expected)
    assert out["self_contact"].all() and not out["cube_contact"].any()


def test_nothing_touching_is_no_contact(env):
    # both arms pointing outwards along the x axis, the cubes in the middle, clear of everything
    place(env, [np.pi, 0.0, np.pi, 0.0], [(0.0, 0.3, 0.0), (0.0, -0.3, 0.0), (0.0, 0.0, 0.3)])
    out = still_step(env)
    assert not out["contacts"].any() and not out["cube_contact"].any() and not out["self_contact"].any()
    assert not out["observation"][:, -4:].any()


def test_a_contact_in_any_substep_counts(env):
    # arm 0's forearm, straight at 0.5 rad, swings at top speed (6.25 rad/s, 0.31 rad per step) past a cube whose
    # inner face it grazes by 3 mm at angles 0.58-0.72 rad: the contact is over before the step's last instant
    place(env, [0.5, 0.0, np.pi, 0.0], [(-0.25 + 0.447 * np.cos(0.65), 0.447 * np.sin(0.65), 0.65), *FAR_CUBES[:2]])
    qvel = np.zeros((env.num_envs, env.model.nv))
    qvel[:, env.layout.arm_dof[0]] = env.spec.top_speed[0]
    env.worlds.set(env.worlds.qpos.copy(), qvel)
    out = env.step(TensorDict(action=torch.tensor([[1.0, 0.0, 0.0, 0.0]] * env.num_envs), batch_size=[2]))["next"]
    assert out["contacts"][:, LINK["arm0 fore"], CUBE].all()
    assert not env.worlds.sensordata[:, env.layout.skin].any()  # none in the step's last substep


def test_zero_torque_at_rest_holds_every_body_still(env):
    # arm 0 up and bent left, arm 1 down and bent right: no two bodies touch
    place(env, [np.pi / 2, -0.5, np.pi / 2, 1.0], [(0.0, 0.3, 0.2), (0.0, -0.3, -0.1), (-0.5, 0.1, 0.0)])
    start = env.worlds.qpos.copy()
    for _ in range(10):
        still_step(env)
    assert np.abs(env.worlds.qpos - start).max() < 1e-9


def test_an_arm_pushes_a_cube_and_the_cube_stops_when_let_go(env):
    # arm 0 straight along +x, cube 0 1 cm above its forearm; full shoulder torque turns the arm up into it
    place(env, [0.0, 0.0, np.pi, 0.0], [(0.1, 0.06, 0.0), *FAR_CUBES[:2]])
    cube = env.layout.cube_qpos[0, :2]
    start = env.worlds.qpos[:, cube].copy()
    pushed = [act(env, [1.0, 0.0, 0.0, 0.0])["contacts"][:, LINK["arm0 fore"], CUBE] for _ in range(6)]
    assert torch.stack(pushed).any(dim=0).all()
    assert (np.linalg.norm(env.worlds.qpos[:, cube] - start, axis=1) > 0.02).all()
    for _ in range(10):  # turn the arm back down, away from the cube, and let the cube slide to a stop
        out = act(env, [-1.0, 0.0, 0.0, 0.0])
    assert not out["cube_contact"].any()
    assert np.abs(env.worlds.qvel[:, env.layout.cube_dof[0]]).max() < 1e-6


def rollout(seed: int, steps: int = 70, threads: int = 1):
    """Observations and contacts over `steps` steps (two resets at 30 steps per episode) of fixed random actions."""
    world = TwoArmsCubesEnv(num_envs=3, seed=seed, spec=SHORT, num_threads=threads)
    actions = torch.rand(steps, 3, JOINTS, generator=torch.Generator().manual_seed(123)) * 2 - 1
    observations, contacts = [], []
    td = world.reset()
    for action in actions:
        if world._t >= world.episode_steps:
            td = world.reset()
        td = world.step(td.set("action", action))["next"]
        observations.append(td["observation"])
        contacts.append(td["contacts"])
    world.close()
    return torch.stack(observations), torch.stack(contacts)


def test_the_same_seed_gives_the_same_trajectories_and_another_seed_other_ones():
    first, second, other = rollout(seed=4), rollout(seed=4), rollout(seed=5)
    assert torch.equal(first[0], second[0]) and torch.equal(first[1], second[1])
    assert not torch.equal(first[0], other[0])
    assert first[1].any()  # the random arms touched something: the contacts compared are not all empty


def test_the_thread_count_does_not_change_the_trajectories():
    one, two = rollout(seed=4, steps=30, threads=1), rollout(seed=4, steps=30, threads=2)
    assert torch.equal(one[0], two[0]) and torch.equal(one[1], two[1])


def test_reset_draws_nothing_overlapping_at_rest_within_reach():
    world = TwoArmsCubesEnv(num_envs=16, seed=7, spec=SHORT, num_threads=1)
    td = world.reset()
    assert not td["contacts"].any()
    assert not world.worlds.qvel.any()
    xy = world.worlds.qpos[:, world.layout.cube_qpos[:, :2]]  # [N, CUBES, 2]
    shoulders = np.array([[-0.25, 0.0], [0.25, 0.0]])
    reach = np.linalg.norm(xy[:, :, None, :] - shoulders, axis=-1).min(axis=-1)
    assert (reach <= world.spec.cube_reach).all()
    assert td["observation"].shape == (16, OBSERVATION_DIM) and xy.shape == (16, CUBES, 2)
    world.close()


def test_specs_hold():
    world = TwoArmsCubesEnv(num_envs=2, seed=0, spec=SHORT, num_threads=1)
    check_env_specs(world)
    world.close()


def test_the_yaml_mirrors_the_spec_and_builds_the_world():
    cfg = OmegaConf.to_container(OmegaConf.load(CONF))
    world = build("env", "env", cfg, seed=0)
    assert world.spec == ArenaSpec() and world.num_envs == cfg["num_envs"]
    world.close()


@pytest.mark.parametrize(
    "override, key",
    [({"elbow_range": 200.0}, "env.elbow_range"), ({"damping": [0.1]}, "env.damping"), ({"armz": 1}, "env.armz")],
)
def test_a_bad_world_value_is_one_line_naming_the_key(override, key):
    with pytest.raises(ConfigError) as error:
        build("env", "env", {"name": "two_arms_cubes", "num_threads": 1, **override}, seed=0)
    assert str(error.value).startswith(f"{key}:") and "\n" not in str(error.value)


def coloured_pixels(frame: np.ndarray) -> tuple[int, int]:
    """Pixels drawn in the contact colours: (red, blue)."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(((r > 170) & (g < 80) & (b < 80)).sum()), int(((b > 170) & (r < 80) & (g < 110)).sum())


def test_a_frame_marks_a_link_touching_a_cube_red_and_the_other_arm_blue(env):
    place(env, [0.0, 0.0, np.pi, 0.0], [(0.05, 0.049, 0.0), *FAR_CUBES[:2]])
    still_step(env)
    red, blue = coloured_pixels(env.render(0, width=320, height=210))
    assert red > 50 and blue == 0
    alpha = np.arccos((0.25 + 0.0195) / 0.4)
    place(env, [alpha, 0.0, -alpha, 0.0], FAR_CUBES)
    still_step(env)
    red, blue = coloured_pixels(env.render(0, width=320, height=210))
    assert blue > 50 and red == 0
    place(env, [np.pi, 0.0, np.pi, 0.0], [(0.0, 0.3, 0.0), (0.0, -0.3, 0.0), (0.0, 0.0, 0.3)])
    still_step(env)
    assert coloured_pixels(env.render(0, width=320, height=210)) == (0, 0)
