"""Views with one controlled joint error (section 5.3.3, Algorithms 5.1 and 5.2): the screen `distance` m straight
ahead, the eyes fixating it (vergence s_v, cyclovergence 0, pan and tilt 0 and still), then one joint's error set.

- pan, tilt: a pair of frames; between them the screen moves by -e px horizontally (pan) or vertically (tilt)
  while the eyes stay, so that e is the joint error of eq. 5.1 / 5.2, e = a' - s' (px/iteration);
- vergence: the vergence angle is s_v + e px (eq. 5.3);
- cyclovergence: the cyclovergence angle is e deg (eq. 5.4, s_c = 0).

The thesis moves the screen by +e px for pan and tilt and calls that the error; here the sign follows eqs. 5.1-5.2,
so that a positive error means the eyes turn faster than the screen, as in the online world (world.joint_errors).
"""

from __future__ import annotations

import torch

from components.envs.binocular.world import JOINT_NAMES, BinocularSpec, fixation_vergence


def controlled_views(
    renderer, spec: BinocularSpec, joint: str, errors: torch.Tensor, distance: torch.Tensor, texture: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """(previous images, images), each [N, 2 eyes, 2 scales, 3, R, R], of N views whose `joint` error is `errors`
    [N] and whose other errors are 0; screens `distance` [N] m away showing `texture` [N]. For vergence and
    cyclovergence nothing moves, so the previous images are the images."""
    if joint not in JOINT_NAMES:
        raise ValueError(f"joint: {joint!r} is not one of {', '.join(JOINT_NAMES)}")
    errors, distance = errors.double(), distance.double()
    n, px = errors.shape[0], spec.degrees_per_pixel
    joints = torch.zeros(n, len(JOINT_NAMES), dtype=torch.float64)
    joints[:, 2] = fixation_vergence(distance, spec.baseline)
    screen_angles = torch.zeros(n, 2, dtype=torch.float64)
    axis = JOINT_NAMES.index(joint)
    if joint in ("pan", "tilt"):
        previous = renderer.render(joints, distance, screen_angles, texture)
        screen_angles[:, axis] = -errors * px
        return previous, renderer.render(joints, distance, screen_angles, texture)
    joints[:, axis] += errors * px if joint == "vergence" else errors
    images = renderer.render(joints, distance, screen_angles, texture)
    return images, images


def controlled_start(env, joint: str, errors: torch.Tensor, distance: float, texture: torch.Tensor):
    """The behaviour set's starts (section 5.4.2): `env`'s N worlds set to the views of `controlled_views`, with
    `joint`'s error `errors` [N] and the others 0, screens `distance` m away showing `texture` [N], ready to step.
    For pan and tilt the eyes are still and the screen moves at -e px/iteration; both start turned by 90 % of the
    joint's range towards where the screen comes from, so that it has the room of 1.8 ranges to be tracked in
    before the joint's stop (the thesis's starts are straight ahead; its stops are not said to be reached).
    Returns (previous images, the world's output): the previous images show the screen one iteration back, so the
    magnocellular pathway sees the start's motion as it would have one iteration into a tracking episode."""
    if joint not in JOINT_NAMES:
        raise ValueError(f"joint: {joint!r} is not one of {', '.join(JOINT_NAMES)}")
    spec, n = env.spec, env.num_envs
    if errors.shape != (n,) or texture.shape != (n,):
        raise ValueError(f"controlled_start: {n} errors and textures expected, got {tuple(errors.shape)}")
    as_tensor = dict(dtype=torch.float64, device=env.device)
    errors, px = errors.to(**as_tensor), spec.degrees_per_pixel
    axis = JOINT_NAMES.index(joint)
    env.screen_distance = torch.full((n,), float(distance), **as_tensor)
    env.joints = torch.zeros(n, len(JOINT_NAMES), **as_tensor)
    env.joints[:, 2] = fixation_vergence(env.screen_distance, spec.baseline)
    env.speeds = torch.zeros(n, 2, **as_tensor)
    env.screen_speed = torch.zeros(n, 2, **as_tensor)
    env.screen_angles = torch.zeros(n, 2, **as_tensor)
    if joint in ("pan", "tilt"):
        stop = (spec.pan_range if joint == "pan" else spec.tilt_range)[1]
        env.screen_speed[:, axis] = -errors * px
        env.joints[:, axis] = 0.9 * stop * torch.sign(errors)
        env.screen_angles[:, axis] = env.joints[:, axis]
    else:
        env.joints[:, axis] += errors * px if joint == "vergence" else errors
    env.texture = texture.to(env.device).long()
    env.steps = torch.zeros(n, dtype=torch.long, device=env.device)
    previous = env.renderer.render(env.joints, env.screen_distance, env.screen_angles - env.screen_speed, env.texture)
    false = torch.zeros((n, 1), dtype=torch.bool, device=env.device)
    return previous.to(env.device), env._output(done=false, terminated=false.clone(), truncated=false.clone())
