"""Videos of a saved agent's noiseless evaluation episodes: what the policy does, at a glance.

    python -m platform render run=runs/<experiment>/<run key> [episodes=4] [checkpoint=final|latest] [out=FILE]

A Chapter 5 run (platform/families/binocular.py) is filmed as its eyes see: platform/families/binocular_render.py.

Each frame tiles the worlds (one episode each, all stepped together as in an evaluation) and writes on every
tile the control step, the button toggles and whether the goal has been reached so far; in the arm-and-buttons
world a cap is green when its switch is ON and red when OFF, and the goal is drawn as a row of the same colours.
dm_control tasks are filmed with the suite's own camera 0. Rendering is headless (MUJOCO_GL=egl); the file is an
MP4 written by imageio's ffmpeg (the imageio-ffmpeg wheel ships the binary), or a GIF where that is missing.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the first MuJoCo/dm_control import

from platform.build import ConfigError, build_agent, build_env
from platform.checkpoint import CHECKPOINT
from platform.frames import annotate, tile

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf, open_dict

FINAL_AGENT = "final_agent.pt"
CHECKPOINTS = {"final": FINAL_AGENT, "latest": CHECKPOINT}  # render's `checkpoint=` choices
TILE = (320, 240)  # width, height of one world's picture
MAX_FRAMES = 160  # longer episodes are filmed every k-th control step
SPEED_UP = 2  # videos play at twice real time (arm-and-buttons: 5 control steps per second, 10 frames per second)


@dataclasses.dataclass
class Film:
    frames: list[np.ndarray]  # tiled, the first before any action
    poses: list[np.ndarray | None]  # per frame, the worlds' joint positions [episodes, nq] (None for dm_control)
    seconds_per_frame: float  # of simulated time

    @property
    def fps(self) -> float:
        return SPEED_UP / self.seconds_per_frame


def load_agent_state(run_dir: Path, checkpoint: str) -> dict:
    if checkpoint not in CHECKPOINTS:
        raise ConfigError(f"checkpoint: expected one of {', '.join(CHECKPOINTS)}, got {checkpoint!r}")
    path = run_dir / CHECKPOINTS[checkpoint]
    if not path.exists():
        hint = (
            " (the run has not finished; checkpoint=latest films its last evaluation)" if checkpoint == "final" else ""
        )
        raise ConfigError(f"checkpoint: no {path}{hint}")
    state = torch.load(path, weights_only=False, map_location="cpu")  # a GPU run films on a machine without one
    return state["agent"] if checkpoint == "latest" else state


def _world_picture(env, index: int, size: tuple[int, int]) -> np.ndarray:
    width, height = size
    if hasattr(env, "latches"):  # arm-and-buttons: its overview camera, caps coloured by switch state
        return env.render(index, width=width, height=height)
    return env.render(index, width=width, height=height, camera_id=0)  # dm_control: the suite's camera


@torch.no_grad()
def film(
    cfg: DictConfig,
    agent_state: dict,
    episodes: int = 4,
    seed: int | None = None,
    size: tuple[int, int] = TILE,
    max_steps: int | None = None,
) -> Film:
    """One noiseless episode in each of `episodes` worlds (the first `max_steps` control steps), filmed."""
    cfg = cfg.copy()
    with open_dict(cfg):
        cfg.env.num_envs = episodes
        cfg.device = "cpu"  # one greedy episode per world: nothing to gain on a GPU, and the login node has none
        if "num_threads" in cfg.env:
            cfg.env.num_threads = 1
    seed = cfg.seed if seed is None else seed
    # A video made inside a training run (tracking.video_every) must not move the run's random streams.
    with torch.random.fork_rng(devices=[]):
        numpy_state = np.random.get_state()
        try:
            env = build_env(cfg, seed=seed)
            if "learner" in cfg:  # a Chapter 4 run (platform/families/curiosity.py)
                from platform.families.curiosity_train import GreedyActor  # its learners' TorchRL modules

                agent = GreedyActor.of(cfg, env, agent_state)
            else:
                agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
                agent.load_state_dict(agent_state, generators=False)  # greedy: draws nothing
            filmed = _episode(env, agent, size, max_steps)
            env.close()
        finally:
            np.random.set_state(numpy_state)
    return filmed


def _episode(env, agent, size, max_steps) -> Film:
    td = env.reset()
    goal = td["goal"]
    arm = hasattr(env, "latches")
    steps = env.episode_steps if max_steps is None else min(max_steps, env.episode_steps)
    every = max(1, math.ceil(steps / MAX_FRAMES))
    success = td["success"].squeeze(-1).clone()
    toggles = torch.zeros(env.num_envs)
    returns = torch.zeros(env.num_envs)
    contacts = torch.zeros(env.num_envs, 2, dtype=torch.long) if "cube_contact" in td.keys() else None
    frames, poses = [], []

    def shoot(step: int) -> None:
        pictures = []
        for index in range(env.num_envs):
            if arm:
                lines = [
                    f"step {step}/{env.episode_steps}",
                    f"toggles {int(toggles[index])}   success {'yes' if success[index] else 'not yet'}",
                ]
                goal_row = goal[index].numpy() > 0.5
            elif contacts is not None:  # the Chapter 4 world: its links are coloured by contact
                cube, other_arm = contacts[index].tolist()
                lines = [f"step {step}/{env.episode_steps}", f"contact steps: cube {cube}  arm {other_arm}"]
                goal_row = None
            else:
                lines, goal_row = [f"step {step}/{env.episode_steps}", f"return {returns[index]:.1f}"], None
            pictures.append(annotate(_world_picture(env, index, size), lines, goal_row))
        frames.append(tile(pictures))
        poses.append(env.worlds.qpos.copy() if arm else None)

    shoot(0)
    observation, step = td["observation"], 0
    # tensordict with torch: only when filming
    from tensordict import TensorDict

    while step < steps:
        plan = agent.act(observation, goal, False)
        for k in range(agent.n_actions):
            if step >= steps:
                break
            nxt = env.step(TensorDict(action=plan["action"][:, k], batch_size=env.batch_size))["next"]
            step += 1
            success |= nxt["success"].squeeze(-1)
            toggles += nxt["toggles"].squeeze(-1)
            returns += nxt["reward"].squeeze(-1)
            if contacts is not None:
                contacts += torch.cat([nxt["cube_contact"], nxt["self_contact"]], dim=-1)
            observation = nxt["observation"]
            if step % every == 0 or step == steps:
                shoot(step)
    return Film(frames, poses, env.control_period * every)


def write_video(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    """An H.264 MP4 at `path`; a GIF beside it (same name, .gif) if imageio's ffmpeg is not installed."""
    # imageio and its ffmpeg only when a video is written
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        import imageio_ffmpeg  # noqa: F401  (the wheel that carries the ffmpeg binary)
    except ImportError:
        path = path.with_suffix(".gif")
        imageio.mimsave(path, frames, duration=1000 / fps, loop=0)
        return path
    with imageio.get_writer(
        path, fps=fps, codec="libx264", quality=6, macro_block_size=8, ffmpeg_log_level="error"
    ) as writer:
        for frame in frames:
            writer.append_data(frame)
    return path


