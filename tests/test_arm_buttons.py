"""The arm-and-buttons world: sensor buttons and mechanical latches, presses by the arm, episode semantics,
stability, determinism, specs. Tests of the mechanical buttons run in the previous world (PREVIOUS_WORLD)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from components import registry
from components.envs.arm_buttons import ArmButtonsEnv, WorldSpec, make_arm_buttons
from components.envs.arm_buttons.difficulty import band_poses, drive, reach_seed, solve_ik
from components.envs.arm_buttons.model import ARM_STATE_VALUES, JOINTS, build_model
from components.envs.arm_buttons.physics import Latches

# the world measured before the Chapter 6 code's details: the env block of experiment=previous_defaults
PREVIOUS_WORLD = OmegaConf.to_container(
    OmegaConf.load(Path(__file__).resolve().parents[1] / "conf" / "experiment" / "previous_defaults.yaml").env
)


def press_poses(env):
    """Per button: joint targets above its cap and with the tool tip 90% of the travel into it."""
    spec, lay = env.world_spec, env.layout
    above, press = [], []
    for item in spec.actuators:
        x, y, _ = item["position"]
        seed, heading = lay.home.copy(), np.arctan2(y, x)
        if abs(heading) > np.pi / 2:  # behind the base: face away and reach backwards (mirror J2, J4, J6)
            heading -= np.copysign(np.pi, heading)
            seed[[1, 3, 5]] *= -1
        seed[0] = heading
        top = spec.button_height + spec.tool_radius
        above.append(solve_ik(env.model, lay, np.array([x, y, top + 0.15]), seed))
        press.append(solve_ik(env.model, lay, np.array([x, y, top - 0.9 * spec.button_travel]), above[-1]))
    return np.array(above), np.array(press)


def switch_dof(env, index):
    return env.model.jnt_dofadr[mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_JOINT, f"switch{index}")]


@pytest.fixture(scope="module")
def four_worlds():
    """World i presses button i: arm starts at home (no reset randomisation); mechanical buttons."""
    env = make_arm_buttons(num_envs=4, seed=0, reset_steps=0, num_threads=1, **PREVIOUS_WORLD)
    yield env
    env.close()


def test_arm_presses_every_button_exactly_once_and_it_rearms(four_worlds):
    env = four_worlds
    env.reset()
    start = env.latches.state.copy()
    above, press = press_poses(env)
    drive(env, above, 20)
    toggles = drive(env, press, 20)  # includes 3 s of holding the button down
    np.testing.assert_array_equal(toggles, np.eye(4, dtype=int), "each world toggles its own button once, others never")
    drive(env, above, 20)
    np.testing.assert_array_equal(env.latches.state, start ^ np.eye(4, dtype=bool))
    depth = env.latches.press_depth(env.worlds.qpos)
    assert np.all(np.abs(depth) < 0.05), f"buttons must spring back to their top stop, depth {depth}"
    np.testing.assert_array_equal(drive(env, press, 20), np.eye(4, dtype=int), "a re-armed button toggles again")


def test_quick_press_and_release_within_one_control_step(four_worlds):
    env = four_worlds
    env.reset()
    env.worlds.state[3, 1 + env.model.nq + switch_dof(env, 3)] = -3.0  # strike cap 3 downwards at 3 m/s
    qpos, _ = env.worlds.step(np.zeros((4, JOINTS)))
    depth = env.latches.press_depth(qpos)[3, :, 3]
    assert depth.max() > env.world_spec.toggle_threshold and depth[-1] < env.world_spec.rearm_threshold
    toggles = env.latches.update(qpos)
    np.testing.assert_array_equal(toggles.sum(axis=0), [0, 0, 0, 1])


def test_button_latch_hysteresis():
    spec = WorldSpec(buttons="mechanical")
    _, layout = build_model(spec)
    latches = Latches(spec, layout, 1)
    depth = [0.0, 0.75, 0.9, 0.6, 0.8, 0.5, 0.75, 0.31, 0.9, 0.29, 0.1, 0.71, 0.0]  # fractions of travel, button 0
    qpos = np.zeros((1, len(depth), 11))
    qpos[0, :, layout.switch_qpos[0]] = -np.array(depth) * spec.button_travel
    latches.reset(qpos[:, 0])
    toggles = latches.update(qpos)
    assert toggles[0, 0] == 2, "toggles at 0.75 and, after re-arming at 0.29, at 0.71; held or shallow re-presses never"
    assert not latches.state[0, 0]


def test_lever_and_tap_latches():
    spec = WorldSpec(
        actuators=({"kind": "lever", "position": (0.6, 0.2, 0)}, {"kind": "tap", "position": (0.6, -0.2, 0)})
    )
    _, layout = build_model(spec)
    latches = Latches(spec, layout, 1)
    th = np.radians(spec.lever_threshold)
    lever = [0, 0.5 * th, 1.1 * th, 0.2 * th, 1.2 * th, -0.5 * th, -1.1 * th, 0]  # ON once, stays, OFF once
    tap = np.radians([0, 60, 91, 120, 95, 45, -1, -50, -91, -181, -100])  # toggles at 91, back at -1, at -91, at -181
    n = max(len(lever), len(tap))
    qpos = np.zeros((1, n, layout.switch_qpos.max() + 1))
    qpos[0, :, layout.switch_qpos[0]] = np.pad(lever, (0, n - len(lever)), mode="edge")
    qpos[0, :, layout.switch_qpos[1]] = tap
    latches.reset(qpos[:, 0])
    np.testing.assert_array_equal(latches.update(qpos), [[2, 4]])
    np.testing.assert_array_equal(latches.state, [[False, False]])


def test_lever_and_tap_worlds_build_and_step():
    layout = [
        {"kind": "button", "position": (0.65, 0, 0)},
        {"kind": "lever", "position": (0, 0.65, 0), "yaw": 90},
        {"kind": "tap", "position": (0, -0.65, 0)},
    ]
    env = make_arm_buttons(num_envs=2, seed=0, actuators=layout)
    td = env.reset()
    assert env.obs_dim == 24 and td["observation"].shape == (2, 24) and td["goal"].shape == (2, 3)
    td = env.rand_step(td)
    assert torch.isfinite(td["next", "observation"]).all()


def test_reward_success_toggles_consistent_with_button_states():
    env = make_arm_buttons(num_envs=8, seed=3)
    gen = torch.Generator().manual_seed(0)
    td = env.reset()
    states = td["observation"][:, ARM_STATE_VALUES:] > 0
    goal = td["goal"].bool()
    assert torch.equal(td["success"][:, 0], (states == goal).all(-1))
    for t in range(env.episode_steps):
        action = 1.5 * (2 * torch.rand(8, 7, generator=gen) - 1)  # beyond [-1, 1]: the env clips
        out = env.step(td.set("action", action))["next"]
        new_states = out["observation"][:, ARM_STATE_VALUES:] > 0
        assert set(out["observation"][:, ARM_STATE_VALUES:].unique().tolist()) <= {-1.0, 1.0}
        assert torch.equal(out["goal"].bool(), goal), "the goal is fixed for the episode"
        distance = lambda s: (s != goal).sum(-1).double()  # noqa: E731
        expected = distance(states) - distance(new_states) - 0.005 * action.clamp(-1, 1).double().square().sum(-1)
        torch.testing.assert_close(out["reward"][:, 0].double(), expected, rtol=0, atol=1e-5)
        assert torch.equal(out["success"][:, 0], (new_states == goal).all(-1))
        changed = (new_states != states).sum(-1).float()
        assert torch.all(out["toggles"][:, 0] >= changed) and torch.all((out["toggles"][:, 0] - changed) % 2 == 0)
        last = t == env.episode_steps - 1
        assert not out["terminated"].any() and torch.equal(out["done"], out["truncated"])
        assert bool(out["truncated"].all()) == last and bool(out["truncated"].any()) == last
        states, td = new_states, out
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(td.set("action", torch.zeros(8, JOINTS)))


@pytest.mark.parametrize("world", [{}, PREVIOUS_WORLD], ids=["chapter6", "previous"])
@pytest.mark.parametrize("reset_steps", [0, 3], ids=["home", "reset_poses"])
def test_zero_command_holds_still_and_toggles_nothing(reset_steps, world):
    env = make_arm_buttons(num_envs=40, seed=11, reset_steps=reset_steps, **world)
    lay = env.layout
    td = env.reset()
    zero = td.set("action", torch.zeros(40, JOINTS))
    env.step(zero)
    env.step(zero)  # 0.4 s to brake from the reset velocities
    q0 = env.worlds.qpos[:, lay.arm_qpos].copy()
    toggles, speed = 0.0, 0.0
    for _ in range(10):
        toggles += env.step(zero)["next", "toggles"].sum().item()
        speed = max(speed, np.abs(env.worlds.qvel[:, lay.arm_dof]).max())
    assert speed < 1e-3, f"arm moves under zero command (chatter?): max |qvel| {speed} rad/s"
    assert np.abs(env.worlds.qpos[:, lay.arm_qpos] - q0).max() < 2e-3
    assert toggles == 0


def swing_press_depth(timestep, speeds):
    """Swing the hand down onto button 0 from above it at `speeds` x limit; return toggles and max depth."""
    env = make_arm_buttons(
        num_envs=len(speeds), seed=0, reset_steps=0, timestep=timestep, num_threads=1, **PREVIOUS_WORLD
    )
    env.reset()
    lay = env.layout
    drive(env, np.tile(press_poses(env)[0][0], (len(speeds), 1)), 15)
    toggles, depth = np.zeros(len(speeds), int), np.zeros(len(speeds))
    for direction in (1, 1, -1, -1):  # J2 forward and J4 opening: the hand drops onto the cap, then lifts off
        action = np.zeros((len(speeds), JOINTS))
        action[:, 1], action[:, 3] = direction * speeds, -0.5 * direction * speeds
        qpos, _ = env.worlds.step(action * lay.velocity_limit)
        toggles += env.latches.update(qpos)[:, 0]
        depth = np.maximum(depth, env.latches.press_depth(qpos)[:, :, 0].max(axis=1))
    return toggles, depth


def test_timestep_justified():
    """Mechanical buttons: the default dt presses like dt/2 (same toggles, depth within 0.1 travel); 2 dt does not
    (soft contacts)."""
    dt = WorldSpec().timestep
    speeds = np.linspace(0.5, 1.0, 11)  # from a light touch to a full-speed hit
    toggles, depth = swing_press_depth(dt, speeds)
    fine_toggles, fine_depth = swing_press_depth(dt / 2, speeds)
    _, coarse_depth = swing_press_depth(2 * dt, speeds)
    assert 0 < toggles.sum() < len(speeds), "speeds must span presses too light to toggle and firm ones"
    assert toggles.max() == 1
    np.testing.assert_array_equal(toggles, fine_toggles)
    assert np.abs(depth - fine_depth).max() < 0.1
    assert np.abs(coarse_depth - depth).max() > 0.1, "2 dt would be as good: raise the default timestep"


def test_determinism():
    def episode(seed, threads, steps=150):
        env = make_arm_buttons(num_envs=4, seed=seed, num_threads=threads)
        gen = torch.Generator().manual_seed(1)
        td, obs = env.reset(), []
        for _ in range(steps):
            td = env.step(td.set("action", 2 * torch.rand(4, 7, generator=gen) - 1))["next"]
            obs.append(torch.cat([td["observation"], td["goal"]], -1))
        return torch.stack(obs)

    first = episode(5, threads=2)
    assert torch.equal(first, episode(5, threads=2))
    assert torch.equal(first, episode(5, threads=1)), "threading must not change results"
    assert not torch.equal(first[:10], episode(6, threads=2, steps=10))


def test_worlds_of_several_learners_share_one_thread_pool_and_step_as_alone():
    """seeds_per_process=K: K envs in one process step on one MuJoCo pool, one env after another, each as if
    it were alone; closing one leaves the others stepping."""

    def actions(seed, steps):
        gen = torch.Generator().manual_seed(seed)
        return [2 * torch.rand(4, 7, generator=gen) - 1 for _ in range(steps)]

    def alone(seed, steps=40):
        env = make_arm_buttons(num_envs=4, seed=seed, num_threads=2)
        td, observations = env.reset(), []
        for action in actions(seed, steps):
            td = env.step(td.set("action", action))["next"]
            observations.append(td["observation"])
        env.close()
        return torch.stack(observations)

    envs = [make_arm_buttons(num_envs=4, seed=seed, num_threads=2) for seed in (3, 4)]
    assert envs[0].worlds._rollout is envs[1].worlds._rollout
    tds = [env.reset() for env in envs]
    interleaved = [[], []]
    for a, b in zip(actions(3, 40), actions(4, 40)):
        for k, action in enumerate((a, b)):
            tds[k] = envs[k].step(tds[k].set("action", action))["next"]
            interleaved[k].append(tds[k]["observation"])
    envs[0].close()
    envs[1].step(tds[1].set("action", torch.zeros(4, 7)))
    assert torch.equal(torch.stack(interleaved[0]), alone(3)) and torch.equal(torch.stack(interleaved[1]), alone(4))


def test_set_seed_repeats_resets():
    env = make_arm_buttons(num_envs=4, seed=0)
    env.set_seed(9)
    first = env.reset()
    env.set_seed(9)
    assert torch.equal(first["observation"], env.reset()["observation"])


def test_specs():
    env = make_arm_buttons(num_envs=3, seed=0)
    check_env_specs(env)
    assert (env.num_envs, env.episode_steps, env.obs_dim, env.goal_dim, env.action_dim) == (3, 150, 25, 4, 7)
    assert env.control_period == pytest.approx(0.2)
    assert env.observation_spec["observation"].shape == (3, 25) and env.action_spec.shape == (3, 7)


def test_partial_reset_rejected():
    env = make_arm_buttons(num_envs=3, seed=0)
    env.reset()
    with pytest.raises(NotImplementedError, match="partial"):
        env.reset(TensorDict(_reset=torch.tensor([[True], [False], [True]]), batch_size=[3]))


def test_factory_registered_and_overrides_checked():
    assert registry._REGISTRY["env"]["arm_buttons"].factory is make_arm_buttons  # get() would import every kind
    env = make_arm_buttons(num_envs=2, seed=0, button_radius=0.12)
    assert isinstance(env, ArmButtonsEnv) and env.world_spec.button_radius == 0.12
    with pytest.raises(ValueError, match="button_radiuss"):
        make_arm_buttons(num_envs=2, button_radiuss=0.1)


@pytest.mark.parametrize("world", [{}, PREVIOUS_WORLD], ids=["sensor", "mechanical"])
def test_render_shows_button_states(world):
    env = make_arm_buttons(num_envs=2, seed=0, **world)
    env.reset()
    try:
        env.latches.state[0] = False
        off = env.render(index=0, width=160, height=120)
    except Exception as error:  # noqa: BLE001  (no EGL / GL context on this machine)
        pytest.skip(f"offscreen rendering unavailable: {error!r}")
    env.latches.state[0] = True
    on = env.render(index=0, width=160, height=120)
    assert off.shape == (120, 160, 3) and off.dtype == np.uint8
    greener = on[..., 1].astype(int) - off[..., 1]
    assert (greener > 50).sum() > 20, "ON caps must render green"


# --- sensor buttons (the Chapter 6 code's) ---


@pytest.fixture(scope="module")
def sensor_worlds():
    """World i reaches button i; the arm starts at the upright home (no reset randomisation)."""
    env = make_arm_buttons(num_envs=4, seed=0, reset_steps=0, num_threads=1)
    yield env
    env.close()


def with_arm(env, arm_q):
    """Full qpos [N, nq] with the arm joints at arm_q [N, 7]."""
    qpos = np.tile(env.model.qpos0, (len(arm_q), 1))
    qpos[:, env.layout.arm_qpos] = arm_q
    return qpos


def test_sensor_band_geometry_is_exact(sensor_worlds):
    """Tool (capsule radius 0.04) pointing down over button 0. Height: contact iff its lowest point is below the
    band's top, 0.021 m. Sideways, with its lowest point at 0.016 m: its end cap reaches sqrt(0.04^2 - 0.035^2)
    = 0.01936 m from its axis at the band's top, so contact iff the axis is within 0.088 + 0.01936 = 0.10736 m
    of the button's centre."""
    env = sensor_worlds
    spec, sensors, r = env.world_spec, env.latches.sensors, env.world_spec.tool_radius
    x0 = spec.actuators[0]["position"][0]
    seed = reach_seed(x0, 0.0)
    cases = {
        (0.0, 0.021 - 0.002): True,
        (0.0, 0.021 + 0.002): False,
        (0.10736 - 0.002, 0.016): True,
        (0.10736 + 0.002, 0.016): False,
    }
    poses = np.array([solve_ik(env.model, env.layout, np.array([x0 + dx, 0.0, low + r]), seed) for dx, low in cases])
    assert sensors.contact(with_arm(env, poses))[:, 0].tolist() == list(cases.values())
    assert not sensors.contact(with_arm(env, poses))[:, 1:].any(), "the other buttons are far away"


