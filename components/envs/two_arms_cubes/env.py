"""TorchRL env over N batched two-arms-and-cubes worlds (Chapter 4, section 4.2.2).

Observation (`OBSERVATION_DIM` = 37), the world's whole state, so that the next observation is a function of the
observation and the action (what a forward model T(s, a) -> s' can learn exactly, Fig. 4.2 b):
- per arm joint (4): cos q, sin q and q' / top speed. Angles as cos/sin because the shoulders turn without limit;
- per cube (3): x, y (m), cos 4 yaw, sin 4 yaw (a square looks the same after a quarter turn), and its velocities
  x', y' / `CUBE_SPEED` and yaw' / `CUBE_SPIN`. Cube velocities are in although a pushed cube stops within a few
  control steps: without them the state would not be Markov while a cube slides;
- skin (4): per arm link, 1 if it touched anything (a cube or the other arm) during the control step, else 0.

Contacts, every step, as "contacts" [N, links, 2] (per link: arm-cube, arm-arm), "cube_contact" and "self_contact"
[N, 1] (any link): during the control step, i.e. in any of its physics substeps (MuJoCo's sensors read a substep's
starting state, so a step covers the instants from its start to just before its end, and each instant counts in
exactly one step), so a brief knock counts.

The platform's training-loop keys, as components/envs/dmc.py has them: "goal" is zero-width (no goals), "success"
is always False and "toggles" zero (no task, no switches).

Action: 4 torques in [-1, 1] (arm 0 shoulder, elbow, arm 1 shoulder, elbow), times `ArenaSpec.torque_limit`.
Reward: 0. The world has no task; the learner's reward is intrinsic (components/intrinsic.py). Episodes of
`ArenaSpec.episode_steps` steps, ended by time limit only; all N worlds reset together.

Reset: shoulders uniform in [-pi, pi), elbows uniform within their range, cubes uniform where an arm reaches them
(`ArenaSpec.cube_reach`) with a random yaw, all at rest; a draw in which any two bodies overlap is drawn again.
The draws come from the env's seeded generator and MuJoCo is deterministic: the same seed and actions give the
same trajectories.

`render` draws a world from above with each link coloured by its contact in the last step, as Fig. 4.1 (b-e)
colours its curves: arm-cube red, arm-arm blue.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from components.envs.arm_buttons.physics import BatchedWorlds
from components.envs.specs import set_control_specs
from components.envs.two_arms_cubes.model import ARMS, CLASSES, CUBES, JOINTS, LINKS, ArenaSpec, build_model

# the cube velocities' observation scales: under uniform random torques (8 worlds, one episode) pushed cubes peaked
# at 0.46 m/s and 11 rad/s
CUBE_SPEED = 1.0  # m/s
CUBE_SPIN = 10.0  # rad/s
OBSERVATION_DIM = 3 * JOINTS + 7 * CUBES + ARMS * LINKS
# render colours of a link by its contact during the step, as in Fig. 4.1 (b-e): arm-cube red, arm-arm blue
CONTACT_RGBA = {"cube": (0.9, 0.1, 0.1, 1.0), "arm": (0.1, 0.2, 0.95, 1.0)}


class TwoArmsCubesEnv(EnvBase):
    """N worlds stepped together; only full resets (all worlds at once) are supported."""

    def __init__(self, num_envs: int = 8, seed: int = 0, spec: ArenaSpec | None = None, num_threads: int | None = None):
        super().__init__(batch_size=torch.Size([num_envs]), device="cpu")
        self.spec = spec or ArenaSpec()
        self.model, self.layout = build_model(self.spec)
        self.num_envs = num_envs
        self.episode_steps = self.spec.episode_steps
        self.control_period = self.spec.control_period
        self.obs_dim = OBSERVATION_DIM
        self.action_dim = JOINTS
        self.goal_dim = 0
        self.worlds = BatchedWorlds(self.model, num_envs, self.spec.substeps, num_threads)
        self._scratch = mujoco.MjData(self.model)  # overlap checks of reset draws
        self.contacts = np.zeros((num_envs, ARMS * LINKS, len(CLASSES)), dtype=bool)
        self._t = 0
        self._renderer = None
        self._make_specs()
        self.set_seed(seed)

    def _make_specs(self) -> None:
        n, flag = self.num_envs, dict(n=2, dtype=torch.bool)
        self.observation_spec = Composite(
            observation=Unbounded((n, self.obs_dim), dtype=torch.float32),
            goal=Unbounded((n, 0), dtype=torch.float32),
            success=Categorical(shape=(n, 1), **flag),
            toggles=Unbounded((n, 1), dtype=torch.float32),
            contacts=Categorical(shape=(n, ARMS * LINKS, len(CLASSES)), **flag),
            cube_contact=Categorical(shape=(n, 1), **flag),
            self_contact=Categorical(shape=(n, 1), **flag),
            shape=(n,),
        )
        set_control_specs(self, n, self.action_dim)

    def _set_seed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)
        self._t = self.episode_steps  # a new seed starts a new episode: force a reset before stepping

    def rng_state(self) -> dict:
        """For checkpoints: every episode starts from a full reset, so the generator is the env's whole memory."""
        return self.rng.bit_generator.state

    def set_rng_state(self, state: dict) -> None:
        self.rng.bit_generator.state = state
        self._t = self.episode_steps

    # --- episode ---

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        if tensordict is not None and "_reset" in tensordict.keys() and not bool(tensordict["_reset"].all()):
            raise NotImplementedError(
                "TwoArmsCubesEnv resets all worlds together; partial '_reset' masks are not supported"
            )
        qpos = np.stack([self._draw_pose() for _ in range(self.num_envs)])
        self.worlds.set(qpos, np.zeros((self.num_envs, self.model.nv)))
        self.contacts[:] = False
        self._t = 0
        false = torch.zeros((self.num_envs, 1), dtype=torch.bool)
        return self._output(done=false, terminated=false.clone(), truncated=false.clone())

    def _draw_pose(self) -> np.ndarray:
        """One world's qpos with nothing overlapping, by rejection."""
        lay, spec = self.layout, self.spec
        elbow = np.radians(spec.elbow_range)
        bases = np.array([[-spec.base_x, 0.0], [spec.base_x, 0.0]])
        margin = np.array(spec.arena_half) - 0.05 - spec.cube_size / 2
        while True:
            qpos = self.model.qpos0.copy()
            qpos[lay.arm_qpos[0::LINKS]] = self.rng.uniform(-np.pi, np.pi, ARMS)
            qpos[lay.arm_qpos[1::LINKS]] = self.rng.uniform(-elbow, elbow, ARMS)
            for cube in range(CUBES):
                while True:
                    xy = self.rng.uniform(-margin, margin)
                    if np.min(np.linalg.norm(bases - xy, axis=1)) <= spec.cube_reach:
                        break
                qpos[lay.cube_qpos[cube]] = (*xy, self.rng.uniform(-np.pi / 4, np.pi / 4))
            self._scratch.qpos[:] = qpos
            mujoco.mj_kinematics(self.model, self._scratch)
            mujoco.mj_collision(self.model, self._scratch)
            if self._scratch.ncon == 0:
                return qpos

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self._t >= self.episode_steps:
            raise RuntimeError("episode is over (time limit); call reset()")
        action = np.clip(tensordict["action"].detach().cpu().numpy().astype(np.float64), -1.0, 1.0)
        _, sensors = self.worlds.step(action)
        # a contact at any substep of the control step counts
        self.contacts[:] = (sensors[:, :, self.layout.skin] > 0).any(axis=1)
        self._t += 1
        truncated = torch.full((self.num_envs, 1), self._t >= self.episode_steps, dtype=torch.bool)
        out = self._output(done=truncated.clone(), terminated=torch.zeros_like(truncated), truncated=truncated)
        out["reward"] = torch.zeros((self.num_envs, 1), dtype=torch.float32)
        return out

    def observation(self) -> np.ndarray:
        lay, qpos, qvel = self.layout, self.worlds.qpos, self.worlds.qvel
        angles = qpos[:, lay.arm_qpos]
        cube_pose, cube_velocity = qpos[:, lay.cube_qpos], qvel[:, lay.cube_dof]  # [N, CUBES, 3]
        cubes = np.concatenate(
            (
                cube_pose[..., :2],
                np.cos(4 * cube_pose[..., 2:]),
                np.sin(4 * cube_pose[..., 2:]),
                cube_velocity[..., :2] / CUBE_SPEED,
                cube_velocity[..., 2:] / CUBE_SPIN,
            ),
            axis=2,
        )
        parts = (
            np.cos(angles),
            np.sin(angles),
            qvel[:, lay.arm_dof] / self.spec.top_speed,
            cubes.reshape(self.num_envs, -1),
            self.contacts.any(axis=2),
        )
        return np.concatenate(parts, axis=1).astype(np.float32)

    def _output(self, **flags) -> TensorDictBase:
        contacts = torch.from_numpy(self.contacts.copy())
        return TensorDict(
            observation=torch.from_numpy(self.observation()),
            goal=torch.zeros((self.num_envs, 0)),
            success=torch.zeros((self.num_envs, 1), dtype=torch.bool),
            toggles=torch.zeros((self.num_envs, 1)),
            contacts=contacts,
            cube_contact=contacts[..., CLASSES.index("cube")].any(dim=1, keepdim=True),
            self_contact=contacts[..., CLASSES.index("arm")].any(dim=1, keepdim=True),
            **flags,
            batch_size=self.batch_size,
        )

    # --- rendering ---

    def render(self, index: int = 0, width: int = 640, height: int = 420, camera_id: int = 0) -> np.ndarray:
        """RGB frame (uint8 H x W x 3) of world `index` from the model's camera `camera_id` (0: its only one, from
        above); a link that touched a cube during the last step is red, one that touched the other arm blue (both:
        blue)."""
        if self._renderer is None or (self._renderer.width, self._renderer.height) != (width, height):
            if self._renderer is not None:
                self._renderer.close()
            self._render_model = copy.copy(self.model)  # own copy: link colours are set per frame
            self._render_model.vis.quality.offsamples = 0  # software OpenGL: multisampling costs most of a frame
            self._link_rgba = self._render_model.geom_rgba[self.layout.link_geoms].copy()
            self._render_data = mujoco.MjData(self._render_model)
            self._renderer = mujoco.Renderer(self._render_model, height, width)
        for link, geom in enumerate(self.layout.link_geoms):
            rgba = self._link_rgba[link]
            for kind in CLASSES:
                if self.contacts[index, link, CLASSES.index(kind)]:
                    rgba = CONTACT_RGBA[kind]
            self._render_model.geom_rgba[geom] = rgba
        self._render_data.qpos[:] = self.worlds.qpos[index]
        mujoco.mj_kinematics(self._render_model, self._render_data)
        mujoco.mj_camlight(self._render_model, self._render_data)  # the camera's pose: kinematics leaves it unset
        self._renderer.update_scene(self._render_data, camera=camera_id)
        return self._renderer.render()

    def close(self, *, raise_if_closed: bool = True) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close(raise_if_closed=raise_if_closed)
