"""The Chapter 4 world: two 2-link arms with skin and three pushable cubes, planar, N worlds batched in one env."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

from components.envs.two_arms_cubes.env import TwoArmsCubesEnv  # noqa: E402
from components.envs.two_arms_cubes.model import ArenaSpec  # noqa: E402
from components.registry import register  # noqa: E402

__all__ = ["ArenaSpec", "TwoArmsCubesEnv", "make_two_arms_cubes"]


@register(
    "env", "two_arms_cubes", "two 2-link arms with skin and 3 pushable cubes, planar (Fig. 4.1), N worlds batched"
)
def make_two_arms_cubes(
    config: ArenaSpec, num_envs: int = 8, seed: int = 0, num_threads: int | None = None
) -> TwoArmsCubesEnv:
    """`config` holds the world's parameters (conf/env/two_arms_cubes.yaml); num_threads defaults to all cores."""
    return TwoArmsCubesEnv(num_envs, seed, config, num_threads)
