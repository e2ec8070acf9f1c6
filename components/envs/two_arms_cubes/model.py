"""The Chapter 4 world (section 4.2.2, Fig. 4.1 a) as MJCF: two 2-link arms and three pushable cubes, seen from above.

The thesis gives the world's content only (2 arms of 2 joints, skin, 3 pushable cubes, 2D, continuous, fully
deterministic); every size, mass, friction, limit and gain is a choice made here and kept in `ArenaSpec`, each with
its reason. Units: m, kg, s, rad (angles in the spec: degrees), N m.

Planar: the hinges turn about the vertical, the cubes' slides move along x and y, and no joint moves along z, so
nothing leaves the plane; gravity is off. The world is a table seen from above: the arms hover at cube height and
never touch a floor, and the floor's dry friction under a cube is `frictionloss` on the cube's two slide joints
(mu m g each: a square friction limit, close to Coulomb's circle) and its twist friction on the hinge.

Skin: MuJoCo contact sensors ("found") per arm link and per class, arm-cube (the link against any cube) and arm-arm
(the link against any body of the other arm). The class comes from the sensors' body subtrees, not from geom names.
"""

from __future__ import annotations

import dataclasses
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

ARMS = 2
LINKS = 2  # per arm
JOINTS = ARMS * LINKS  # one torque command per joint
CUBES = 3
CLASSES = ("cube", "arm")  # contact classes of a link's skin: arm-cube and arm-arm (self-contact)
GEAR_SPEC_KEYS = ("torque_limit", "damping", "armature")  # per-link values: shoulder, elbow


@dataclasses.dataclass(frozen=True)
class ArenaSpec:
    """The world's free parameters (the thesis gives none of them)."""

    # --- physics ---
    # 20 control steps per second: a full turn of a shoulder at top speed takes ~20 steps, so one step's change is
    # small enough for a forward model to predict between contacts
    control_period: float = 0.05
    # 10 substeps per control step: the fastest point (a forearm tip, at most 6.25 * (0.4 + 0.2) = 3.75 m/s with
    # both joints at top speed) moves under 1.9 cm per substep, less than the thinnest geom's half-width (the 2 cm
    # capsule radius), so no contact is stepped over
    timestep: float = 0.005
    # --- arms ---
    # shoulders 0.5 m apart and 0.4 m of reach each: the workspaces overlap by 0.3 m in the middle, so the arms can
    # touch each other (self-contact) but neither reaches the other's shoulder housing
    base_x: float = 0.25  # shoulders at (-base_x, 0) and (+base_x, 0)
    link_length: float = 0.2
    link_radius: float = 0.02  # capsules
    link_mass: float = 0.2
    base_radius: float = 0.04  # the shoulder housing, static
    # elbow +-150 deg: the forearm cannot fold back onto the upper arm or the housing (at 150 deg it is still
    # 0.1 m from the shoulder, more than housing + link radius = 0.06 m); the shoulder turns without limit, so an
    # arm can spin round (the thesis's deterministic policies "rotate both arms in the same direction")
    elbow_range: float = 150.0
    # torque motors, action +-1 = +-torque_limit. Torques (not velocity servos) keep the arms' inertia in the
    # dynamics, which the thesis names as what made fast stochastic motion hard to predict. Top speed =
    # torque_limit / damping = 6.25 rad/s at both joints; time constant (inertia / damping) ~0.29 s at the extended
    # shoulder and ~0.12 s at the elbow, i.e. a command shows its full effect only over several control steps.
    torque_limit: tuple = (0.5, 0.25)  # shoulder, elbow
    damping: tuple = (0.08, 0.04)  # N m s/rad: viscous joint friction, bounds the speed
    armature: tuple = (0.002, 0.002)  # kg m^2, reflected motor inertia: keeps the light elbow well conditioned
    # --- cubes ---
    # 6 cm cubes of 0.1 kg: an extended arm at full torque pushes with 0.5 / 0.4 = 1.25 N against 0.49 N of floor
    # friction, so a cube moves when pushed and stops within a few control steps when let go
    cube_size: float = 0.06  # edge
    cube_mass: float = 0.1
    floor_friction: float = 0.5  # mu of the floor under a cube (frictionloss mu m g on each slide joint)
    contact_friction: float = 0.5  # sliding friction of arm-cube, cube-cube and cube-wall contacts
    # --- arena ---
    # walls outside the arms' reach (0.65 + 0.02 m in x, 0.42 m in y): the arms never touch them, only cubes do
    arena_half: tuple = (0.72, 0.47)  # inner half-extent in x and y
    # --- episodes ---
    episode_steps: int = 200  # 10 s: at top speed an arm sweeps its whole workspace ~10 times per episode
    # at reset cubes are drawn within this distance of a shoulder (both arms' workspaces, 0.4 m, less a margin)
    # and 5 cm from the walls, so every cube starts where at least one arm can push it
    cube_reach: float = 0.38

    def __post_init__(self):
        for key in (*GEAR_SPEC_KEYS, "arena_half"):  # YAML gives lists
            object.__setattr__(self, key, tuple(getattr(self, key)))
        for key in GEAR_SPEC_KEYS:
            if len(getattr(self, key)) != LINKS:
                raise ValueError(f"env.{key}: needs {LINKS} values (shoulder, elbow), got {getattr(self, key)!r}")
            if any(value < 0 for value in getattr(self, key)):
                raise ValueError(f"env.{key}: must be >= 0, got {getattr(self, key)!r}")
        substeps = self.control_period / self.timestep
        if self.timestep <= 0 or abs(substeps - round(substeps)) > 1e-9:
            raise ValueError(f"env.timestep: must divide control_period {self.control_period}, got {self.timestep}")
        if not 0 < self.elbow_range < 180:
            raise ValueError(f"env.elbow_range: must be in (0, 180) deg, got {self.elbow_range}")
        if self.episode_steps < 1:
            raise ValueError(f"env.episode_steps: must be >= 1, got {self.episode_steps}")
        for key in ("link_length", "link_radius", "link_mass", "cube_size", "cube_mass", "cube_reach"):
            if not getattr(self, key) > 0:
                raise ValueError(f"env.{key}: must be > 0, got {getattr(self, key)}")

    @property
    def substeps(self) -> int:
        return round(self.control_period / self.timestep)

    @property
    def top_speed(self) -> np.ndarray:
        """rad/s per joint (shoulder, elbow of arm 0, then of arm 1): the velocities' observation scale."""
        return np.tile(np.array(self.torque_limit) / np.array(self.damping), ARMS)