def sensor_readings(env, poses, pattern):
    """Feed world 0 one reading per entry of `pattern` (1: pose in button 0's band, 0: above it); return the
    readings at which button 0 flipped."""
    over, touch = poses
    flips = []
    for k, inside in enumerate(pattern):
        q = with_arm(env, np.tile(touch[0] if inside else over[0], (env.num_envs, 1)))
        if env.latches.update(q[:, None, :])[0, 0]:
            flips.append(k)
    return flips


def test_sensor_rising_edge_and_debounce(sensor_worlds):
    """A toggle at reading t; the next rising edge toggles only if more than 5 readings passed: at t + 7, not at
    t + 6; held contact toggles once; an entry within the debounce is spent (no toggle when the debounce ends)."""
    env = sensor_worlds
    env.reset()
    poses = band_poses(env)
    start = env.latches.state[0, 0]
    assert sensor_readings(env, poses, [0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0]) == [1], "held in the band: once"
    env.latches.set_state(env.latches.state)  # re-arm
    assert sensor_readings(env, poses, [1, 0, 0, 0, 0, 0, 1, 0]) == [0], "re-entry 6 readings after: too early"
    env.latches.set_state(env.latches.state)
    assert sensor_readings(env, poses, [1, 0, 0, 0, 0, 0, 0, 1]) == [0, 7], "re-entry 7 readings after: toggles"
    env.latches.set_state(env.latches.state)
    assert sensor_readings(env, poses, [1, 0, 1, 1, 1, 1, 1, 1, 1, 1]) == [0], "an entry within the debounce is spent"
    assert env.latches.state[0, 0] == start ^ True  # flips: 1 + 1 + 2 + 1 = 5, odd


