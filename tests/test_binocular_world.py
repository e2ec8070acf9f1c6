"""The Chapter 5 binocular world: joint errors (eqs. 5.1-5.4) on hand-set poses, the action sets and joint limits
of Table B.2, the reset draws of section 5.4.2, determinism, the homography renderer against MuJoCo's cameras,
and its config."""

from pathlib import Path
from platform.build import ConfigError, build

import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from components.envs.binocular import BinocularEnv, BinocularSpec
from components.envs.binocular.controlled import controlled_views
from components.envs.binocular.env import ACTION_COUNTS
from components.envs.binocular.homography import HomographyRenderer
from components.envs.binocular.mujoco_eyes import MujocoRenderer
from components.envs.binocular.world import CYCLOVERGENCE_ACTIONS, PAN_TILT_VERGENCE_ACTIONS

CONF = Path(__file__).resolve().parents[1] / "conf" / "env" / "binocular.yaml"
PX = 9 / 32  # deg per fine pixel
SMALL = BinocularSpec(procedural_textures=2)
STILL = [4, 4, 4, 2]  # the zero action of each joint


@pytest.fixture(scope="module")
def env():
    world = BinocularEnv(num_envs=2, seed=0, spec=SMALL)
    yield world
    world.close()


def act(env, indices):
    """One step of every world with the same action indices [4]; returns the step's output."""
    action = torch.tensor(indices).expand(env.num_envs, 4)
    return env.step(TensorDict(action=action, batch_size=[env.num_envs]))["next"]


def pose(env, joints=(0.0, 0.0, 0.0, 0.0), speeds=(0.0, 0.0), distance=2.0, screen_speed=(0.0, 0.0)):
    """Every world reset, then set to the given state (deg, deg/iteration, m), screen straight ahead."""
    env.reset()
    n = env.num_envs
    env.joints = torch.tensor(joints, dtype=torch.float64).repeat(n, 1)
    env.speeds = torch.tensor(speeds, dtype=torch.float64).repeat(n, 1)
    env.screen_distance = torch.full((n,), distance, dtype=torch.float64)
    env.screen_angles = torch.zeros(n, 2, dtype=torch.float64)
    env.screen_speed = torch.tensor(screen_speed, dtype=torch.float64).repeat(n, 1)


# --- joint errors, eqs. 5.1-5.4 ---


def test_joint_errors_on_a_hand_set_pose(env):
    # screen at 2 m: s_v = 2 atan(0.034 / 2) = 1.947869 deg; vergence 3 deg -> e_v = (3 - 1.947869) / 0.28125 px.
    # pan speed 2 px/it against a screen moving 1 px/it pan-wise: e_p = 1; tilt still against -2 px/it: e_t = 2
    pose(env, joints=(0.0, 0.0, 3.0, 3.0), speeds=(2 * PX, 0.0), screen_speed=(PX, -2 * PX))
    errors = env.errors()[0]
    assert errors.tolist() == pytest.approx([1.0, 2.0, 3.740910673, 3.0], abs=1e-7)


def test_an_action_moves_pan_tilt_speeds_and_vergence_cyclovergence_angles(env):
    # fixated screen, all errors 0; pan +4 px/it^2, tilt -1/2, vergence -4 px, cyclovergence +3.58 deg
    fixating = 1.9478688732023104
    pose(env, joints=(0.0, 0.0, fixating, 0.0))
    assert env.errors()[0].tolist() == pytest.approx([0.0, 0.0, 0.0, 0.0], abs=1e-9)
    out = act(env, [8, 3, 0, 4])
    assert out["joint_errors"][0].tolist() == pytest.approx([4.0, -0.5, -4.0, 3.58], abs=1e-5)
    # speed control: the same pan action again doubles the speed; a still action keeps the speeds
    out = act(env, [8, 4, 4, 2])
    assert out["joint_errors"][0].tolist() == pytest.approx([8.0, -0.5, -4.0, 3.58], abs=1e-5)
    assert env.joints[0, :2].tolist() == pytest.approx([12 * PX, -1.0 * PX], abs=1e-9)  # 4 + 8 px, -1/2 - 1/2 px


def test_a_tracked_screen_has_zero_pan_tilt_errors_and_a_still_head_the_screen_speed(env):
    pose(env, speeds=(-PX, 0.5 * PX), screen_speed=(-PX, 0.5 * PX))
    assert act(env, STILL)["joint_errors"][0, :2].tolist() == pytest.approx([0.0, 0.0], abs=1e-6)
    pose(env, screen_speed=(3 * PX, -PX))
    assert act(env, STILL)["joint_errors"][0, :2].tolist() == pytest.approx([-3.0, 1.0], abs=1e-6)