@dataclasses.dataclass(frozen=True)
class ArenaLayout:
    """Indices into the compiled model that the env needs."""

    arm_qpos: np.ndarray  # [JOINTS] qpos address of each arm joint: arm 0 shoulder, elbow, arm 1 shoulder, elbow
    arm_dof: np.ndarray  # [JOINTS] qvel address of the same joints
    cube_qpos: np.ndarray  # [CUBES, 3] qpos addresses of each cube's x, y, yaw
    cube_dof: np.ndarray  # [CUBES, 3] qvel addresses of the same
    skin: np.ndarray  # [ARMS * LINKS, len(CLASSES)] sensordata address of each link's contact count per class
    link_geoms: np.ndarray  # [ARMS * LINKS] geom id of each link's capsule


WALL_THICKNESS = 0.05
HEIGHT = 0.03  # z of the plane the arms and cube centres move in (half a cube above the drawn floor)


def link_name(arm: int, link: int) -> str:
    return f"arm{arm}_link{link}"


def _arm_xml(arm: int, spec: ArenaSpec) -> str:
    side = -1 if arm == 0 else 1
    length, radius = spec.link_length, spec.link_radius
    elbow = np.radians(spec.elbow_range)
    # arm 0 points right (+x) at zero angles, arm 1 left (-x): both face the middle of the arena
    yaw = 0.0 if arm == 0 else np.pi
    rgba = ("0.75 0.75 0.7 1", "0.55 0.55 0.5 1")[arm]  # greys: red and blue mark the links' contacts in videos
    links = ""
    for link in reversed(range(LINKS)):
        joint_range = "" if link == 0 else f'limited="true" range="{-elbow} {elbow}"'
        pos = "0 0 0" if link == 0 else f"{length} 0 0"
        links = (
            f'<body name="{link_name(arm, link)}" pos="{pos}">'
            f'<joint name="arm{arm}_joint{link}" type="hinge" axis="0 0 1" {joint_range}'
            f' damping="{spec.damping[link]}" armature="{spec.armature[link]}"/>'
            f'<geom name="{link_name(arm, link)}" type="capsule" fromto="0 0 0 {length} 0 0" size="{radius}"'
            f' mass="{spec.link_mass}" rgba="{rgba}"/>'
            f"{links}</body>"
        )
    return (
        f'<body name="arm{arm}" pos="{side * spec.base_x} 0 {HEIGHT}" euler="0 0 {yaw}">'
        f'<geom name="arm{arm}_base" type="cylinder" size="{spec.base_radius} {HEIGHT}" rgba="0.3 0.3 0.3 1"/>'
        f"{links}</body>"
    )


