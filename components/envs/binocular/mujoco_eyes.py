"""The reference renderer: MuJoCo offscreen (OpenGL, MUJOCO_GL=egl) with real cameras on real joints.

The model is the head as a chain of hinges (pan, tilt, then per eye vergence and cyclovergence, the axes of
world.py; one vergence joint of the world is the two eyes' vergence hinges at +-v/2, and likewise cyclovergence),
a fine and a coarse camera per eye at the eye's centre, and the screen as a mocap body holding a textured plane
(a 2D texture maps once over a plane geom, row 0 at its +y edge). One material per texture of the bank; a frame
sets the hinges, the mocap pose and the material, runs forward kinematics and renders the four cameras.
MuJoCo bakes a plane's size into the OpenGL context when it is made, so the plane keeps a half side of 1 and a
frame scales the whole scene by 1 / h instead (the eyes' offsets and the screen's position; h the screen's half
side): a pinhole camera's image does not change when the whole scene is scaled.
Lighting is the headlight's ambient term alone (no diffuse, no specular), so a pixel is the texture's colour, as
the homography renderer draws it. One world at a time: this is the reference, not the fast path.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from components.envs.binocular.world import (  # noqa: E402
    CYCLOVERGENCE_AXES,
    EYES,
    PAN_AXIS,
    SCALES,
    TILT_AXIS,
    VERGENCE_AXES,
    BinocularSpec,
    screen_pose,
)

INERTIAL = '<inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>'  # moving bodies need a mass


def _axis(axis) -> str:
    return " ".join(str(value) for value in axis)


def head_xml(spec: BinocularSpec, textures: int) -> str:
    """The MJCF of the head, its cameras and the screen, with `textures` flat placeholder textures whose texels
    `MujocoRenderer` overwrites."""
    eyes = []
    for eye, name in enumerate(EYES):
        x = (-1 if eye == 0 else 1) * spec.baseline / 2
        cameras = "".join(
            f'<camera name="{name}_{scale}" fovy="{fov}"/>' for scale, fov in zip(SCALES, spec.fovs, strict=True)
        )
        eyes.append(
            f'<body name="{name}_eye" pos="{x} 0 0">{INERTIAL}'
            f'<joint name="{name}_vergence" type="hinge" axis="{_axis(VERGENCE_AXES[eye])}"/>'
            f'<body name="{name}_globe">{INERTIAL}'
            f'<joint name="{name}_cyclovergence" type="hinge" axis="{_axis(CYCLOVERGENCE_AXES[eye])}"/>'
            f"{cameras}</body></body>"
        )
    size = spec.texture_size
    assets = "".join(
        f'<texture name="texture{k}" type="2d" builtin="flat" width="{size}" height="{size}" rgb1="0 0 0"/>'
        f'<material name="material{k}" texture="texture{k}" specular="0" shininess="0" reflectance="0"/>'
        for k in range(textures)
    )
    return f"""<mujoco model="binocular">
  <visual>
    <headlight ambient="1 1 1" diffuse="0 0 0" specular="0 0 0"/>
    <quality offsamples="0"/>
  </visual>
  <asset>{assets}</asset>
  <worldbody>
    <body name="pan">{INERTIAL}<joint name="pan" type="hinge" axis="{_axis(PAN_AXIS)}"/>
      <body name="tilt">{INERTIAL}<joint name="tilt" type="hinge" axis="{_axis(TILT_AXIS)}"/>
        {"".join(eyes)}
      </body>
    </body>
    <body name="screen" mocap="true">
      <geom name="screen" type="plane" size="1 1 1" material="material0" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>"""


class MujocoRenderer:
    """Renders [N, 2 eyes, 2 scales, 3, R, R] float32 images in [0, 1], world by world, with MuJoCo's OpenGL."""

    def __init__(self, spec: BinocularSpec, bank: torch.Tensor):
        self.spec = spec
        self.model = mujoco.MjModel.from_xml_string(head_xml(spec, bank.shape[0]))
        texels = bank.permute(0, 2, 3, 1).numpy()  # [T, S, S, 3], row 0 at the top: MuJoCo's order for a plane
        for k in range(bank.shape[0]):
            start = self.model.tex_adr[k]
            self.model.tex_data[start : start + texels[k].size] = texels[k].reshape(-1)
        self.data = mujoco.MjData(self.model)
        self.screen_geom = self.model.geom("screen").id
        self.screen_body = self.model.body("screen").mocapid[0]
        self.eye_bodies = [self.model.body(f"{eye}_eye").id for eye in EYES]
        self.qpos = {name: self.model.jnt_qposadr[self.model.joint(name).id] for name in self._joint_names()}
        self.cameras = [f"{eye}_{scale}" for eye in EYES for scale in SCALES]
        self.renderer = mujoco.Renderer(self.model, spec.resolution, spec.resolution)  # uploads the textures

    @staticmethod
    def _joint_names() -> list[str]:
        return ["pan", "tilt", *(f"{eye}_{joint}" for eye in EYES for joint in ("vergence", "cyclovergence"))]

    def render(
        self, joints: torch.Tensor, distance: torch.Tensor, screen_angles: torch.Tensor, texture: torch.Tensor
    ) -> torch.Tensor:
        """As HomographyRenderer.render."""
        n, r = joints.shape[0], self.spec.resolution
        centre, turn, half_side = (
            value.numpy()
            for value in screen_pose(distance.double().cpu(), screen_angles.double().cpu(), self.spec.screen_angle)
        )
        angles = np.radians(joints.double().cpu().numpy())
        frames = np.zeros((n, len(EYES), len(SCALES), r, r, 3), dtype=np.uint8)
        for world in range(n):
            pan, tilt, vergence, cyclovergence = angles[world]
            values = {"pan": pan, "tilt": tilt}
            for eye in EYES:  # one world joint, two hinges: each eye turns by half the angle
                values[f"{eye}_vergence"], values[f"{eye}_cyclovergence"] = vergence / 2, cyclovergence / 2
            for name, value in values.items():
                self.data.qpos[self.qpos[name]] = value
            scale = 1 / half_side[world]
            for body, side in zip(self.eye_bodies, (-1, 1), strict=True):
                self.model.body_pos[body] = (side * self.spec.baseline / 2 * scale, 0.0, 0.0)
            self.data.mocap_pos[self.screen_body] = centre[world] * scale
            mujoco.mju_mat2Quat(self.data.mocap_quat[self.screen_body], turn[world].reshape(-1))
            self.model.geom_matid[self.screen_geom] = int(texture[world])
            mujoco.mj_kinematics(self.model, self.data)
            mujoco.mj_camlight(self.model, self.data)
            for index, camera in enumerate(self.cameras):
                self.renderer.update_scene(self.data, camera=camera)
                frames[world, index // len(SCALES), index % len(SCALES)] = self.renderer.render()
        images = torch.from_numpy(frames).permute(0, 1, 2, 5, 3, 4).float() / 255
        return images.to(joints.device)

    def close(self) -> None:
        self.renderer.close()