# --- Table B.2 ---


def test_action_sets_and_ranges_are_table_b2s(env):
    assert PAN_TILT_VERGENCE_ACTIONS == (-4, -2, -1, -0.5, 0, 0.5, 1, 2, 4)
    assert CYCLOVERGENCE_ACTIONS == (-3.58, -1.79, 0, 1.79, 3.58)
    assert env.action_spec.nvec.tolist() == [[9, 9, 9, 5]] * 2
    spec = BinocularSpec()
    assert (spec.pan_range, spec.tilt_range, spec.vergence_range, spec.cyclovergence_range) == (
        (-10, 10),
        (-10, 10),
        (0, 20),
        (-10, 10),
    )
    assert spec.episode_steps == 10 and spec.degrees_per_pixel == 0.28125 and spec.baseline == 0.068


def test_joints_stop_at_their_limits(env):
    # pan at 9.9 deg moving +1 deg/it stops at 10 having moved 0.1 deg: its speed is 0.1; tilt at -9.95 likewise
    pose(env, joints=(9.9, -9.95, 19.0, 9.0), speeds=(1.0, -1.0))
    out = act(env, [4, 4, 8, 4])  # vergence +4 px = 1.125 deg past 20, cyclovergence +3.58 past 10
    assert env.joints[0].tolist() == pytest.approx([10.0, -10.0, 20.0, 10.0])
    assert env.speeds[0].tolist() == pytest.approx([0.1, -0.05])
    assert out["joints"][0].tolist() == pytest.approx([10.0, -10.0, 20.0, 10.0, 0.1, -0.05], abs=1e-5)
    pose(env, joints=(0.0, 0.0, 0.5, -9.0))
    act(env, [4, 4, 0, 0])
    assert env.joints[0, 2:].tolist() == pytest.approx([0.0, -10.0])


def test_episodes_last_ten_iterations(env):
    env.reset()
    dones = [bool(act(env, STILL)["done"].all()) for _ in range(10)]
    assert dones == [False] * 9 + [True]
    with pytest.raises(RuntimeError, match="episode is over"):
        act(env, STILL)


# --- section 5.4.2: reset ---


def test_reset_draws_lie_in_section_5_4_2s_ranges():
    world = BinocularEnv(num_envs=400, seed=3, spec=SMALL)
    world.reset()
    distance, speed = world.screen_distance, world.screen_speed.norm(dim=1) / PX
    assert 0.5 <= float(distance.min()) and float(distance.max()) <= 5.0 and float(distance.std()) > 1.0
    assert float(speed.max()) <= 4.0 + 1e-9 and float(speed.max()) > 3.9
    direction = torch.rad2deg(torch.atan2(world.screen_speed[:, 1], world.screen_speed[:, 0])) % 360
    assert torch.histc(direction, bins=4, min=0, max=360).min() > 60  # every quadrant drawn
    vergence = world.joints[:, 2]  # fixates 0.5..5 m: 2 atan(0.034 / d) in [0.7792, 7.7802] deg
    assert 0.7792 <= float(vergence.min()) and float(vergence.max()) <= 7.7803
    assert float(world.joints[:, 3].abs().max()) <= 5.0 and float(world.joints[:, 3].abs().max()) > 4.9
    assert float(world.joints[:, :2].abs().max()) == 0.0 and float(world.speeds.abs().max()) == 0.0
    assert len(set(world.texture.tolist())) == world.bank.shape[0]  # every texture drawn: 12 natural, 2 noise
    errors = world.errors()
    assert torch.allclose(errors[:, :2], -world.screen_speed / PX)  # the head is still, the screen moves
    world.close()


def test_a_partial_reset_redraws_only_the_worlds_it_names():
    world = BinocularEnv(num_envs=3, seed=0, spec=SMALL)
    world.reset()
    for _ in range(10):
        td = world.step(TensorDict(action=torch.tensor([STILL] * 3), batch_size=[3]))
    before = (world.joints.clone(), world.screen_distance.clone())
    world.reset(TensorDict(_reset=torch.tensor([[True], [False], [False]]), batch_size=[3]))
    assert not torch.equal(world.joints[0], before[0][0]) and torch.equal(world.joints[1:], before[0][1:])
    assert torch.equal(world.screen_distance[1:], before[1][1:]) and int(world.steps[0]) == 0
    assert td["next", "done"].all()
    world.close()


# --- determinism ---