def _cube_xml(index: int, spec: ArenaSpec) -> str:
    half = spec.cube_size / 2
    slide_friction = spec.floor_friction * spec.cube_mass * 9.81  # mu m g, N
    # twist: mu m g times the mean distance of a square's points from its centre (0.383 edge), N m
    twist_friction = slide_friction * 0.383 * spec.cube_size
    slides = "".join(
        f'<joint name="cube{index}_{axis}" type="slide" axis="{vector}" frictionloss="{slide_friction}"/>'
        for axis, vector in (("x", "1 0 0"), ("y", "0 1 0"))
    )
    return (
        f'<body name="cube{index}" pos="0 0 0">{slides}'
        f'<joint name="cube{index}_yaw" type="hinge" axis="0 0 1" frictionloss="{twist_friction}"/>'
        f'<geom name="cube{index}" type="box" size="{half} {half} {half}" mass="{spec.cube_mass}"'
        f' rgba="0.8 0.6 0.3 1"/></body>'
    )


def _walls_xml(spec: ArenaSpec) -> str:
    hx, hy = spec.arena_half
    t = WALL_THICKNESS / 2
    walls = (
        (hx + t, 0, t, hy + 2 * t),
        (-hx - t, 0, t, hy + 2 * t),
        (0, hy + t, hx + 2 * t, t),
        (0, -hy - t, hx + 2 * t, t),
    )
    return "".join(
        f'<geom name="wall{i}" type="box" pos="{x} {y} {HEIGHT}" size="{sx} {sy} {HEIGHT}" rgba="0.5 0.5 0.5 1"/>'
        for i, (x, y, sx, sy) in enumerate(walls)
    )


def _sensors_xml() -> str:
    sensors = []
    for arm in range(ARMS):
        for link in range(LINKS):
            body = link_name(arm, link)
            # the cubes hang under one static body, the other arm under its base: one subtree each
            sensors.append(f'<contact name="{body}_cube" body1="{body}" subtree2="cubes" data="found"/>')
            sensors.append(f'<contact name="{body}_arm" body1="{body}" subtree2="arm{1 - arm}" data="found"/>')
    return "".join(sensors)


def build_xml(spec: ArenaSpec) -> str:
    hx, hy = spec.arena_half
    actuators = "".join(
        f'<motor name="arm{arm}_motor{link}" joint="arm{arm}_joint{link}" gear="{spec.torque_limit[link]}"'
        ' ctrllimited="true" ctrlrange="-1 1"/>'
        for arm in range(ARMS)
        for link in range(LINKS)
    )
    cubes = "".join(_cube_xml(i, spec) for i in range(CUBES))
    # the upper arm starts inside its housing; MuJoCo filters parent-child contacts only below moving parents
    excludes = "".join(f'<exclude body1="arm{arm}" body2="{link_name(arm, 0)}"/>' for arm in range(ARMS))
    return f"""<mujoco model="two_arms_cubes">
  <compiler angle="radian"/>
  <option timestep="{spec.timestep}" gravity="0 0 0" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <default><geom friction="{spec.contact_friction} 0.005 0.0001" condim="3"/></default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <camera name="top" pos="0 0 1.4" xyaxes="1 0 0 0 1 0"/>
    <geom name="floor" type="plane" size="{hx + 0.1} {hy + 0.1} 0.01" rgba="0.9 0.9 0.85 1"
          contype="0" conaffinity="0"/>
    {_walls_xml(spec)}
    {_arm_xml(0, spec)}
    {_arm_xml(1, spec)}
    <body name="cubes" pos="0 0 {HEIGHT}">{cubes}</body>
  </worldbody>
  <contact>{excludes}</contact>
  <actuator>{actuators}</actuator>
  <sensor>{_sensors_xml()}</sensor>
</mujoco>"""


def build_model(spec: ArenaSpec) -> tuple[mujoco.MjModel, ArenaLayout]:
    model = mujoco.MjModel.from_xml_string(build_xml(spec))

    def joint(name: str) -> mujoco.MjJoint:
        return model.joint(name)

    arm_joints = [joint(f"arm{arm}_joint{link}") for arm in range(ARMS) for link in range(LINKS)]
    cube_joints = [[joint(f"cube{i}_{axis}") for axis in ("x", "y", "yaw")] for i in range(CUBES)]
    skin = [
        [model.sensor(f"{link_name(arm, link)}_{kind}").adr[0] for kind in CLASSES]
        for arm in range(ARMS)
        for link in range(LINKS)
    ]
    layout = ArenaLayout(
        arm_qpos=np.array([j.qposadr[0] for j in arm_joints]),
        arm_dof=np.array([j.dofadr[0] for j in arm_joints]),
        cube_qpos=np.array([[j.qposadr[0] for j in row] for row in cube_joints]),
        cube_dof=np.array([[j.dofadr[0] for j in row] for row in cube_joints]),
        skin=np.array(skin),
        link_geoms=np.array([model.geom(link_name(arm, link)).id for arm in range(ARMS) for link in range(LINKS)]),
    )
    return model, layout
