"""Realistic multimodal input, sections 3.3.6-3.3.10: two 7-DoF arms side by side, seen by a camera and felt
through the right arm's joints.

- Vision y_v: a 32 x 64 RGB frame of both arms, pixel values in [-1, 1] (section 3.3.6). Not the thesis's, an
  option: the frames z-scored (`standardize_frames`), as eq. 3.3 z-scores the synthetic modalities.
- Proprioception y_p: the right arm's joint positions and velocities, z-scored.
- Readout targets (section 3.3.8): both arms' joint positions, velocities and end-effector positions, z-scored.
  The left arm's velocity is in neither modality (Fig. 3.3): its readout must stay at chance, 1.0.

The arm is the arm-and-buttons world's (components/envs/arm_buttons/model.py), built twice with explicit
parameters (the iiwa 14 values) and attached under the prefixes `left/` and `right/`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from dm_control import mjcf  # noqa: E402

from components.encoders.architectures import VisionPathway  # noqa: E402
from components.envs.arm_buttons.model import WorldSpec, _add_arm  # noqa: E402
from components.registry import entries, register  # noqa: E402

# The iiwa 14 arm, stated here rather than taken from WorldSpec's defaults (which belong to Chapter 6's world).
ARM = dict(
    link_lengths=(0.36, 0.42, 0.40, 0.126),
    tool_length=0.10,
    tool_radius=0.04,
    link_radii=(0.07, 0.07, 0.065, 0.065, 0.06, 0.055, 0.045),
    link_masses=(5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2),
    joint_range=(170, 120, 170, 120, 170, 120, 175),
    velocity_limit=(85, 85, 100, 75, 130, 135, 135),
    torque_limit=(320, 320, 176, 176, 110, 40, 40),
    kv=(86, 86, 40, 54, 19, 6.8, 6.8),
    armature=(0.8, 0.8, 0.4, 0.4, 0.2, 0.1, 0.1),
    gravity_compensation=True,
)
SIDES = ("left", "right")
HEIGHT, WIDTH = 32, 64  # section 3.3.6


# The camera of the first two-arm datasets, (distance m, height m, fovy deg). Each arm is then a line 1-2 px wide and
# the mean-frame error a third of the thesis's chance level (section 3.4.3). Their caches keep their names.
FIRST_CAMERA = (3.4, 0.8, 40.0)


def two_arms(separation: float, camera: tuple[float, float, float]) -> mujoco.MjModel:
    """Fig. 3.2's scene: the two arms `separation` m apart on a floor and a camera facing both, `camera` = (distance
    from the arms' plane m, height m, vertical field of view deg), tilted 7 deg down."""
    distance, height, fovy = camera
    scene = mjcf.RootElement(model="two_arms")
    scene.compiler.angle = "radian"
    scene.worldbody.add("light", pos=(0, 0, 3), dir=(0, 0, -1), diffuse=(0.9, 0.9, 0.9))
    scene.worldbody.add("geom", name="floor", type="plane", size=(3, 3, 0.1), rgba=(0.3, 0.35, 0.4, 1))
    scene.worldbody.add(
        "camera", name="front", pos=(distance, 0, height), xyaxes=(0, 1, 0, -0.12, 0, 1), fovy=fovy
    )  # image right = +y
    spec = WorldSpec(**ARM)
    for side, y in zip(SIDES, (-separation / 2, separation / 2)):
        arm = mjcf.RootElement(model=side)
        _add_arm(arm.worldbody, arm.actuator, arm.sensor, spec)
        scene.worldbody.add("site", name=f"{side}_base", pos=(0, y, 0)).attach(arm)
    return mujoco.MjModel.from_xml_string(scene.to_xml_string(), scene.get_assets())


@dataclasses.dataclass(frozen=True)
class RealisticSpec:
    """The dataset's generation parameters (its cache file is named after them) and how its frames are encoded."""

    size: int
    test_size: int
    seed: int
    separation: float
    pose_fraction: float  # joint positions uniform in this fraction of each joint's range
    camera: tuple[float, float, float]  # distance from the arms' plane m, height m, vertical field of view deg
    cache_dir: str
    vision: VisionPathway  # option 1 or 2 of section 3.3.7; not part of the frames, so not of the cache name
    standardize_frames: bool = False  # not the thesis's: y_v z-scored at load; not part of the cache name either

    @property
    def name(self) -> str:
        camera = "" if self.camera == FIRST_CAMERA else "_cam{:g}_{:g}_fovy{:g}".format(*self.camera)
        return (
            f"two_arms_n{self.size}_test{self.test_size}_seed{self.seed}_sep{self.separation:g}"
            f"_pose{self.pose_fraction:g}{camera}_{HEIGHT}x{WIDTH}"
        )

    def load(self) -> RealisticData:
        return RealisticData.load_or_generate(self)


TARGETS = ("pos_l", "vel_l", "ee_l", "pos_r", "vel_r", "ee_r")  # section 3.3.8's y_target, in order