def rollout(seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    world = BinocularEnv(num_envs=3, seed=seed, spec=SMALL)
    g = torch.Generator().manual_seed(0)  # the same actions for every seed
    actions = torch.stack([torch.randint(count, (10, 3), generator=g) for count in ACTION_COUNTS], dim=-1)
    images, errors = [world.reset()["images"]], []
    for action in actions:
        out = world.step(TensorDict(action=action, batch_size=[3]))["next"]
        images.append(out["images"])
        errors.append(out["joint_errors"])
    world.close()
    return torch.stack(images), torch.stack(errors)


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    images, errors = rollout(5)
    again_images, again_errors = rollout(5)
    assert torch.equal(images, again_images) and torch.equal(errors, again_errors)
    other_images, other_errors = rollout(6)
    assert not torch.equal(errors, other_errors) and not torch.equal(images, other_images)


def test_a_restored_generator_draws_the_same_next_episode():
    world = BinocularEnv(num_envs=3, seed=2, spec=SMALL)
    world.reset()
    state = world.rng_state()
    first = world.reset()
    world.set_rng_state(state)
    with pytest.raises(RuntimeError, match="episode is over"):  # a restored generator starts a new episode
        act(world, STILL)
    again = world.reset()
    assert torch.equal(first["images"], again["images"]) and torch.equal(first["joints"], again["joints"])
    world.close()


# --- rendering ---


def random_poses(n: int, seed: int):
    """Joints, screen distances, screen angles and textures over the ranges an episode reaches."""
    g = torch.Generator().manual_seed(seed)

    def uniform(low, high, *shape):
        return low + (high - low) * torch.rand(*shape, generator=g, dtype=torch.float64)

    joints = torch.stack((uniform(-8, 8, n), uniform(-8, 8, n), uniform(0, 12, n), uniform(-10, 10, n)), 1)
    return joints, uniform(0.5, 5.0, n), uniform(-8, 8, n, 2), torch.randint(14, (n,), generator=g)


def test_the_homography_renderer_matches_mujocos_cameras_pixel_by_pixel(env):
    # MuJoCo renders the same scene with real cameras on hinges. Colours are the texture's (ambient light only), so
    # what differs is texture filtering: both bilinear at the fine scale (texels about a pixel), OpenGL's trilinear
    # mipmaps against one box-filtered level at the coarse scale (3.6 texels per pixel). Hence per scale a mean
    # and a 99 % quantile of |difference| (in [0, 1]): fine within quantisation (1/255) and edges, coarse wider.
    # A one-pixel error of the geometry costs far more (checked below), so the tolerance cannot hide one.
    poses = random_poses(12, seed=1)
    fast = HomographyRenderer(SMALL, env.bank).render(*poses)
    reference_renderer = MujocoRenderer(SMALL, env.bank)
    reference = reference_renderer.render(*poses)
    tolerance = {0: (0.005, 0.03), 1: (0.015, 0.08)}  # scale: (mean, q99)
    for scale, (mean, q99) in tolerance.items():
        difference = (fast[:, :, scale] - reference[:, :, scale]).abs()
        assert float(difference.mean()) < mean and float(difference.flatten().quantile(0.99)) < q99, scale
    joints, distance, angles, texture = poses
    shifted = joints + torch.tensor([PX, 0.0, 0.0, 0.0], dtype=torch.float64)  # pan off by one fine pixel
    off = HomographyRenderer(SMALL, env.bank).render(shifted, distance, angles, texture)
    assert float((off[:, :, 0] - reference[:, :, 0]).abs().mean()) > 4 * tolerance[0][0]
    # the coarse scale's box filter is what brings it near OpenGL's mipmaps: without it, aliasing
    unfiltered = HomographyRenderer(SMALL, env.bank, prefilter=False).render(*poses)
    coarse = [float((images[:, :, 1] - reference[:, :, 1]).abs().mean()) for images in (fast, unfiltered)]
    assert coarse[0] < coarse[1] / 2, coarse
    reference_renderer.close()


def test_the_mujoco_env_renders_what_the_homography_env_renders():
    worlds = [
        BinocularEnv(2, seed=4, spec=BinocularSpec(procedural_textures=2, renderer=r)) for r in ("homography", "mujoco")
    ]
    fast, reference = (world.reset()["images"] for world in worlds)
    assert float((fast - reference).abs().mean()) < 0.01
    check_env_specs(worlds[1])
    for world in worlds:
        world.close()


def test_a_fixated_screen_looks_the_same_to_both_eyes_and_a_wrong_vergence_does_not(env):
    fixating = 1.9478688732023104  # 2 m
    for vergence, expected in ((fixating, "same"), (fixating + 4 * PX, "different")):
        pose(env, joints=(0.0, 0.0, vergence, 0.0))
        fine = env.render_images()[:, :, 0]
        difference = float((fine[:, 0] - fine[:, 1]).abs().mean())
        assert (difference < 0.01) if expected == "same" else (difference > 0.03), (expected, difference)


def test_a_screen_moving_two_pixels_per_iteration_shifts_the_fine_image_by_two_columns(env):
    pose(env, screen_speed=(2 * PX, 0.0), joints=(0.0, 0.0, 1.9478688732023104, 0.0))
    before = env.render_images()[0, 0, 0]
    after = act(env, STILL)["images"][0, 0, 0]
    # positive screen pan moves the screen right: the image content moves to higher columns
    misfit = {
        shift: float((after[:, :, 6:-6] - before.roll(shift, dims=2)[:, :, 6:-6]).abs().mean())
        for shift in range(-4, 5)
    }
    assert min(misfit, key=misfit.get) == 2 and misfit[2] < 0.02


@pytest.mark.parametrize("joint", ["pan", "tilt", "vergence", "cyclovergence"])
def test_a_controlled_view_is_the_world_state_with_that_joint_error(env, joint):
    # Algorithms 5.1 / 5.2: the same error set in the online world (eyes moving against a still screen for pan and
    # tilt) gives that joint error from world.joint_errors and the same images as the controlled view
    error, axis, fixating = 3.0, ("pan", "tilt", "vergence", "cyclovergence").index(joint), 1.9478688732023104
    joints, speeds = [0.0, 0.0, fixating, 0.0], [0.0, 0.0]
    if axis < 2:
        speeds[axis] = error * PX
    else:
        joints[axis] += error * PX if joint == "vergence" else error
    pose(env, joints=(0.0, 0.0, fixating, 0.0))
    texture = torch.tensor([0, 4])  # two detailed images, whatever the resets drew: 3 deg of cyclovergence shows
    env.texture = texture
    before = env.render_images()
    pose(env, joints=[j + s for j, s in zip(joints, speeds + [0.0, 0.0])], speeds=speeds)
    env.texture = texture
    assert env.errors()[0].tolist() == pytest.approx([error if i == axis else 0.0 for i in range(4)], abs=1e-9)
    previous, images = controlled_views(
        env.renderer, env.spec, joint, torch.full((2,), error), torch.full((2,), 2.0), texture
    )
    assert (previous - (before if axis < 2 else images)).abs().max() < 1e-4
    assert (images - env.render_images()).abs().max() < 1e-4
    assert (images - before).abs().mean() > 0.01  # the error shows


def test_a_controlled_view_names_an_unknown_joint(env):
    with pytest.raises(ValueError, match="joint: 'roll'"):
        controlled_views(
            env.renderer, env.spec, "roll", torch.zeros(1), torch.ones(1), torch.zeros(1, dtype=torch.long)
        )


def test_specs_hold(env):
    check_env_specs(env)


# --- config ---


def test_the_yaml_mirrors_the_spec_and_builds_the_world():
    cfg = OmegaConf.to_container(OmegaConf.load(CONF))
    world = build("env", "env", cfg, seed=0)
    assert world.spec == BinocularSpec() and world.num_envs == 20 == cfg["num_envs"]
    assert world.reset()["images"].shape == (20, 2, 2, 3, 32, 32)
    world.close()


@pytest.mark.parametrize(
    "override, key",
    [
        ({"vergence_range": [0.0, 200.0]}, "env.vergence_range"),
        ({"vergence_range": [20.0, 0.0]}, "env.vergence_range"),
        ({"screen_distance": [0.5]}, "env.screen_distance"),
        ({"screen_distance": [0.01, 5.0]}, "env.screen_distance"),  # fixating 1 cm needs 147 deg of vergence
        ({"screen_speed": [-1.0, 4.0]}, "env.screen_speed"),
        ({"cyclovergence_reset": [-20.0, 5.0]}, "env.cyclovergence_reset"),
        ({"fine_fov": 0.0}, "env.fine_fov"),
        ({"resolution": 0}, "env.resolution"),
        ({"resolution": 3.5}, "env.resolution"),
        ({"renderer": "opengl"}, "env.renderer"),
        ({"num_envs": 0}, "env.num_envs"),
        ({"device": "tpu"}, "env.device"),
        ({"baseline_cm": 6.8}, "env.baseline_cm"),
    ],
)
def test_a_bad_world_value_is_one_line_naming_the_key(override, key):
    with pytest.raises(ConfigError) as error:
        build("env", "env", {"name": "binocular", "procedural_textures": 0, **override}, seed=0)
    assert str(error.value).startswith(f"{key}:") and "\n" not in str(error.value)
