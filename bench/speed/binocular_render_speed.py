"""Rendering speed of the Chapter 5 binocular world: frames/s of the homography renderer (torch grid_sample,
batched; the training default) and of MuJoCo's offscreen cameras (the reference), for the thesis's pool of 20
worlds x 2 eyes x 2 scales (80 frames of 32 x 32 RGB per render), and env steps/s of the whole world with each.
Run on demand, not in CI:

    .venv/bin/python bench/speed/binocular_render_speed.py [--renders 50] [--episodes 5] [--out FILE]

FILE defaults to bench/results/binocular_render_speed.json. Poses are drawn over the ranges an episode reaches.
The load average is recorded beside the numbers: the machine is shared, and a loaded one gives lower numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first `import mujoco` (torchrl's)
ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402

import mujoco  # noqa: E402
import torch  # noqa: E402
from OpenGL import GL  # noqa: E402  (PyOpenGL, a MuJoCo dependency: which OpenGL renders)

from components.envs.binocular import BinocularEnv, BinocularSpec  # noqa: E402
from components.envs.binocular.homography import HomographyRenderer  # noqa: E402
from components.envs.binocular.mujoco_eyes import MujocoRenderer  # noqa: E402
from components.envs.binocular.textures import texture_bank  # noqa: E402

WORLDS = 20  # section 5.4.2's pool
FRAMES_PER_WORLD = 4  # 2 eyes x 2 scales


def poses(n: int, seed: int = 0):
    g = torch.Generator().manual_seed(seed)

    def uniform(low, high, *shape):
        return low + (high - low) * torch.rand(*shape, generator=g, dtype=torch.float64)

    joints = torch.stack((uniform(-8, 8, n), uniform(-8, 8, n), uniform(0, 12, n), uniform(-10, 10, n)), 1)
    return joints, uniform(0.5, 5.0, n), uniform(-8, 8, n, 2), torch.randint(28, (n,), generator=g)


def gl_renderer() -> str:
    """The OpenGL implementation MuJoCo renders with (a GPU's driver, or Mesa's llvmpipe on the CPU)."""
    context = mujoco.GLContext(8, 8)
    context.make_current()
    name = f"{GL.glGetString(GL.GL_VENDOR).decode()} {GL.glGetString(GL.GL_RENDERER).decode()}"
    context.free()
    return name


def frames_per_s(renderer, renders: int) -> float:
    scene = poses(WORLDS)
    for _ in range(3):
        renderer.render(*scene)
    started = time.perf_counter()
    for _ in range(renders):
        renderer.render(*scene)
    return WORLDS * FRAMES_PER_WORLD * renders / (time.perf_counter() - started)


def env_steps_per_s(renderer: str, episodes: int) -> float:
    """Env steps/s (worlds x iterations) of random actions over whole episodes, rendering with `renderer`."""
    env = BinocularEnv(WORLDS, seed=0, spec=BinocularSpec(renderer=renderer))
    steps = 0
    started = time.perf_counter()
    for _ in range(episodes):
        td = env.reset()
        for _ in range(env.spec.episode_steps):
            td = env.rand_step(td)["next"]
            steps += WORLDS
    elapsed = time.perf_counter() - started
    env.close()
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--renders", type=int, default=50, help="renders of the 80 frames per renderer")
    parser.add_argument("--episodes", type=int, default=5, help="episodes of 20 worlds per env measurement")
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "binocular_render_speed.json"))
    args = parser.parse_args()
    spec, bank = BinocularSpec(), texture_bank(256, 16)
    result = {
        "host": platform.node(),
        "cores": os.cpu_count(),
        "load_average_before": os.getloadavg(),
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "mujoco_gl": os.environ["MUJOCO_GL"],
        "gl_renderer": gl_renderer(),
        "frames_per_render": f"{WORLDS} worlds x 2 eyes x 2 scales = {WORLDS * FRAMES_PER_WORLD}, 32 x 32 RGB",
        "frames_per_s": {},
    }
    for threads in (1, 2):
        torch.set_num_threads(threads)
        result["frames_per_s"][f"homography_cpu_{threads}_threads"] = frames_per_s(
            HomographyRenderer(spec, bank), args.renders
        )
    torch.set_num_threads(1)
    mujoco_renderer = MujocoRenderer(spec, bank)
    result["frames_per_s"]["mujoco_offscreen"] = frames_per_s(mujoco_renderer, max(1, args.renders // 5))
    mujoco_renderer.close()
    result["env_steps_per_s_1_thread"] = {
        renderer: env_steps_per_s(renderer, args.episodes) for renderer in ("homography", "mujoco")
    }
    result["load_average_after"] = os.getloadavg()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
