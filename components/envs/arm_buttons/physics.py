"""N copies of the world stepped together by `mujoco.rollout` (outside the GIL), and the switches' latches.

One control step is one rollout of `substeps` physics steps per world. The rollout returns every substep's
state, so the mechanical latches see each substep's switch positions: a press and release inside one control
step counts. Sensor buttons (the Chapter 6 code's) are read once per control step, at its last substep.

All the worlds of a process share one MuJoCo thread pool per thread count (`thread_pool`): the K learners of
`seeds_per_process=K` step their worlds one learner after another, so K x 40 worlds run on `num_threads`
threads, not on K x `num_threads`.
"""

from __future__ import annotations

import os
import threading

import mujoco
import mujoco.rollout
import numpy as np

from components.envs.arm_buttons.model import WorldLayout, WorldSpec

QUARTER_TURN = np.pi / 2


def default_threads() -> int:
    return len(os.sched_getaffinity(0))


_POOLS: dict[int, mujoco.rollout.Rollout] = {}
_POOL_LOCK = threading.Lock()  # one rollout at a time on a pool, should two Python threads step worlds


def thread_pool(threads: int) -> mujoco.rollout.Rollout:
    """The process's rollout pool of `threads` threads (0: rollouts run on the calling thread), made on first
    use and kept for the process's life."""
    with _POOL_LOCK:
        if threads not in _POOLS:
            _POOLS[threads] = mujoco.rollout.Rollout(nthread=threads)
        return _POOLS[threads]


