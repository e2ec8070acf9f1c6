"""The binocular world of Chapter 5 (sections 5.3.3 and 5.4.2, Table B.2): its parameters, the eyes' and the screen's
kinematics, the joint errors of eqs. 5.1-5.4 and the action sets.

Frames (metres, degrees): the head's frame has x to the right, y up and the gaze straight ahead along -z, the
convention of MuJoCo's cameras (a camera looks along its -z with y up), so an eye's camera frame is the eye's frame.
The eyes sit at (-baseline / 2, 0, 0) (left) and (+baseline / 2, 0, 0) (right) on a pan-tilt head; a rotation
about an axis follows the right-hand rule:
- pan about (0, -1, 0), tilt about (1, 0, 0): positive pan looks right, positive tilt looks up;
- vergence v turns each eye inwards by v / 2 (left eye about (0, -1, 0), right eye about (0, 1, 0)), so v = 0 is
  parallel gaze and v = 20 deg is "inward rotation of each eye by 10 deg" (section 5.4.2);
- cyclovergence c turns each eye about its line of sight by c / 2 in opposite directions (left eye about (0, 0, 1),
  right eye about (0, 0, -1): seen from behind, the left eye counter-clockwise), as section 5.3.4 says "a rotation
  of 2 deg of the cyclovergence joint corresponds to the rotation of both eyes by 1 deg in opposite directions".
An eye's rotation is R_pan R_tilt R_vergence R_cyclovergence, the chain of hinges of the MuJoCo model.

The screen moves on the same gimbal as the head: at screen angles (s_p, s_t) and distance d its centre is
R_pan(s_p) R_tilt(s_t) (0, 0, -d) and its face is turned by the same rotation towards the head. Head angles equal to
the screen's put the screen straight ahead and fronto-parallel, so the cyclovergence that fixates it is 0 for every
screen position (s_c = 0 in eq. 5.4; the thesis measures only that case, section 5.3.3), and the screen angles'
rates are the pan and tilt speeds that track it (s_p', s_t' of eqs. 5.1, 5.2). The screen's side grows with its
distance so that it always subtends `screen_angle`: the images at fixation do not depend on the distance, only the
disparities of a wrong vergence do.

Units of the joint errors and actions, as the thesis gives them: pan, tilt and vergence in pixels of the fine
camera, 1 px = fine_fov / resolution = 9 / 32 = 0.28125 deg (section 5.3.4; the coarse camera's errors are counted
in the same fine pixels); cyclovergence in degrees.
"""

from __future__ import annotations

import dataclasses
import math

import torch

# Table B.2 / section 5.4.2: pan and tilt in px/iteration^2 (the action changes the joint's speed), vergence in
# px/iteration (the action changes its angle), cyclovergence in deg/iteration
PAN_TILT_VERGENCE_ACTIONS = (-4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0)
CYCLOVERGENCE_ACTIONS = (-3.58, -1.79, 0.0, 1.79, 3.58)
JOINT_NAMES = ("pan", "tilt", "vergence", "cyclovergence")
EYES = ("left", "right")
SCALES = ("fine", "coarse")
RENDERERS = ("homography", "mujoco")

PAN_AXIS = (0.0, -1.0, 0.0)
TILT_AXIS = (1.0, 0.0, 0.0)
VERGENCE_AXES = ((0.0, -1.0, 0.0), (0.0, 1.0, 0.0))  # left, right: both inwards for v > 0
CYCLOVERGENCE_AXES = ((0.0, 0.0, 1.0), (0.0, 0.0, -1.0))  # left, right: opposite directions about the gaze


def _range_pair(key: str, value, lowest: float, highest: float) -> tuple[float, float]:
    """A [low, high] pair of a config key, checked to lie in [lowest, highest] with low <= high."""
    pair = tuple(value) if isinstance(value, (list, tuple)) else (value,)
    if len(pair) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair):
        raise ValueError(f"env.{key}: needs two numbers [low, high], got {value!r}")
    if not lowest <= pair[0] <= pair[1] <= highest:
        raise ValueError(f"env.{key}: needs {lowest} <= low <= high <= {highest}, got {list(pair)}")
    return float(pair[0]), float(pair[1])


