"""The arm-and-buttons world as MJCF: a KUKA LBR iiwa 14-like 7-DoF arm and latching switches on the floor.

Every choice that Chapter 6 leaves open lives in `WorldSpec`, with the reason for its default.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from dm_control import mjcf  # noqa: E402

JOINTS = 7  # the arm's joints (KUKA LBR iiwa 14): one velocity command, position, speed and force each
ARM_STATE_VALUES = 3 * JOINTS  # positions, velocities and actuator forces: the observation before the switches
KINDS = ("button", "lever", "tap")
BUTTON_KINDS = ("sensor", "mechanical")
STATE_SCALES = ("original", "limits")
# The Chapter 6 code's fixed observation scales, "measured from random movements" (offsets 0):
# joint positions (rad), velocities (rad/s) and forces (N m) are divided by these per-joint values.
ORIGINAL_STATE_SCALES = {
    "position": (1.6, 1.3, 1.6, 1.3, 2.2, 1.7, 2.3),
    "velocity": (1.1, 1.2, 1.4, 1.3, 2.4, 1.7, 2.1),
    "force": (91, 94, 43, 67, 12, 8.7, 2.3),
}

DEFAULT_ACTUATORS = (
    {"kind": "button", "position": (0.65, 0.0, 0.0)},
    {"kind": "button", "position": (-0.65, 0.0, 0.0)},
    {"kind": "button", "position": (0.0, 0.65, 0.0)},
    {"kind": "button", "position": (0.0, -0.65, 0.0)},
)


@dataclasses.dataclass(frozen=True)
class WorldSpec:
    """The world's free parameters. Angles in degrees, lengths in m, masses in kg, torques in N m.

    The defaults are the Chapter 6 code's world; conf/experiment/previous_defaults.yaml lists the fields of the
    world measured before it (mechanical buttons, bent home, the iiwa datasheet's limits).
    """

    # --- physics ---
    # largest dt whose band readings (sensor buttons) and presses (mechanical) match dt/2; at 2 dt the tool is off
    # by more than half the band at the readings, and MuJoCo's 2-dt floor on constraint time constants softens
    # the caps' contacts (test_timestep_justified*)
    timestep: float = 0.01
    # --- arm (KUKA LBR iiwa 14 R820 datasheet unless noted) ---
    link_lengths: tuple = (0.36, 0.42, 0.40, 0.126)  # base->J2, J2->J4, J4->J6, J6->flange (iiwa 14)
    tool_length: float = 0.10  # short rigid end effector, so the hand rather than the flange meets the buttons
    tool_radius: float = 0.04  # a hand-sized tip
    link_radii: tuple = (0.07, 0.07, 0.065, 0.065, 0.06, 0.055, 0.045)  # capsules ~ the iiwa's collision spheres
    link_masses: tuple = (5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2)  # iiwa 14 links (MuJoCo Menagerie kuka_iiwa_14)
    # arm base height relative to the floor top: the Chapter 6 code's base bottom sits 7.9 cm below the floor,
    # which puts J2 0.28 m above it (0.0: J2 at 0.36 m)
    base_z: float = -0.079
    joint_range: tuple = (170, 120, 170, 120, 170, 120, 175)  # iiwa 14 joint limits, +- deg (as the Chapter 6 code)
    # Chapter 6 code's joint speeds, deg/s (an action of +-1 is the limit); iiwa 14 datasheet: 85 85 100 75 130 135 135
    velocity_limit: tuple = (110, 110, 128, 128, 204, 184, 184)
    # Chapter 6 code's max joint torques, N m; clamp the total actuator force (datasheet: 320 320 176 176 110 40 40)
    torque_limit: tuple = (176, 176, 100, 100, 100, 38, 38)
    # velocity gain, N m s/rad. The Chapter 6 code's joints reach the target velocity at max torque; the stiffest
    # gain without chatter is kv = (armature + least link inertia over random poses) / dt at dt 0.01: the velocity
    # error decays within one substep, and a saturated step (MuJoCo treats it explicitly) cannot overshoot.
    # Least link inertias (kg m^2): 0.07 1.40 0.024 0.82 0.010 0.033 0.001. (Mechanical world: 86 86 40 54 19 6.8
    # 6.8 = torque_limit / (2.5 velocity_limit), so a full speed reversal did not saturate.)
    kv: tuple = (87, 220, 42, 122, 21, 13, 10)
    # reflected rotor inertia of geared joints, kg m^2: it bounds the stable kv above
    armature: tuple = (0.8, 0.8, 0.4, 0.4, 0.2, 0.1, 0.1)
    # The controller holds gravity through the actuators: it counts against the torque limits and shows in the
    # sensed joint forces, so a joint can lift only what its torque limit leaves. This is how a finite-gain
    # MuJoCo velocity servo holds still like the Chapter 6 code's motors, which reach the target velocity (0:
    # hold) at up to max torque. False removes it: the servo alone then lets the arm sag at gravity torque / kv
    # (J2: ~54 N m / 220 = 0.25 rad/s), and a do-nothing arm falls onto the buttons (README, "The world").
    gravity_compensation: bool = True
    home: tuple = (0, 0, 0, 0, 0, 0, 0)  # deg; the Chapter 6 code's home: all joints at 0, the arm upright
    reset_steps: int = 3  # control steps at random velocities after homing (0.6 s, Chapter 6 code)
    # observation scales: "original" (ORIGINAL_STATE_SCALES, the Chapter 6 code) or "limits" (range half-width,
    # velocity limit, torque limit)
    state_scales: str = "original"
    # --- switches ---
    actuators: tuple = DEFAULT_ACTUATORS  # dicts: kind (button/lever/tap), position (x, y, z), optional yaw (deg)
    # "sensor" (Chapter 6 code): a static disc under a proximity band; "mechanical": a cap on a spring slide
    buttons: str = "sensor"
    # sensor buttons (Chapter 6 code's button model): a static disc z 0.001-0.011 m inside a cup (visual only),
    # and a sensing band above the disc; any arm geom overlapping the band at a control-step instant is contact
    disc_radius: float = 0.100
    disc_z: tuple = (0.001, 0.011)  # disc bottom and top above the floor
    cup_radius: float = 0.12  # the cup's outer radius at the floor
    cup_height: float = 0.020  # its rim top
    sensor_radius: float = 0.088  # outer radius of the sensing ring (its 1 mm inner radius no arm geom fits into)
    sensor_z: tuple = (0.011, 0.021)  # the sensing band's bottom and top above the floor
    debounce_steps: int = 5  # a rising edge toggles only if more than this many control steps passed since the last
    # mechanical buttons
    button_radius: float = 0.10  # a generous cap that a swinging forearm or hand easily hits
    button_height: float = 0.10  # cap top at rest: met by a hand or forearm swung down well before the floor
    button_thickness: float = 0.03  # cap plate thickness (its plinth sits just below a fully pressed cap)
    button_travel: float = 0.04  # stroke to the bottom stop: toggling needs a deliberate 2.8 cm press, not a graze
    button_mass: float = 0.2  # cap mass; light, so a strike rebounds within one control step
    button_stiffness: float = 200.0  # spring rate, N/m: 6-14 N to press, far below what the arm can push
    # spring pre-compression at the top stop (m): 6 N up against 2 N of weight, so the cap rests at the top (no sag)
    button_preload: float = 0.03
    button_damping: float = 5.0  # N s/m, 0.4 of critical: the cap is back at the top ~0.1 s after a release
    toggle_threshold: float = 0.7  # fraction of travel past which a press toggles the state
    rearm_threshold: float = 0.3  # fraction of travel above which a pressed button re-arms (hysteresis)
    lever_length: float = 0.30  # stick length above its pivot: its knob stands at hand height of a low reach
    lever_pivot_height: float = 0.08  # pivot above the floor
    lever_range: float = 40.0  # +- swing limit, deg
    # deg past centre that sets the side (ON positive, OFF negative); the band between is the hysteresis
    lever_threshold: float = 20.0
    lever_stiffness: float = 5.0  # centring spring, N m/rad: the stick stands up again when released
    lever_damping: float = 0.5  # N m s/rad: no ringing past the threshold after a release
    tap_height: float = 0.20  # handle height above the floor: clear of the floor for a hand sweeping it round
    tap_handle_length: float = 0.30  # full length of the handle bar: a long lever arm to push round
    tap_friction: float = 1.0  # N m dry friction: the tap stays where it is turned
    tap_damping: float = 0.2  # N m s/rad: stops the spin soon after the hand lets go

    def __post_init__(self):
        per_joint = (
            "link_radii",
            "link_masses",
            "joint_range",
            "velocity_limit",
            "torque_limit",
            "armature",
            "kv",
            "home",
        )
        for name in per_joint:
            if len(getattr(self, name)) != JOINTS:
                raise ValueError(f"env.{name}: needs {JOINTS} values, got {getattr(self, name)!r}")
        for item in self.actuators:
            if item.get("kind") not in KINDS:
                raise ValueError(f"env.actuators: kind must be one of {KINDS}, got {item!r}")
        if self.buttons not in BUTTON_KINDS:
            raise ValueError(f"env.buttons: must be one of {BUTTON_KINDS}, got {self.buttons!r}")
        if self.state_scales not in STATE_SCALES:
            raise ValueError(f"env.state_scales: must be one of {STATE_SCALES}, got {self.state_scales!r}")
        if not isinstance(self.debounce_steps, int) or self.debounce_steps < 0:
            raise ValueError(f"env.debounce_steps: needs an int >= 0, got {self.debounce_steps!r}")
        if not 0 < self.rearm_threshold < self.toggle_threshold < 1:
            raise ValueError("env.rearm_threshold: need 0 < rearm_threshold < toggle_threshold < 1")

    @classmethod
    def with_overrides(cls, **overrides) -> WorldSpec:
        """Build from keyword overrides (e.g. from a config); unknown keys raise ValueError naming the key."""
        names = {f.name for f in dataclasses.fields(cls)}
        for key in overrides:
            if key not in names:
                raise ValueError(f"env.{key}: not a world parameter; they are {', '.join(sorted(names))}")
        fixed = {k: tuple(v) if isinstance(v, Sequence) and not isinstance(v, str) else v for k, v in overrides.items()}
        if "actuators" in fixed:
            fixed["actuators"] = tuple({**a, "position": tuple(a["position"])} for a in fixed["actuators"])
        return cls(**fixed)


@dataclasses.dataclass(frozen=True)
class WorldLayout:
    """Indices into the compiled model that the batched physics and the env need."""

    arm_qpos: np.ndarray  # qpos address of each arm joint
    arm_dof: np.ndarray  # qvel address of each arm joint
    arm_geoms: np.ndarray  # every arm geom (links and tool): what a sensor button detects
    switch_qpos: np.ndarray  # qpos address of each switch's joint (-1: a sensor button has none)
    switch_kind: tuple  # kind of each switch: "sensor" (a sensor button), "button" (mechanical), "lever", "tap"
    sensor_geom: np.ndarray  # each switch's sensing-band geom (-1 where it is not a sensor button)
    cap_geom: np.ndarray  # geom whose colour shows each switch's state
    force_sensor: np.ndarray  # sensordata address of each arm joint's actuator force
    joint_range: np.ndarray  # rad, half-width of each joint's range
    velocity_limit: np.ndarray  # rad/s: an action of +-1 commands this velocity
    torque_limit: np.ndarray  # N m
    obs_scale: dict  # "position", "velocity", "force": per-joint divisors of the observation
    home: np.ndarray  # rad


ARM_CONTACT = dict(contype=1, conaffinity=0)  # arm links touch the scene but not each other
SCENE_CONTACT = dict(contype=0, conaffinity=1)  # floor and switches touch only the arm
NO_CONTACT = dict(contype=0, conaffinity=0)
SENSOR_GROUP = 4  # geom group of the sensing bands: not drawn by default
OFF_RGBA = (0.85, 0.1, 0.1, 1.0)
ON_RGBA = (0.1, 0.8, 0.1, 1.0)


def build_mjcf(spec: WorldSpec) -> mjcf.RootElement:
    root = mjcf.RootElement(model="arm_buttons")
    root.compiler.angle = "radian"
    root.option.timestep = spec.timestep
    root.option.integrator = "implicitfast"
    offscreen = getattr(root.visual, "global")  # `global` is a Python keyword
    offscreen.offwidth, offscreen.offheight = 1280, 960
    root.asset.add(
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        rgb1=(0.3, 0.35, 0.4),
        rgb2=(0.25, 0.3, 0.35),
        width=512,
        height=512,
    )
    root.asset.add("material", name="grid", texture="grid", texrepeat=(8, 8), reflectance=0.1)
    world = root.worldbody
    world.add("light", pos=(0, 0, 3), dir=(0, 0, -1), diffuse=(0.8, 0.8, 0.8))
    world.add("camera", name="overview", pos=(1.6, -1.6, 1.5), xyaxes=(1, 1, 0, -0.4, 0.4, 0.8))
    world.add("geom", name="floor", type="plane", size=(2, 2, 0.1), material="grid", **SCENE_CONTACT)
    _add_arm(world, root.actuator, root.sensor, spec)
    button = _add_sensor_button if spec.buttons == "sensor" else _add_button
    for i, item in enumerate(spec.actuators):
        {"button": button, "lever": _add_lever, "tap": _add_tap}[item["kind"]](world, i, item, spec)
    return root


def _add_arm(world, actuator, sensor, spec: WorldSpec) -> None:
    """Zero pose points straight up; axes z, y, z, y, z, y, z as on the iiwa."""
    base, upper, fore, flange = spec.link_lengths
    # joint offsets along the arm (iiwa 14: J1 at 0.1575, J3 0.2045 past J2, J5 0.1845 past J4, J7 0.081 past J6)
    offsets = (0.1575, base - 0.1575, 0.2045, upper - 0.2045, 0.1845, fore - 0.1845, 0.081)
    segment = offsets[1:] + (flange - 0.081,)
    world.add(
        "geom",
        name="pedestal",
        type="cylinder",
        size=(0.09, offsets[0] / 2),
        pos=(0, 0, spec.base_z + offsets[0] / 2),
        rgba=(0.3, 0.3, 0.3, 1),
        **NO_CONTACT,
    )
    parent = world
    for j in range(JOINTS):
        axis = (0, 0, 1) if j % 2 == 0 else (0, 1, 0)
        body = parent.add(
            "body",
            name=f"link{j + 1}",
            pos=(0, 0, offsets[j] + (spec.base_z if j == 0 else 0.0)),
            gravcomp=1.0 if spec.gravity_compensation else 0.0,
        )
        rng = np.radians(spec.joint_range[j])
        joint = body.add(
            "joint",
            name=f"j{j + 1}",
            type="hinge",
            axis=axis,
            range=(-rng, rng),
            limited=True,
            armature=spec.armature[j],
            actuatorfrcrange=(-spec.torque_limit[j], spec.torque_limit[j]),
            actuatorfrclimited=True,
            actuatorgravcomp=spec.gravity_compensation,
        )
        body.add(
            "geom",
            name=f"link{j + 1}",
            type="capsule",
            fromto=(0, 0, 0, 0, 0, segment[j]),
            size=(spec.link_radii[j],),
            mass=spec.link_masses[j],
            rgba=(0.9, 0.5, 0.1, 1) if j % 2 else (0.85, 0.85, 0.85, 1),
            **ARM_CONTACT,
        )
        vmax = np.radians(spec.velocity_limit[j])
        actuator.add(
            "velocity", name=f"j{j + 1}", joint=joint, kv=spec.kv[j], ctrlrange=(-vmax, vmax), ctrllimited=True
        )
        sensor.add("jointactuatorfrc", name=f"j{j + 1}_force", joint=joint)
        parent = body
    tip = segment[6] + spec.tool_length
    parent.add(
        "geom",
        name="tool",
        type="capsule",
        fromto=(0, 0, segment[6], 0, 0, tip),
        size=(spec.tool_radius,),
        mass=0.3,
        rgba=(0.2, 0.2, 0.2, 1),
        **ARM_CONTACT,
    )
    parent.add("site", name="tool_tip", pos=(0, 0, tip), size=(0.01,))


def _switch_frame(world, index: int, item: dict, name: str):
    yaw = np.radians(item.get("yaw", 0.0))
    return world.add("body", name=f"{name}{index}", pos=tuple(item["position"]), euler=(0, 0, yaw))


def _add_button(world, index: int, item: dict, spec: WorldSpec) -> None:
    """A cap on a vertical slide: top stop at q = 0, bottom stop at q = -travel, spring preloaded upwards."""
    frame = _switch_frame(world, index, item, "button")
    half = spec.button_thickness / 2
    plinth = spec.button_height - spec.button_travel - spec.button_thickness - 0.005  # just below a fully pressed cap
    frame.add(
        "geom",
        name=f"housing{index}",
        type="cylinder",
        size=(spec.button_radius + 0.02, plinth / 2),
        pos=(0, 0, plinth / 2),
        rgba=(0.2, 0.2, 0.25, 1),
        **SCENE_CONTACT,
    )
    cap = frame.add("body", name=f"cap{index}", pos=(0, 0, spec.button_height - half))
    cap.add(
        "joint",
        name=f"switch{index}",
        type="slide",
        axis=(0, 0, 1),
        range=(-spec.button_travel, 0.0),
        limited=True,
        stiffness=spec.button_stiffness,
        springref=spec.button_preload,
        damping=spec.button_damping,
    )
    cap.add(
        "geom",
        name=f"cap{index}",
        type="cylinder",
        size=(spec.button_radius, half),
        mass=spec.button_mass,
        rgba=OFF_RGBA,
        **SCENE_CONTACT,
    )


def _add_sensor_button(world, index: int, item: dict, spec: WorldSpec) -> None:
    """The Chapter 6 code's button: nothing moves. A static disc (which the arm can touch) inside a cup-shaped
    visual, and a non-colliding, invisible cylinder for the sensing band (read by physics.ProximityButtons)."""
    frame = _switch_frame(world, index, item, "button")
    bottom, top = spec.disc_z
    frame.add("geom", name=f"cup{index}", type="mesh", mesh=f"cup{index}", rgba=(0.2, 0.2, 0.25, 1), **NO_CONTACT)
    frame.add(
        "geom",
        name=f"cap{index}",
        type="cylinder",
        size=(spec.disc_radius, (top - bottom) / 2),
        pos=(0, 0, (top + bottom) / 2),
        rgba=OFF_RGBA,
        **SCENE_CONTACT,
    )
    low, high = spec.sensor_z
    frame.add(
        "geom",
        name=f"band{index}",
        type="cylinder",
        size=(spec.sensor_radius, (high - low) / 2),
        pos=(0, 0, (low + high) / 2),
        group=SENSOR_GROUP,
        rgba=(0.2, 0.6, 1.0, 0.3),
        **NO_CONTACT,
    )
    vertex, face = _cup_mesh(spec)
    world.root.asset.add("mesh", name=f"cup{index}", vertex=vertex.ravel(), face=face.ravel(), inertia="shell")


def _cup_mesh(spec: WorldSpec, sides: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """The cup's wall as a surface of revolution: from cup_radius at the floor up to a 1 cm wide rim at
    cup_height, then down inside, just outside the disc, to the floor. Visual only, so it may be non-convex."""
    rim = spec.disc_radius + 0.006
    profile = (
        (spec.cup_radius, 0.0),
        (rim + 0.005, spec.cup_height),
        (rim, spec.cup_height),
        (spec.disc_radius + 0.001, 0.0),
    )
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    vertex = np.array([(r * np.cos(a), r * np.sin(a), z) for a in angles for r, z in profile])
    rings, face = len(profile), []
    for k in range(sides):
        this, after = k * rings, ((k + 1) % sides) * rings
        for p in range(rings - 1):
            face += [(this + p, after + p, after + p + 1), (this + p, after + p + 1, this + p + 1)]
    return vertex, np.array(face)


def _add_lever(world, index: int, item: dict, spec: WorldSpec) -> None:
    """A spring-centred stick on a horizontal hinge (swings along the frame's y axis)."""
    frame = _switch_frame(world, index, item, "lever")
    h = spec.lever_pivot_height
    frame.add(
        "geom",
        name=f"housing{index}",
        type="box",
        size=(0.06, 0.12, h / 2),
        pos=(0, 0, h / 2),
        rgba=(0.2, 0.2, 0.25, 1),
        **SCENE_CONTACT,
    )
    stick = frame.add("body", name=f"stick{index}", pos=(0, 0, h))
    rng = np.radians(spec.lever_range)
    stick.add(
        "joint",
        name=f"switch{index}",
        type="hinge",
        axis=(1, 0, 0),
        range=(-rng, rng),
        limited=True,
        stiffness=spec.lever_stiffness,
        damping=spec.lever_damping,
    )
    stick.add(
        "geom",
        name=f"stick{index}",
        type="capsule",
        fromto=(0, 0, 0, 0, 0, spec.lever_length),
        size=(0.02,),
        mass=0.2,
        rgba=(0.5, 0.5, 0.5, 1),
        **SCENE_CONTACT,
    )
    stick.add(
        "geom",
        name=f"cap{index}",
        type="sphere",
        pos=(0, 0, spec.lever_length),
        size=(0.05,),
        mass=0.1,
        rgba=OFF_RGBA,
        **SCENE_CONTACT,
    )


def _add_tap(world, index: int, item: dict, spec: WorldSpec) -> None:
    """A handle bar on a vertical spindle; friction keeps it where the arm turned it."""
    frame = _switch_frame(world, index, item, "tap")
    h = spec.tap_height
    frame.add(
        "geom",
        name=f"housing{index}",
        type="cylinder",
        size=(0.03, h / 2),
        pos=(0, 0, h / 2),
        rgba=(0.2, 0.2, 0.25, 1),
        **SCENE_CONTACT,
    )
    handle = frame.add("body", name=f"handle{index}", pos=(0, 0, h))
    handle.add(
        "joint",
        name=f"switch{index}",
        type="hinge",
        axis=(0, 0, 1),
        frictionloss=spec.tap_friction,
        damping=spec.tap_damping,
    )
    half = spec.tap_handle_length / 2
    handle.add(
        "geom",
        name=f"cap{index}",
        type="capsule",
        fromto=(-half, 0, 0, half, 0, 0),
        size=(0.03,),
        mass=0.3,
        rgba=OFF_RGBA,
        **SCENE_CONTACT,
    )


def build_model(spec: WorldSpec) -> tuple[mujoco.MjModel, WorldLayout]:
    root = build_mjcf(spec)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())

    def joint(name):
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

    def geom(name):
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

    arm = [joint(f"j{j + 1}") for j in range(JOINTS)]
    sensor = spec.buttons == "sensor"
    kinds = tuple("sensor" if a["kind"] == "button" and sensor else a["kind"] for a in spec.actuators)
    switches = [-1 if kind == "sensor" else joint(f"switch{i}") for i, kind in enumerate(kinds)]
    velocity_limit = np.radians(np.asarray(spec.velocity_limit, float))
    torque_limit = np.asarray(spec.torque_limit, float)
    joint_range = np.radians(np.asarray(spec.joint_range, float))
    obs_scale = (
        {k: np.asarray(v, float) for k, v in ORIGINAL_STATE_SCALES.items()}
        if spec.state_scales == "original"
        else {"position": joint_range, "velocity": velocity_limit, "force": torque_limit}
    )
    layout = WorldLayout(
        arm_qpos=model.jnt_qposadr[arm].copy(),
        arm_dof=model.jnt_dofadr[arm].copy(),
        arm_geoms=np.array([geom(f"link{j + 1}") for j in range(JOINTS)] + [geom("tool")]),
        switch_qpos=np.array([model.jnt_qposadr[s] if s >= 0 else -1 for s in switches], dtype=int),
        switch_kind=kinds,
        sensor_geom=np.array([geom(f"band{i}") if kind == "sensor" else -1 for i, kind in enumerate(kinds)], dtype=int),
        cap_geom=np.array([geom(f"cap{i}") for i in range(len(kinds))], dtype=int),
        force_sensor=np.array(
            [
                model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"j{j + 1}_force")]
                for j in range(JOINTS)
            ]
        ),
        joint_range=joint_range,
        velocity_limit=velocity_limit,
        torque_limit=torque_limit,
        obs_scale=obs_scale,
        home=np.radians(np.asarray(spec.home, float)),
    )
    return model, layout
