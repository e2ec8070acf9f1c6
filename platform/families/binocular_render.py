"""A trained binocular run's greedy episodes as `platform.render` films them: per world, both eyes' images as a
red-cyan anaglyph (the left eye's luminance in red, the right eye's in green and blue, as Fig. 5.3 shows them), the
fine scale beside the coarse one, captioned with the iteration and the four joint errors. A world whose eyes
fixate the screen shows one grey image; a vergence or cyclovergence error shows red and cyan fringes."""

from __future__ import annotations

from platform.build import build
from platform.families.binocular_train import Agent, build_learner, greedy
from platform.frames import annotate, tile

import numpy as np
import torch
from omegaconf import DictConfig, open_dict
from tensordict import TensorDict

ZOOM = 5  # screen pixels per camera pixel: 32 px -> 160
LUMINANCE = (0.299, 0.587, 0.114)  # ITU-R BT.601 weights of R, G, B
FPS = 2.0  # iterations per second of video


def anaglyph(images: torch.Tensor) -> np.ndarray:
    """[2 eyes, 2 scales, 3, R, R] in [0, 1] -> [R * ZOOM, 2 R * ZOOM, 3] uint8: fine | coarse, red = left eye."""
    grey = torch.einsum("esc...,c->es...", images, torch.tensor(LUMINANCE, dtype=images.dtype))
    left, right = torch.cat(tuple(grey[0]), dim=-1), torch.cat(tuple(grey[1]), dim=-1)  # scales side by side
    picture = torch.stack((left, right, right), dim=-1)
    picture = picture.repeat_interleave(ZOOM, 0).repeat_interleave(ZOOM, 1)
    return (picture.clamp(0, 1) * 255).round().to(torch.uint8).numpy()


@torch.no_grad()
def film(cfg: DictConfig, agent_state: dict, episodes: int, max_steps: int | None) -> tuple[list[np.ndarray], float]:
    """One greedy episode in each of `episodes` worlds from the run's own reset distribution (its seed): the tiled
    frames, the first before any action, and the video's frames per second."""

    learner = build_learner(cfg)
    Agent(learner).load_state_dict(agent_state)
    cfg = cfg.copy()
    with open_dict(cfg):
        cfg.env.num_envs, cfg.env.device = episodes, "cpu"
        cfg.env.episode_steps = max_steps or cfg.env.episode_steps
    steps = cfg.env.episode_steps
    env = build("env", "env", cfg.env, seed=cfg.seed)
    state = env.reset()
    previous = state["images"]
    frames = []

    def shoot(step: int) -> None:
        pictures = []
        for index in range(episodes):
            e = state["joint_errors"][index].tolist()
            lines = [
                f"iteration {step}/{steps}   fine | coarse",
                f"pan {e[0]:+.1f} tilt {e[1]:+.1f} verg {e[2]:+.1f} px  cyclo {e[3]:+.1f} deg",
            ]
            pictures.append(annotate(anaglyph(state["images"][index]), lines))
        frames.append(tile(pictures))

    shoot(0)
    for step in range(1, steps + 1):
        action = greedy(learner, previous, state["images"])["action"]
        after = env.step(TensorDict(action=action, batch_size=env.batch_size))["next"]
        previous, state = state["images"], after
        shoot(step)
    env.close()
    return frames, FPS