def render_run(
    run_dir: Path,
    episodes: int = 4,
    checkpoint: str = "final",
    out: Path | None = None,
    size: tuple[int, int] = TILE,
    max_steps: int | None = None,
) -> Path:
    run_dir = Path(run_dir)
    if not (run_dir / "config.yaml").exists():
        raise ConfigError(f"run: {run_dir} is not a run directory (no config.yaml)")
    cfg = OmegaConf.load(run_dir / "config.yaml")
    path = Path(out) if out else run_dir / f"evaluation_{checkpoint}.mp4"
    if "aec_learner" in cfg:  # a Chapter 5 run (platform/families/binocular.py): its eyes' images as anaglyphs
        from platform.families.binocular_render import film as film_eyes  # the binocular world: Chapter 5 only

        frames, fps = film_eyes(cfg, load_agent_state(run_dir, checkpoint), episodes, max_steps)
        return write_video(frames, path, fps=fps)
    filmed = film(cfg, load_agent_state(run_dir, checkpoint), episodes, size=size, max_steps=max_steps)
    return write_video(filmed.frames, path, fps=filmed.fps)


def main(args: list[str]) -> None:
    """`render run=DIR [episodes=4] [checkpoint=final|latest] [out=FILE] [steps=N]`; prints the file written."""
    options = dict(a.partition("=")[::2] for a in args)
    unknown = sorted(set(options) - {"run", "episodes", "checkpoint", "out", "steps"})
    if unknown:
        raise ConfigError(f"{unknown[0]}: not an option of render (run=, episodes=, checkpoint=, out=, steps=)")
    if not options.get("run"):
        raise ConfigError("run: name a run directory, e.g. render run=runs/hrl-platform/<run key>")
    numbers = {}
    for key, default in (("episodes", "4"), ("steps", "0")):
        text = options.get(key, default)
        if not text.isdigit() or (key == "episodes" and int(text) == 0):
            raise ConfigError(
                f"{key}: expected a {'positive' if key == 'episodes' else 'non-negative'} int, got {text!r}"
            )
        numbers[key] = int(text)
    path = render_run(
        Path(options["run"]),
        numbers["episodes"],
        options.get("checkpoint", "final"),
        Path(options["out"]) if options.get("out") else None,
        max_steps=numbers["steps"] or None,
    )
    print(f"video: {path} ({path.stat().st_size / 1e6:.1f} MB)", file=sys.stdout)