class BatchedWorlds:
    """Full physics state of N worlds as one array; `step` advances all of them with constant controls."""

    def __init__(self, model: mujoco.MjModel, num_worlds: int, substeps: int, num_threads: int | None = None):
        self.model = model
        self.num_worlds = num_worlds
        self._models = [model] * num_worlds
        self.substeps = substeps
        threads = max(1, min(num_threads or default_threads(), num_worlds))
        self._datas = [mujoco.MjData(model) for _ in range(threads)]
        self._rollout = thread_pool(threads if threads > 1 else 0)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS.value
        nstate = mujoco.mj_stateSize(model, self._spec)
        self._qpos = slice(1, 1 + model.nq)  # FULLPHYSICS state = [time, qpos, qvel, act, ...]
        self._qvel = slice(1 + model.nq, 1 + model.nq + model.nv)
        data = mujoco.MjData(model)
        initial = np.empty(nstate)
        mujoco.mj_getState(model, data, initial, self._spec)
        self.state = np.tile(initial, (num_worlds, 1))
        self._control = np.zeros((num_worlds, substeps, model.nu))
        self._states = np.empty((num_worlds, substeps, nstate))
        self._sensors = np.empty((num_worlds, substeps, model.nsensordata))
        self.sensordata = np.zeros((num_worlds, model.nsensordata))

    @property
    def qpos(self) -> np.ndarray:
        return self.state[:, self._qpos]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[:, self._qvel]

    def set(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Place every world at (qpos, qvel); time is cleared, sensor readings stay zero until the next step."""
        self.state[:] = 0.0
        self.state[:, self._qpos] = qpos
        self.state[:, self._qvel] = qvel
        self.sensordata[:] = 0.0

    def step(self, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hold ctrl [N, nu] for one control step; return per-substep qpos [N, S, nq] and sensordata [N, S, ns]."""
        self._control[:] = ctrl[:, None, :]
        with _POOL_LOCK:
            self._rollout.rollout(
                self._models,
                self._datas,
                self.state,
                self._control,
                control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
                skip_checks=True,
                nstep=self.substeps,
                state=self._states,
                sensordata=self._sensors,
            )
        self.state[:] = self._states[:, -1]
        self.sensordata[:] = self._sensors[:, -1]
        return self._states[:, :, self._qpos], self._sensors


class ProximityButtons:
    """The Chapter 6 code's proximity-sensor buttons in N worlds, read once per control step.

    Contact: any arm geom (links and tool) overlaps a button's sensing band, by the exact signed distance of
    MuJoCo's `mj_geomDistance` between the arm capsule and the band's (non-colliding) cylinder. A cheap bound
    (the capsule's height span and its horizontal distance from the band's axis) skips the pairs that cannot
    overlap; only the rest are measured. The state flips on a rising edge of contact (contact now, none at the
    previous reading) and only if more than `debounce_steps` readings passed since the last change, so the
    earliest re-toggle is debounce_steps + 2 readings after a toggle. `rearm` (at reset) allows the next edge.
    """

    def __init__(self, model: mujoco.MjModel, layout: WorldLayout, num_worlds: int, debounce_steps: int):
        self.model = model
        self.index = np.flatnonzero(np.array(layout.switch_kind) == "sensor")
        self._bands = layout.sensor_geom[self.index]
        self._arm = layout.arm_geoms
        if np.any(model.geom_type[self._arm] != mujoco.mjtGeom.mjGEOM_CAPSULE):
            raise ValueError("ProximityButtons bounds capsule arm geoms only")
        self._radius = model.geom_size[self._arm, 0]
        self._half = model.geom_size[self._arm, 1]
        self._datas = [mujoco.MjData(model) for _ in range(num_worlds)]
        mujoco.mj_kinematics(model, self._datas[0])
        self._band_xyz = self._datas[0].geom_xpos[self._bands].copy()  # static: the world body's geoms
        self._band_radius = model.geom_size[self._bands, 0]
        self._band_half = model.geom_size[self._bands, 1]
        self.debounce_steps = debounce_steps
        self.previous = np.zeros((num_worlds, len(self.index)), dtype=bool)
        self.quiet = np.zeros((num_worlds, len(self.index)), dtype=np.int64)  # readings since the last change
        self.rearm()

    def rearm(self) -> None:
        self.previous[:] = False
        self.quiet[:] = self.debounce_steps + 1

    def contact(self, qpos: np.ndarray) -> np.ndarray:
        """[N, B]: whether any arm geom overlaps each sensing band with the worlds at qpos [N, nq]."""
        centre = np.empty((len(self._datas), len(self._arm), 3))
        axis = np.empty_like(centre)
        for w, data in enumerate(self._datas):
            data.qpos[:] = qpos[w]
            mujoco.mj_kinematics(self.model, data)
            centre[w] = data.geom_xpos[self._arm]
            axis[w] = data.geom_xmat[self._arm][:, 6:9]  # capsule axis: the frame's z (row-major xmat column 2)
        reach = self._half[:, None] * np.abs(axis[..., 2:3])
        lowest = centre[..., 2:3] - reach - self._radius[:, None]  # [N, G, 1]
        highest = centre[..., 2:3] + reach + self._radius[:, None]
        band_z = self._band_xyz[:, 2]
        near_z = (lowest <= band_z + self._band_half) & (highest >= band_z - self._band_half)  # [N, G, B]
        start = centre[..., :2] - self._half[:, None] * axis[..., :2]
        span = 2 * self._half[:, None] * axis[..., :2]
        offset = self._band_xyz[None, None, :, :2] - start[:, :, None, :]  # [N, G, B, 2]
        length2 = np.maximum((span**2).sum(-1), 1e-12)[..., None]
        t = np.clip((offset * span[:, :, None, :]).sum(-1) / length2, 0.0, 1.0)
        gap = np.linalg.norm(offset - t[..., None] * span[:, :, None, :], axis=-1)
        near_xy = gap <= self._band_radius + self._radius[:, None]
        touching = np.zeros((len(self._datas), len(self.index)), dtype=bool)
        for w, g, b in zip(*np.nonzero(near_z & near_xy)):
            if not touching[w, b]:
                touching[w, b] = (
                    mujoco.mj_geomDistance(self.model, self._datas[w], self._arm[g], self._bands[b], 1.0, None) < 0.0
                )
        return touching

    def update(self, qpos: np.ndarray) -> np.ndarray:
        """One reading at qpos [N, nq]; return which buttons flip [N, B]."""
        touching = self.contact(qpos)
        flip = touching & ~self.previous & (self.quiet > self.debounce_steps)
        self.quiet = np.where(flip, 0, self.quiet + 1)
        self.previous = touching
        return flip


class Latches:
    """ON/OFF state of every switch in N worlds, driven by the switch joints' positions substep by substep
    (sensor buttons: by ProximityButtons, once per control step).

    button (mechanical): toggles once when pressed past `toggle_threshold` of its travel; re-arms only after it came
    back above `rearm_threshold` (hysteresis). lever: ON once pushed past +threshold, OFF once past -threshold.
    tap: toggles every time it has turned a further quarter turn from the angle of its last toggle.
    """

    def __init__(self, spec: WorldSpec, layout: WorldLayout, num_worlds: int, model: mujoco.MjModel | None = None):
        kinds = np.array(layout.switch_kind)
        self.sensors = (
            ProximityButtons(model, layout, num_worlds, spec.debounce_steps) if np.any(kinds == "sensor") else None
        )
        self._qpos = layout.switch_qpos
        self._button = np.flatnonzero(kinds == "button")
        self._lever = np.flatnonzero(kinds == "lever")
        self._tap = np.flatnonzero(kinds == "tap")
        self._travel = spec.button_travel
        self._toggle = spec.toggle_threshold
        self._rearm = spec.rearm_threshold
        self._lever_threshold = np.radians(spec.lever_threshold)
        count = len(kinds)
        self.state = np.zeros((num_worlds, count), dtype=bool)
        self._armed = np.ones((num_worlds, len(self._button)), dtype=bool)
        self._quarter = np.zeros((num_worlds, len(self._tap)), dtype=np.int64)

    def press_depth(self, qpos: np.ndarray) -> np.ndarray:
        """Fraction of travel each button is pressed down, from qpos [..., nq]."""
        return -qpos[..., self._qpos[self._button]] / self._travel

    def reset(self, qpos: np.ndarray) -> None:
        """Derive the latch memory (armed, quarter turns) from the switch positions qpos [N, nq]."""
        self._armed[:] = self.press_depth(qpos) < self._toggle
        self._quarter[:] = np.round(qpos[:, self._qpos[self._tap]] / QUARTER_TURN)
        if self.sensors is not None:
            self.sensors.rearm()

    def set_state(self, state: np.ndarray) -> None:
        """Set every switch's state [N, K] (at reset); sensor buttons re-arm, as the Chapter 6 code's do."""
        self.state[:] = state
        if self.sensors is not None:
            self.sensors.rearm()

    def update(self, qpos: np.ndarray) -> np.ndarray:
        """Advance through per-substep qpos [N, S, nq]; return the number of toggles per world and switch [N, K]."""
        toggles = np.zeros(self.state.shape, dtype=np.int64)
        depth = self.press_depth(qpos)
        lever = qpos[..., self._qpos[self._lever]]
        tap = qpos[..., self._qpos[self._tap]]
        for s in range(qpos.shape[1]):
            flip = np.zeros(self.state.shape, dtype=bool)
            if len(self._button):
                fire = self._armed & (depth[:, s] >= self._toggle)
                self._armed = (self._armed & ~fire) | (depth[:, s] <= self._rearm)
                flip[:, self._button] = fire
            if len(self._lever):
                on = self.state[:, self._lever]
                flip[:, self._lever] = (~on & (lever[:, s] >= self._lever_threshold)) | (
                    on & (lever[:, s] <= -self._lever_threshold)
                )
            if len(self._tap):
                up = tap[:, s] >= (self._quarter + 1) * QUARTER_TURN
                down = tap[:, s] <= (self._quarter - 1) * QUARTER_TURN
                self._quarter += up.astype(np.int64) - down
                flip[:, self._tap] = up | down
            self.state ^= flip
            toggles += flip
        if self.sensors is not None:  # read once, at the control-step instant
            flip = self.sensors.update(qpos[:, -1])
            self.state[:, self.sensors.index] ^= flip
            toggles[:, self.sensors.index] += flip
        return toggles
