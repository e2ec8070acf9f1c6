"""TorchRL env over N batched binocular worlds (Chapter 5, sections 5.3.3 and 5.4.2): two eyes on a pan-tilt head
look at a textured screen that moves in front of them.

Action: one categorical per joint (a `MultiCategorical` [N, 4], the indices into Table B.2's action sets):
- pan, tilt: `PAN_TILT_VERGENCE_ACTIONS` px/iteration^2, added to the joint's speed (speed control);
- vergence: the same set in px/iteration, added to the vergence angle;
- cyclovergence: `CYCLOVERGENCE_ACTIONS` deg/iteration, added to the cyclovergence angle;
with 1 px = fine_fov / resolution = 0.28125 deg (BinocularSpec.degrees_per_pixel). An iteration: the speeds take
the action, pan and tilt move by their speed and stop at their range (a joint at its stop has moved only as far as
the stop, and that is its speed: the speed and the joint error say how the eyes really moved), vergence and
cyclovergence are clipped to their ranges, and the screen moves on by its angular speed.

Output each iteration, on `device`:
- "images" [N, 2 eyes (left, right), 2 scales (fine 9 deg, coarse 27 deg), 3, 32, 32] float32 RGB in [0, 1]:
  colour, because the thesis's reconstruction error divides by 3 N_pixels (eqs. 5.7, 5.11) and its decoders'
  widths (Table B.1: 384 = 8 x 8 x 3 x 2 frames, 768 = 8 x 8 x 3 x 4 frames) are those of RGB patches;
- "joint_errors" [N, 4]: e_p, e_t (px/iteration), e_v (px), e_c (deg), eqs. 5.1-5.4 (world.joint_errors);
- "joints" [N, 6]: pan, tilt, vergence, cyclovergence (deg), pan speed, tilt speed (deg/iteration);
- "reward" zero (the thesis's reward, eq. 5.15, comes from the encoders' reconstruction errors, not the world);
  "done" / "truncated" after `episode_steps` iterations, never "terminated".

Reset (section 5.4.2), per world: screen distance, screen speed (px/iteration) and direction (deg) uniform in
their ranges, a texture uniform over the bank, a vergence that fixates a distance uniform in `fixation_distance`,
a cyclovergence uniform in `cyclovergence_reset`; pan, tilt, their speeds and the screen's angles 0 (the screen
starts straight ahead). Worlds reset where "_reset" is set, all when it is absent. Every draw comes from the env's
seeded generator (on the CPU, whatever the device), so the same seed and actions give the same run.

Rendering: `spec.renderer` picks the batched homography renderer (homography.py, the default) or MuJoCo's
(mujoco_eyes.py, the reference); both render the same scene.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Composite, MultiCategorical, Unbounded
from torchrl.envs import EnvBase

from components.envs.binocular.homography import HomographyRenderer
from components.envs.binocular.textures import texture_bank
from components.envs.binocular.world import (
    CYCLOVERGENCE_ACTIONS,
    EYES,
    JOINT_NAMES,
    PAN_TILT_VERGENCE_ACTIONS,
    SCALES,
    BinocularSpec,
    fixation_vergence,
    joint_errors,
)
from components.envs.specs import set_reward_done_specs

ACTION_COUNTS = (len(PAN_TILT_VERGENCE_ACTIONS),) * 3 + (len(CYCLOVERGENCE_ACTIONS),)


class BinocularEnv(EnvBase):
    """N binocular worlds stepped together. State (float64, deg, on `device`): `joints` [N, 4] (pan, tilt,
    vergence, cyclovergence), `speeds` [N, 2] (pan, tilt; deg/iteration), `screen_distance` [N] (m),
    `screen_angles` [N, 2] and `screen_speed` [N, 2] (pan-wise, tilt-wise; deg, deg/iteration), `texture` [N]."""

    def __init__(
        self, num_envs: int = 20, seed: int = 0, spec: BinocularSpec | None = None, device: str | torch.device = "cpu"
    ):
        super().__init__(batch_size=torch.Size([num_envs]), device=device)
        self.spec = spec or BinocularSpec()
        self.num_envs = num_envs
        self.bank = texture_bank(self.spec.texture_size, self.spec.procedural_textures)
        if self.spec.renderer == "mujoco":
            # MuJoCo and its OpenGL context only when asked for: training renders with torch
            from components.envs.binocular.mujoco_eyes import MujocoRenderer

            self.renderer = MujocoRenderer(self.spec, self.bank)
        else:
            self.renderer = HomographyRenderer(self.spec, self.bank, self.device)
        as_tensor = dict(dtype=torch.float64, device=self.device)
        self.pixel_actions = torch.tensor(PAN_TILT_VERGENCE_ACTIONS, **as_tensor)
        self.cyclovergence_actions = torch.tensor(CYCLOVERGENCE_ACTIONS, **as_tensor)
        self.joints = torch.zeros(num_envs, len(JOINT_NAMES), **as_tensor)
        self.speeds = torch.zeros(num_envs, 2, **as_tensor)
        self.screen_distance = torch.ones(num_envs, **as_tensor)
        self.screen_angles = torch.zeros(num_envs, 2, **as_tensor)
        self.screen_speed = torch.zeros(num_envs, 2, **as_tensor)
        self.texture = torch.zeros(num_envs, dtype=torch.long, device=self.device)
        self.steps = torch.zeros(num_envs, dtype=torch.long, device=self.device)
        self._make_specs()
        self.set_seed(seed)

    def _make_specs(self) -> None:
        n, r = self.num_envs, self.spec.resolution
        self.observation_spec = Composite(
            images=Bounded(0.0, 1.0, (n, len(EYES), len(SCALES), 3, r, r), dtype=torch.float32, device=self.device),
            joint_errors=Unbounded((n, len(JOINT_NAMES)), dtype=torch.float32, device=self.device),
            joints=Unbounded((n, len(JOINT_NAMES) + 2), dtype=torch.float32, device=self.device),
            shape=(n,),
            device=self.device,
        )
        self.action_spec = MultiCategorical(ACTION_COUNTS, (n, len(ACTION_COUNTS)), device=self.device)
        set_reward_done_specs(self, n)

    def _set_seed(self, seed: int | None) -> None:
        self.generator = torch.Generator().manual_seed(0 if seed is None else seed)
        self.steps.fill_(self.spec.episode_steps)  # a new seed starts new episodes: reset before stepping

    def rng_state(self) -> torch.Tensor:
        """For checkpoints: a run resumes at an episode's start, so the generator is the env's whole memory."""
        return self.generator.get_state()

    def set_rng_state(self, state: torch.Tensor) -> None:
        self.generator.set_state(state)
        self.steps.fill_(self.spec.episode_steps)

    def _uniform(self, bounds: tuple[float, float]) -> torch.Tensor:
        low, high = bounds
        draw = torch.rand(self.num_envs, generator=self.generator, dtype=torch.float64)
        return (low + (high - low) * draw).to(self.device)

    # --- episode ---

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict["_reset"].reshape(self.num_envs).to(self.device)
        spec = self.spec
        # every world draws, reset or not: what a world draws does not depend on which others reset
        distance = self._uniform(spec.screen_distance)
        speed = self._uniform(spec.screen_speed) * spec.degrees_per_pixel
        direction = torch.deg2rad(self._uniform((0.0, 360.0)))
        fixated = self._uniform(spec.fixation_distance)
        cyclovergence = self._uniform(spec.cyclovergence_reset)
        texture = torch.randint(self.bank.shape[0], (self.num_envs,), generator=self.generator).to(self.device)
        still = torch.zeros_like(distance)
        joints = torch.stack((still, still, fixation_vergence(fixated, spec.baseline), cyclovergence), 1)
        where = mask[:, None]
        self.joints = torch.where(where, joints, self.joints)
        self.speeds = torch.where(where, 0.0, self.speeds)
        self.screen_distance = torch.where(mask, distance, self.screen_distance)
        self.screen_angles = torch.where(where, 0.0, self.screen_angles)
        screen_speed = torch.stack((speed * torch.cos(direction), speed * torch.sin(direction)), 1)
        self.screen_speed = torch.where(where, screen_speed, self.screen_speed)
        self.texture = torch.where(mask, texture, self.texture)
        self.steps = torch.where(mask, 0, self.steps)
        false = torch.zeros((self.num_envs, 1), dtype=torch.bool, device=self.device)
        return self._output(done=false, terminated=false.clone(), truncated=false.clone())

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if bool((self.steps >= self.spec.episode_steps).any()):
            raise RuntimeError("an episode is over (time limit); reset the worlds whose 'done' is set")
        action = tensordict["action"].to(self.device).long()
        spec, px = self.spec, self.spec.degrees_per_pixel
        self.speeds = self.speeds + self.pixel_actions[action[:, :2]] * px
        low = torch.tensor([spec.pan_range[0], spec.tilt_range[0]], dtype=torch.float64, device=self.device)
        high = torch.tensor([spec.pan_range[1], spec.tilt_range[1]], dtype=torch.float64, device=self.device)
        pan_tilt = torch.clamp(self.joints[:, :2] + self.speeds, low, high)
        self.speeds = pan_tilt - self.joints[:, :2]  # at a stop the joint moved only as far as the stop
        vergence = torch.clamp(self.joints[:, 2] + self.pixel_actions[action[:, 2]] * px, *spec.vergence_range)
        cyclovergence = torch.clamp(
            self.joints[:, 3] + self.cyclovergence_actions[action[:, 3]], *spec.cyclovergence_range
        )
        self.joints = torch.cat((pan_tilt, vergence[:, None], cyclovergence[:, None]), 1)
        self.screen_angles = self.screen_angles + self.screen_speed
        self.steps = self.steps + 1
        truncated = (self.steps >= spec.episode_steps)[:, None]
        out = self._output(done=truncated.clone(), terminated=torch.zeros_like(truncated), truncated=truncated)
        out["reward"] = torch.zeros((self.num_envs, 1), dtype=torch.float32, device=self.device)
        return out

    def errors(self) -> torch.Tensor:
        """[N, 4] float64 joint errors of eqs. 5.1-5.4 at the current state (px/iteration, px/iteration, px, deg)."""
        return joint_errors(
            self.speeds[:, 0],
            self.speeds[:, 1],
            self.joints[:, 2],
            self.joints[:, 3],
            self.screen_speed,
            self.screen_distance,
            self.spec,
        )

    def render_images(self) -> torch.Tensor:
        """[N, 2, 2, 3, R, R] the eyes' images at the current state, from the spec's renderer."""
        return self.renderer.render(self.joints, self.screen_distance, self.screen_angles, self.texture).to(self.device)

    def _output(self, **flags) -> TensorDictBase:
        return TensorDict(
            images=self.render_images(),
            joint_errors=self.errors().float(),
            joints=torch.cat((self.joints, self.speeds), 1).float(),
            **flags,
            batch_size=self.batch_size,
            device=self.device,
        )

    def close(self, *, raise_if_closed: bool = True) -> None:
        if hasattr(self.renderer, "close"):
            self.renderer.close()
        super().close(raise_if_closed=raise_if_closed)