def test_setting_the_state_rearms_the_sensor(sensor_worlds):
    env = sensor_worlds
    env.reset()
    poses = band_poses(env)
    assert sensor_readings(env, poses, [1, 0]) == [0]
    assert sensor_readings(env, poses, [1]) == [], "within the debounce"
    env.latches.set_state(np.zeros_like(env.latches.state))
    assert sensor_readings(env, poses, [0, 1]) == [1], "set at reset: the next rising edge toggles"
    assert env.latches.state[0, 0] and not env.latches.state[0, 1:].any()


def test_band_crossed_between_two_readings_does_not_toggle(sensor_worlds):
    """J1 at full speed (1.92 rad/s, 0.384 rad per control step) sweeps the tool, held at the band's height on a
    0.65 m circle, across button 0. Contact needs the tool within 0.10736 m of the centre: |J1| < 2 asin(0.10736
    / 1.3) = 0.165 rad. Readings at -0.192 and +0.192 rad miss it, though substeps between them touch the band."""
    env = sensor_worlds
    env.reset()
    _, touch = band_poses(env)
    step = env.layout.velocity_limit[0] * env.control_period
    q = np.tile(touch[0], (env.num_envs, 1))
    q[:, 0] = -1.5 * step  # one step before the first reading at -step / 2
    velocity = np.zeros((env.num_envs, env.model.nv))
    velocity[:, env.layout.arm_dof[0]] = env.layout.velocity_limit[0]
    env.worlds.set(with_arm(env, q), velocity)
    command = np.zeros((env.num_envs, JOINTS))
    command[:, 0] = env.layout.velocity_limit[0]
    flips, touched, readings = 0, 0, []
    for _ in range(3):
        qpos, _ = env.worlds.step(command)
        touched += sum(env.latches.sensors.contact(qpos[:, s])[0, 0] for s in range(qpos.shape[1]))
        flips += env.latches.update(qpos)[0, 0]
        readings.append(qpos[0, -1, env.layout.arm_qpos[0]])
    np.testing.assert_allclose(readings[:2], [-step / 2, step / 2], atol=0.01)
    assert touched >= 10, "the tool passes through the band between the readings"
    assert flips == 0


