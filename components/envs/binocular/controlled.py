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