@dataclasses.dataclass(frozen=True)
class BinocularSpec:
    """The world's parameters: the thesis's values (sections 5.3.3, 5.4.2, Table B.2) and, marked, choices made
    here where it gives none."""

    baseline: float = 0.068  # m between the eyes (section 5.3.3)
    fine_fov: float = 9.0  # deg, camera opening angle of the fine scale
    coarse_fov: float = 27.0  # deg, of the coarse scale
    resolution: int = 32  # px, height = width, both scales
    pan_range: tuple = (-10.0, 10.0)  # deg (Table B.2)
    tilt_range: tuple = (-10.0, 10.0)  # deg (Table B.2)
    vergence_range: tuple = (0.0, 20.0)  # deg (Table B.2)
    cyclovergence_range: tuple = (-10.0, 10.0)  # deg (section 5.4.2)
    # reset draws (section 5.4.2), each uniform in [low, high]
    screen_distance: tuple = (0.5, 5.0)  # m
    screen_speed: tuple = (0.0, 4.0)  # px/iteration, in a direction uniform in [0, 360) deg
    fixation_distance: tuple = (0.5, 5.0)  # m, the distance the reset vergence fixates
    cyclovergence_reset: tuple = (-5.0, 5.0)  # deg
    episode_steps: int = 10  # iterations (Table B.2)
    # choice: the angle the square screen subtends. 60 deg covers the coarse camera's 27 deg when the screen is up
    # to 16.5 deg off the gaze: an episode moves it at most 10 x 4 px = 11.25 deg
    screen_angle: float = 60.0
    # choice: texels per side of a texture; 60 deg / 256 = 0.23 deg per texel, finer than a fine pixel (0.28 deg)
    texture_size: int = 256
    procedural_textures: int = 16  # choice: 1/f colour noise textures beside the natural images
    renderer: str = "homography"  # "homography" (torch, batched; training) or "mujoco" (offscreen, the reference)

    def __post_init__(self):
        for key, lowest, highest in (
            ("pan_range", -90.0, 90.0),
            ("tilt_range", -90.0, 90.0),
            ("vergence_range", 0.0, 90.0),
            ("cyclovergence_range", -90.0, 90.0),
            ("screen_distance", 1e-3, math.inf),
            ("screen_speed", 0.0, math.inf),
            ("fixation_distance", 1e-3, math.inf),
            ("cyclovergence_reset", -90.0, 90.0),
        ):
            object.__setattr__(self, key, _range_pair(key, getattr(self, key), lowest, highest))
        for key in ("baseline", "fine_fov", "coarse_fov", "screen_angle"):
            if not getattr(self, key) > 0:
                raise ValueError(f"env.{key}: must be > 0, got {getattr(self, key)}")
        for key in ("fine_fov", "coarse_fov", "screen_angle"):
            if not getattr(self, key) < 180:
                raise ValueError(f"env.{key}: must be < 180 deg, got {getattr(self, key)}")
        for key in ("resolution", "episode_steps", "texture_size"):
            if not getattr(self, key) >= 1:
                raise ValueError(f"env.{key}: must be >= 1, got {getattr(self, key)}")
        if self.procedural_textures < 0:
            raise ValueError(f"env.procedural_textures: must be >= 0, got {self.procedural_textures}")
        if self.renderer not in RENDERERS:
            raise ValueError(f"env.renderer: {self.renderer!r} is not one of {', '.join(RENDERERS)}")
        low, high = self.cyclovergence_reset
        if not self.cyclovergence_range[0] <= low <= high <= self.cyclovergence_range[1]:
            raise ValueError(f"env.cyclovergence_reset: must lie in cyclovergence_range, got {[low, high]}")
        for key in ("screen_distance", "fixation_distance"):  # the vergence that fixates it must be reachable
            vergence = fixation_vergence(torch.tensor(getattr(self, key), dtype=torch.float64), self.baseline)
            if not self.vergence_range[0] <= float(vergence.min()) <= float(vergence.max()) <= self.vergence_range[1]:
                raise ValueError(
                    f"env.{key}: fixating {list(getattr(self, key))} m needs vergence "
                    f"{[round(float(v), 3) for v in vergence.flip(0)]} deg, outside vergence_range"
                )

    @property
    def degrees_per_pixel(self) -> float:
        """The joint errors' and actions' pixel: one pixel of the fine camera (section 5.3.4)."""
        return self.fine_fov / self.resolution

    @property
    def fovs(self) -> tuple[float, float]:
        return self.fine_fov, self.coarse_fov