def test_arm_touches_every_sensor_button(sensor_worlds):
    """From the upright home, each world reaches its own button's band: it toggles once while held there (4 s),
    not again on lifting, and again on a second entry after the debounce."""
    env = sensor_worlds
    env.reset()
    start = env.latches.state.copy()
    over, touch = band_poses(env)
    assert drive(env, over, 20).sum() == 0
    np.testing.assert_array_equal(drive(env, touch, 20), np.eye(4, dtype=int), "each world its own button, once")
    assert drive(env, over, 20).sum() == 0
    np.testing.assert_array_equal(env.latches.state, start ^ np.eye(4, dtype=bool))
    np.testing.assert_array_equal(drive(env, touch, 20), np.eye(4, dtype=int), "a second entry toggles again")


def swing_into_band(timestep, speeds):
    """Swing the hand down towards button 0 from 0.15 m over its band at `speeds` x limit and back up; return
    the toggles, the band readings and the tool tip at each control-step instant."""
    env = make_arm_buttons(num_envs=len(speeds), seed=0, reset_steps=0, timestep=timestep, num_threads=1)
    env.reset()
    lay = env.layout
    drive(env, np.tile(band_poses(env)[0][0], (len(speeds), 1)), 15)
    site = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_SITE, "tool_tip")
    data = mujoco.MjData(env.model)
    toggles, readings, tips = np.zeros(len(speeds), int), [], []
    for direction in (1, 1, -1, -1):  # J2 forward and J4 opening: the hand drops towards the disc, then lifts
        action = np.zeros((len(speeds), JOINTS))
        action[:, 1], action[:, 3] = direction * speeds, -0.5 * direction * speeds
        toggles += env.latches.update(env.worlds.step(action * lay.velocity_limit)[0])[:, 0]
        readings.append(env.latches.sensors.previous[:, 0].copy())
        for w in range(len(speeds)):
            data.qpos[:] = env.worlds.qpos[w]
            mujoco.mj_kinematics(env.model, data)
            tips.append(data.site_xpos[site].copy())
    env.close()
    return toggles, np.array(readings), np.array(tips)


