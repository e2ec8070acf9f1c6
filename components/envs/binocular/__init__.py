"""The Chapter 5 world: two eyes on a pan-tilt head and a moving textured screen, N worlds batched in one env."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco`

import torch  # noqa: E402

from components.envs.binocular.env import BinocularEnv  # noqa: E402
from components.envs.binocular.world import BinocularSpec  # noqa: E402
from components.registry import register  # noqa: E402

__all__ = ["BinocularEnv", "BinocularSpec", "make_binocular"]


@register(
    "env",
    "binocular",
    "two eyes (fine and coarse cameras) on a pan-tilt head before a moving textured screen (section 5.4.2), batched",
)
def make_binocular(config: BinocularSpec, num_envs: int = 20, seed: int = 0, device: str = "cpu") -> BinocularEnv:
    """`config` holds the world's parameters (conf/env/binocular.yaml); 20 worlds as the thesis's pool."""
    if num_envs < 1:
        raise ValueError(f"env.num_envs: must be >= 1, got {num_envs}")
    if device not in ("cpu", "cuda") or (device == "cuda" and not torch.cuda.is_available()):
        raise ValueError(f"env.device: must be cpu or cuda (with a CUDA device torch sees), got {device!r}")
    return BinocularEnv(num_envs, seed, config, device)
