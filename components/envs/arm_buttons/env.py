"""TorchRL env over N batched arm-and-buttons worlds, with the episode semantics of the Chapter 6 code.

Observation (`ARM_STATE_VALUES` = 21, plus one per switch: 25): joint positions, velocities and actuator forces,
each divided by a fixed per-joint scale (`WorldSpec.state_scales`), and switch states mapped to -1 (OFF) / +1
(ON). The raw 0/1 goal is the separate key "goal". Reward: decrease of the Hamming distance to the goal minus
0.005 * |a|^2, with `a` the executed action: the agent passes its noisy, clipped action (eq. 6.24), and the env
clips again, so the cost is on what the arm was commanded, as in the Chapter 6 code. Episodes end by time limit
only.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from components.envs.arm_buttons.model import ARM_STATE_VALUES, JOINTS, OFF_RGBA, ON_RGBA, WorldSpec, build_model
from components.envs.arm_buttons.physics import BatchedWorlds, Latches
from components.envs.specs import set_control_specs

CONTROL_PERIOD = 0.2  # s per action (Chapter 6)
EPISODE_STEPS = 150  # 30 s episodes, truncated by time limit only
METABOLIC_COST = 0.005  # per unit squared normalised action


class ArmButtonsEnv(EnvBase):
    """N worlds stepped together; only full resets (all worlds at once) are supported."""

    def __init__(
        self, num_envs: int = 40, seed: int = 0, world: WorldSpec | None = None, num_threads: int | None = None
    ):
        super().__init__(batch_size=torch.Size([num_envs]), device="cpu")
        self.world_spec = world or WorldSpec()
        self.model, self.layout = build_model(self.world_spec)
        substeps = CONTROL_PERIOD / self.model.opt.timestep
        if abs(substeps - round(substeps)) > 1e-9:
            raise ValueError(f"timestep {self.model.opt.timestep} must divide the control period {CONTROL_PERIOD}")
        self.num_envs = num_envs
        self.episode_steps = EPISODE_STEPS
        self.control_period = CONTROL_PERIOD
        self.goal_dim = len(self.world_spec.actuators)
        self.action_dim = JOINTS  # a velocity command per joint
        self.obs_dim = ARM_STATE_VALUES + self.goal_dim
        self.worlds = BatchedWorlds(self.model, num_envs, round(substeps), num_threads)
        self.latches = Latches(self.world_spec, self.layout, num_envs, self.model)
        self.goal = np.zeros((num_envs, self.goal_dim), dtype=bool)
        self._t = 0
        self._renderer = None
        self._make_specs()
        self.set_seed(seed)

    def _make_specs(self) -> None:
        n = self.num_envs
        flag = dict(n=2, dtype=torch.bool)
        self.observation_spec = Composite(
            observation=Unbounded((n, self.obs_dim), dtype=torch.float32),
            goal=Bounded(0.0, 1.0, (n, self.goal_dim), dtype=torch.float32),
            success=Categorical(shape=(n, 1), **flag),
            toggles=Unbounded((n, 1), dtype=torch.float32),
            shape=(n,),
        )
        set_control_specs(self, n, self.action_dim)

    def _set_seed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)

    def rng_state(self) -> dict:
        """For checkpoints: every episode starts from a full reset, so the generator is the env's whole memory."""
        return self.rng.bit_generator.state

    def set_rng_state(self, state: dict) -> None:
        self.rng.bit_generator.state = state
        self._t = self.episode_steps  # force a reset before stepping

    # --- episode ---

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        if tensordict is not None and "_reset" in tensordict.keys():
            if not bool(tensordict["_reset"].all()):
                raise NotImplementedError(
                    "ArmButtonsEnv resets all worlds together; partial '_reset' masks are not supported"
                )
        qpos = np.tile(self.model.qpos0, (self.num_envs, 1))
        qpos[:, self.layout.arm_qpos] = self.layout.home
        self.worlds.set(qpos, np.zeros((self.num_envs, self.model.nv)))
        self.latches.reset(qpos)
        if self.world_spec.buttons == "sensor":
            # Chapter 6 code: home, set the buttons and the goal, then the random steps, with the sensors live
            # (a button the arm reaches in these steps toggles; the episode starts from the state after them)
            self._draw_buttons_and_goal()
            self._random_steps()
        else:  # the mechanical world's order: the random steps, then the buttons and the goal
            self._random_steps()
            self._draw_buttons_and_goal()
        self._t = 0
        false = torch.zeros((self.num_envs, 1), dtype=torch.bool)
        return self._output(
            toggles=np.zeros(self.num_envs), done=false, terminated=false.clone(), truncated=false.clone()
        )

    def _random_steps(self) -> None:
        for _ in range(self.world_spec.reset_steps):
            velocity = self.rng.uniform(-1.0, 1.0, (self.num_envs, JOINTS)) * self.layout.velocity_limit
            self.latches.update(self.worlds.step(velocity)[0])

    def _draw_buttons_and_goal(self) -> None:
        self.latches.set_state(self.rng.integers(0, 2, self.latches.state.shape).astype(bool))
        self.goal[:] = self.rng.integers(0, 2, self.goal.shape).astype(bool)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self._t >= self.episode_steps:
            raise RuntimeError("episode is over (time limit); call reset()")
        action = np.clip(tensordict["action"].detach().cpu().numpy().astype(np.float64), -1.0, 1.0)
        before = self.distance()
        qpos, _ = self.worlds.step(action * self.layout.velocity_limit)
        toggles = self.latches.update(qpos).sum(axis=1)
        reward = before - self.distance() - METABOLIC_COST * np.square(action).sum(axis=1)
        self._t += 1
        truncated = torch.full((self.num_envs, 1), self._t >= self.episode_steps, dtype=torch.bool)
        out = self._output(
            toggles=toggles, done=truncated.clone(), terminated=torch.zeros_like(truncated), truncated=truncated
        )
        out["reward"] = torch.as_tensor(reward, dtype=torch.float32).unsqueeze(-1)
        return out

    def distance(self) -> np.ndarray:
        """Hamming distance between switch states and goal, per world."""
        return (self.latches.state != self.goal).sum(axis=1).astype(np.float64)

    def observation(self) -> np.ndarray:
        lay, scale = self.layout, self.layout.obs_scale
        parts = (
            self.worlds.qpos[:, lay.arm_qpos] / scale["position"],
            self.worlds.qvel[:, lay.arm_dof] / scale["velocity"],
            self.worlds.sensordata[:, lay.force_sensor] / scale["force"],
            (self.latches.state - 0.5) / 0.5,
        )
        return np.concatenate(parts, axis=1).astype(np.float32)

    def _output(self, toggles, **flags) -> TensorDictBase:
        success = (self.latches.state == self.goal).all(axis=1, keepdims=True)
        return TensorDict(
            observation=torch.from_numpy(self.observation()),
            goal=torch.from_numpy(self.goal.astype(np.float32)),
            success=torch.from_numpy(success),
            toggles=torch.as_tensor(toggles, dtype=torch.float32).reshape(self.num_envs, 1),
            **flags,
            batch_size=self.batch_size,
        )

    # --- rendering ---

    def render(self, index: int = 0, width: int = 640, height: int = 480, camera: str = "overview") -> np.ndarray:
        """RGB frame (uint8 H x W x 3) of world `index`; switch caps (sensor buttons' discs) are green when ON,
        red when OFF."""
        if self._renderer is None or (self._renderer.width, self._renderer.height) != (width, height):
            if self._renderer is not None:
                self._renderer.close()
            self._render_model = copy.copy(self.model)  # own copy: cap colours are set per world
            # Software OpenGL (EGL on llvmpipe): shadows, reflections and multisampling cost 10x the frame.
            self._render_model.vis.quality.offsamples = 0
            self._render_data = mujoco.MjData(self._render_model)
            self._renderer = mujoco.Renderer(self._render_model, height, width)
            for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
                self._renderer.scene.flags[flag] = False
        for geom, on in zip(self.layout.cap_geom, self.latches.state[index]):
            self._render_model.geom_rgba[geom] = ON_RGBA if on else OFF_RGBA
        self._render_data.qpos[:] = self.worlds.qpos[index]
        self._render_data.qvel[:] = self.worlds.qvel[index]
        mujoco.mj_forward(self._render_model, self._render_data)
        self._renderer.update_scene(self._render_data, camera=camera)
        return self._renderer.render()

    def close(self, *, raise_if_closed: bool = True) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close(raise_if_closed=raise_if_closed)