def test_timestep_justified_for_sensor_buttons():
    """The default dt reads the bands like dt/2 (same readings, tool within half the band's 1 cm thickness at
    every reading); at 2 dt the tool is off by more than that."""
    dt = WorldSpec().timestep
    speeds = np.linspace(0.2, 1.0, 9)  # from swings that stop short of the band to full-speed hits on the disc
    toggles, readings, tips = swing_into_band(dt, speeds)
    fine_toggles, fine_readings, fine_tips = swing_into_band(dt / 2, speeds)
    _, _, coarse_tips = swing_into_band(2 * dt, speeds)
    half_band = (WorldSpec().sensor_z[1] - WorldSpec().sensor_z[0]) / 2
    assert 0 < toggles.sum() < len(speeds), "speeds must span swings that miss the band and ones that reach it"
    np.testing.assert_array_equal(toggles, fine_toggles)
    np.testing.assert_array_equal(readings, fine_readings)
    assert np.abs(tips - fine_tips).max() < half_band
    assert np.abs(coarse_tips - tips).max() > half_band, "2 dt would be as good: raise the default timestep"


def test_sensor_reset_order_sets_buttons_before_the_random_steps():
    """Chapter 6 code: home, buttons and goal, then 3 random steps with the sensors live. The draws come in that
    order: states and goal from the generator first, then the velocities; a toggle in those steps stays."""
    env = make_arm_buttons(num_envs=40, seed=21, num_threads=1)
    rng = np.random.default_rng(21)
    states = rng.integers(0, 2, (40, 4)).astype(bool)
    goal = rng.integers(0, 2, (40, 4)).astype(bool)
    td = env.reset()
    np.testing.assert_array_equal(env.goal, goal)
    # from the upright home, 0.6 s of random speeds reach no band: the states are the drawn ones
    np.testing.assert_array_equal(env.latches.state, states)
    np.testing.assert_array_equal(td["observation"][:, ARM_STATE_VALUES:].numpy() > 0, states)
    assert np.abs(env.worlds.qvel[:, env.layout.arm_dof]).max() > 0.5, "the random steps ran after the draws"