def fixation_vergence(distance: torch.Tensor, baseline: float) -> torch.Tensor:
    """s_v of eq. 5.3 (deg): the vergence at which both eyes' gazes meet the point `distance` m straight ahead."""
    return 2 * torch.rad2deg(torch.atan(baseline / (2 * distance)))


def joint_errors(
    pan_speed: torch.Tensor,
    tilt_speed: torch.Tensor,
    vergence: torch.Tensor,
    cyclovergence: torch.Tensor,
    screen_speed: torch.Tensor,
    screen_distance: torch.Tensor,
    spec: BinocularSpec,
) -> torch.Tensor:
    """[..., 4] joint errors of eqs. 5.1-5.4: e_p = a_p' - s_p' (px/iteration), e_t = a_t' - s_t' (px/iteration),
    e_v = a_v - s_v (px), e_c = a_c - s_c with s_c = 0 (deg; the screen turns with the head's gimbal). Angles and
    speeds in deg and deg/iteration; `screen_speed` [..., 2] is (s_p', s_t')."""
    px = spec.degrees_per_pixel
    s_v = fixation_vergence(screen_distance, spec.baseline)
    return torch.stack(
        (
            (pan_speed - screen_speed[..., 0]) / px,
            (tilt_speed - screen_speed[..., 1]) / px,
            (vergence - s_v) / px,
            cyclovergence,
        ),
        dim=-1,
    )


def rotation(axis: tuple[float, float, float], degrees: torch.Tensor) -> torch.Tensor:
    """[..., 3, 3] right-hand rotations by `degrees` about the unit `axis` (Rodrigues)."""
    a = torch.tensor(axis, dtype=degrees.dtype, device=degrees.device)
    cross = torch.tensor(
        [[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]],
        dtype=degrees.dtype,
        device=degrees.device,
    )
    theta = torch.deg2rad(degrees)[..., None, None]
    eye = torch.eye(3, dtype=degrees.dtype, device=degrees.device)
    return torch.cos(theta) * eye + torch.sin(theta) * cross + (1 - torch.cos(theta)) * torch.outer(a, a)


def gimbal(pan: torch.Tensor, tilt: torch.Tensor) -> torch.Tensor:
    """[..., 3, 3] R_pan R_tilt: the head's rotation, and the screen's at its angles."""
    return rotation(PAN_AXIS, pan) @ rotation(TILT_AXIS, tilt)


def eye_poses(joints: torch.Tensor, baseline: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Centres [N, 2, 3] and rotations (eye frame -> head base frame) [N, 2, 3, 3] of the left and right eyes at
    `joints` [N, 4] = (pan, tilt, vergence, cyclovergence) in deg."""
    head = gimbal(joints[:, 0], joints[:, 1])
    centres, rotations = [], []
    for eye, side in enumerate((-1.0, 1.0)):
        offset = torch.tensor([side * baseline / 2, 0.0, 0.0], dtype=joints.dtype, device=joints.device)
        centres.append(head @ offset)
        turn = rotation(VERGENCE_AXES[eye], joints[:, 2] / 2) @ rotation(CYCLOVERGENCE_AXES[eye], joints[:, 3] / 2)
        rotations.append(head @ turn)
    return torch.stack(centres, 1), torch.stack(rotations, 1)


def screen_pose(
    distance: torch.Tensor, angles: torch.Tensor, screen_angle: float
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Centre [N, 3], rotation [N, 3, 3] (columns: the screen's right, up and normal towards the head) and half
    side [N] (m) of the screen `distance` m away at `angles` [N, 2] = (s_p, s_t) deg."""
    turn = gimbal(angles[:, 0], angles[:, 1])
    centre = -distance[:, None] * turn[..., :, 2]
    return centre, turn, distance * math.tan(math.radians(screen_angle) / 2)
