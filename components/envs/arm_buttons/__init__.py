"""The Chapter 6 world: a 7-DoF arm and latching switches, N worlds batched in one TorchRL env."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

from components.envs.arm_buttons.env import ArmButtonsEnv  # noqa: E402
from components.envs.arm_buttons.model import WorldSpec  # noqa: E402
from components.registry import register  # noqa: E402

__all__ = ["ArmButtonsEnv", "WorldSpec", "make_arm_buttons"]


@register("env", "arm_buttons", "7-DoF arm with latching push buttons (Chapter 6 world), N worlds batched")
def make_arm_buttons(
    num_envs: int = 40, seed: int = 0, num_threads: int | None = None, **world_overrides
) -> ArmButtonsEnv:
    """`world_overrides` are WorldSpec fields; unknown names raise ValueError. num_threads defaults to all cores."""
    return ArmButtonsEnv(num_envs, seed, WorldSpec.with_overrides(**world_overrides), num_threads)