def test_previous_world_repeats_the_previous_code():
    """experiment=previous_defaults's world is the one measured before: 2 episodes of 4 worlds under random
    actions give the previous code's trajectory (sum of |observation, goal, reward, toggles| 14442.0977,
    measured with the previous code on the same seeds)."""
    env = make_arm_buttons(num_envs=4, seed=5, num_threads=1, **PREVIOUS_WORLD)
    gen = torch.Generator().manual_seed(1)
    total = 0.0
    for _ in range(2):
        td = env.reset()
        total += torch.cat([td["observation"], td["goal"]], -1).abs().sum().item()
        for _ in range(150):
            td = env.step(td.set("action", 2 * torch.rand(4, 7, generator=gen) - 1))["next"]
            total += torch.cat([td["observation"], td["goal"], td["reward"]], -1)[:, :29].abs().sum().item()
            total += torch.cat([td["reward"], td["toggles"]], -1).abs().sum().item()
    assert total == pytest.approx(14442.0976697281, rel=1e-7)


def test_observation_scales():
    """state_scales=original divides by the Chapter 6 code's constants; limits by range, speed and torque limits."""
    original = make_arm_buttons(num_envs=2, seed=4, num_threads=1)
    limits = make_arm_buttons(num_envs=2, seed=4, num_threads=1, state_scales="limits")
    a, b = original.reset()["observation"], limits.reset()["observation"]
    q = original.worlds.qpos[0, original.layout.arm_qpos]
    np.testing.assert_allclose(a[0, :JOINTS], q / [1.6, 1.3, 1.6, 1.3, 2.2, 1.7, 2.3], rtol=1e-6)
    np.testing.assert_allclose(b[0, :JOINTS], q / np.radians([170, 120, 170, 120, 170, 120, 175]), rtol=1e-6)
    force = original.worlds.sensordata[0, original.layout.force_sensor]
    np.testing.assert_allclose(
        a[0, 2 * JOINTS : ARM_STATE_VALUES], force / [91, 94, 43, 67, 12, 8.7, 2.3], rtol=1e-5, atol=1e-7
    )
    np.testing.assert_allclose(
        b[0, 2 * JOINTS : ARM_STATE_VALUES], force / [176, 176, 100, 100, 100, 38, 38], rtol=1e-5, atol=1e-7
    )


def test_bad_world_choices_name_the_key():
    with pytest.raises(ValueError, match="^env.buttons"):
        WorldSpec(buttons="pneumatic")
    with pytest.raises(ValueError, match="^env.state_scales"):
        WorldSpec(state_scales="running")