@dataclasses.dataclass
class RealisticData:
    frames: torch.Tensor  # (N, 3, 32, 64) in [-1, 1], or z-scored: (pixels - mean frame) / frame_scale
    proprio: torch.Tensor  # (N, 14): right arm's positions and velocities, z-scored
    targets: torch.Tensor  # (N, 34): TARGETS concatenated, z-scored
    test_size: int
    seconds_per_frame: float
    frame_scale: float = 1.0  # a frame error times frame_scale**2 is in [-1, 1] pixel units, the figures' units

    SLICES = {
        "pos_l": slice(0, 7),
        "vel_l": slice(7, 14),
        "ee_l": slice(14, 17),
        "pos_r": slice(17, 24),
        "vel_r": slice(24, 31),
        "ee_r": slice(31, 34),
    }

    def split(self, part: str) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        cut = slice(0, -self.test_size) if part == "train" else slice(-self.test_size, None)
        return self.frames[cut], self.proprio[cut], self.targets[cut]

    @classmethod
    def load_or_generate(cls, spec: RealisticSpec) -> RealisticData:
        path = Path(spec.cache_dir) / f"{spec.name}.npz"
        if not path.exists():
            generate(spec, path)
        with np.load(path) as f:
            meta = json.loads(str(f["meta"]))
            frames = torch.from_numpy(f["frames"]).permute(0, 3, 1, 2).float() / 127.5 - 1.0
            state = {
                key: torch.from_numpy(f[key]).float() for key in ("pos_l", "vel_l", "ee_l", "pos_r", "vel_r", "ee_r")
            }
        train = slice(0, -spec.test_size)
        z = {k: (v - v[train].mean(0)) / v[train].std(0).clamp_min(1e-6) for k, v in state.items()}
        frame_scale = 1.0
        if spec.standardize_frames:
            # One scale for all pixels (a per-pixel one would blow up the near-constant floor): each pixel's
            # variance over the training frames is then 1 on average, as each z-scored joint's is.
            frame_scale = float(frames[train].var(dim=0).mean().sqrt())
            frames = (frames - frames[train].mean(dim=0)) / frame_scale
        return cls(
            frames,
            torch.cat([z["pos_r"], z["vel_r"]], dim=1),
            torch.cat([z[k] for k in TARGETS], dim=1),
            spec.test_size,
            meta["seconds_per_frame"],
            frame_scale,
        )


def generate(spec: RealisticSpec, path: Path) -> None:
    """Random poses and velocities of both arms (uniform in `pose_fraction` of the joint ranges, and in the
    velocity limits), one rendered frame each; the rendering cost per frame goes into the file."""
    model = two_arms(spec.separation, spec.camera)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(spec.seed)
    renderer = mujoco.Renderer(model, HEIGHT, WIDTH)
    joints = {
        side: [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{side}/j{j + 1}") for j in range(7)]
        for side in SIDES
    }
    tips = {side: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{side}/tool_tip") for side in SIDES}
    limits = np.radians(np.asarray(ARM["joint_range"], float)) * spec.pose_fraction
    vmax = np.radians(np.asarray(ARM["velocity_limit"], float))
    total = spec.size + spec.test_size
    frames = np.zeros((total, HEIGHT, WIDTH, 3), np.uint8)
    record = {
        f"{k}_{s[0]}": np.zeros((total, 3 if k == "ee" else 7), np.float32) for k in ("pos", "vel", "ee") for s in SIDES
    }
    render_seconds = 0.0
    for i in range(total):
        for side in SIDES:
            pos, vel = rng.uniform(-limits, limits), rng.uniform(-vmax, vmax)
            data.qpos[model.jnt_qposadr[joints[side]]] = pos
            data.qvel[model.jnt_dofadr[joints[side]]] = vel
            record[f"pos_{side[0]}"][i], record[f"vel_{side[0]}"][i] = pos, vel
        mujoco.mj_forward(model, data)
        for side in SIDES:
            record[f"ee_{side[0]}"][i] = data.site_xpos[tips[side]]
        started = time.perf_counter()
        renderer.update_scene(data, camera="front")
        frames[i] = renderer.render()
        render_seconds += time.perf_counter() - started
    renderer.close()
    meta = {**dataclasses.asdict(spec), "seconds_per_frame": render_seconds / total, "gl": os.environ.get("MUJOCO_GL")}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, frames=frames, meta=json.dumps(meta), **record)
    os.replace(tmp, path)


@register("encoder_data", "two_arms", "sections 3.3.6-3.3.8: frames of two arms and the right arm's proprioception")
def two_arms_data(
    size: int = 20000,
    test_size: int = 2000,
    seed: int = 0,
    separation: float = 1.2,
    pose_fraction: float = 0.5,
    camera_distance: float = 1.7,
    camera_height: float = 0.95,
    fovy: float = 45.0,
    cache_dir: str = "data/encoders",
    vision: str = "conv",
    standardize_frames: bool = False,
) -> RealisticSpec:
    if size < 1 or test_size < 2:
        raise ValueError(f"encoders_data.size: expected size >= 1 and test_size >= 2, got {size}, {test_size}")
    if not 0 < pose_fraction <= 1:
        raise ValueError(f"encoders_data.pose_fraction: expected a float in (0, 1], got {pose_fraction}")
    if not camera_distance > 0:
        raise ValueError(f"encoders_data.camera_distance: expected a distance > 0 m, got {camera_distance}")
    if not camera_height > 0:
        raise ValueError(f"encoders_data.camera_height: expected a height > 0 m, got {camera_height}")
    if not 0 < fovy < 180:
        raise ValueError(f"encoders_data.fovy: expected an angle in (0, 180) deg, got {fovy}")
    pathways = entries("encoder_vision")
    if vision not in pathways:
        raise ValueError(f"encoders_data.vision: unknown {vision!r} (choices: {', '.join(sorted(pathways))})")
    pathway = pathways[vision].factory()
    return RealisticSpec(
        size,
        test_size,
        seed,
        float(separation),
        float(pose_fraction),
        (float(camera_distance), float(camera_height), float(fovy)),
        cache_dir,
        pathway,
        standardize_frames,
    )
