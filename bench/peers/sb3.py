"""The one wrapper of Stable-Baselines3's TD3 for the peer comparisons: a platform world as a gymnasium.Env,
SB3's TD3 with its defaults (2.9.2), its noiseless evaluation with the platform's statistics, and a resumable
training run that writes its curve (`<folder>/seed<k>.json`) at every evaluation."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from components.envs.dmc import DMCBatchEnv  # noqa: E402

FINAL_FRACTION = 0.1  # a run's final score: its mean evaluation return over this last share of its episodes
# SB3 2.9.2's TD3 defaults, and the exploration noise its documentation's examples use.
LEARNING_STARTS = 100
BUFFER_SIZE = 1_000_000
ACTION_NOISE_STD = 0.1


class PlatformWorld(gym.Env):
    """One world of a platform env (num_envs=1: DMCBatchEnv, or the arm-and-buttons env) as a gymnasium.Env.

    Actions in [-1, 1] (the platform's convention; the env rescales them to its actuators); the observation is
    the platform agents' input, observation then goal (dm_control has no goal); episodes are truncated, never
    terminated, after the env's `episode_steps`, so SB3 bootstraps through the time limit as the platform does.
    `info` carries the step's `success` and `toggles`."""

    metadata = {"render_modes": []}

    def __init__(self, env):
        if env.num_envs != 1:
            raise ValueError(f"PlatformWorld wraps one world, got num_envs={env.num_envs}")
        self.world = env
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (env.obs_dim + env.goal_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (env.action_dim,), np.float32)
        self.episode_steps = env.episode_steps

    def _observation(self, td) -> np.ndarray:
        return torch.cat([td["observation"][0], td["goal"][0]]).numpy()

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            self.world.set_seed(seed)
        self._td = self.world.reset()
        self._goal = self._td["goal"]
        return self._observation(self._td), {"success": bool(self._td["success"][0, 0])}

    def step(self, action):
        self._td["action"] = torch.as_tensor(np.asarray(action, dtype=np.float32)).reshape(1, -1)
        out = self.world.step(self._td)["next"]
        out["goal"] = self._goal  # the goal is fixed for the episode (the env reports it at reset)
        self._td = out
        info = {"success": bool(out["success"][0, 0]), "toggles": float(out["toggles"][0, 0])}
        return self._observation(out), float(out["reward"][0, 0]), False, bool(out["truncated"][0, 0]), info

    def close(self):
        self.world.close()


def dmc_world(task: str, seed: int, action_repeat: int) -> PlatformWorld:
    return PlatformWorld(DMCBatchEnv(task, num_envs=1, seed=seed, action_repeat=action_repeat))


def seeds_from(text: str) -> list[int]:
    """'0-7' -> [0..7]; '3' -> [3]."""
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def final_score(curve: list[dict], episodes: int) -> float:
    """Mean evaluation return over the last FINAL_FRACTION of the run's episodes (at least the last evaluation)."""
    tail = [point["return"] for point in curve if point["episodes"] >= episodes * (1 - FINAL_FRACTION)]
    return float(np.mean(tail or [curve[-1]["return"]]))


def write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    tmp.replace(path)


@torch.no_grad()
def evaluate(model, world: PlatformWorld, episodes: int = 1) -> dict:
    """Noiseless episodes of SB3's actor, with the platform's evaluation statistics: return, success (at any
    observation, as the platform counts it), and the two saturation measures: the share of actor outputs whose
    float32 tanh is exactly +-1 (a dead gradient; SB3's actor ends in nn.Tanh) and of |action| >= 0.99."""
    returns, successes, dead, saturated = [], [], [], []
    for _ in range(episodes):
        observation, info = world.reset()
        total, success, done = 0.0, info["success"], False
        while not done:
            features = model.actor.extract_features(torch.as_tensor(observation)[None], model.actor.features_extractor)
            pre_tanh = model.actor.mu[:-1](features)
            action = torch.tanh(pre_tanh)[0].numpy()
            dead.append(float((action.astype(np.float32) == 1.0).mean() + (action.astype(np.float32) == -1.0).mean()))
            saturated.append(float((np.abs(action) >= 0.99).mean()))
            observation, reward, terminated, truncated, info = world.step(action)
            total += reward
            success |= info["success"]
            done = terminated or truncated
        returns.append(total)
        successes.append(float(success))
    return {
        "return": float(np.mean(returns)),
        "success": float(np.mean(successes)),
        "dead_tanh_fraction": float(np.mean(dead)),
        "saturated_actions": float(np.mean(saturated)),
    }


def sb3_model(world: PlatformWorld, seed: int, **overrides):
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise

    dim = world.action_space.shape[0]
    settings = dict(
        learning_starts=LEARNING_STARTS,
        buffer_size=BUFFER_SIZE,
        action_noise=NormalActionNoise(np.zeros(dim), ACTION_NOISE_STD * np.ones(dim)),
    )
    settings.update(overrides)
    return TD3("MlpPolicy", world, seed=seed, device="cpu", verbose=0, **settings)


def run_sb3(
    world: PlatformWorld,
    eval_world: PlatformWorld,
    seed: int,
    episodes: int,
    eval_every: int,
    path: Path,
    eval_episodes: int = 1,
    model_overrides: dict | None = None,
    record: dict | None = None,
    updates_due: Callable[[int, int], int] | None = None,
) -> dict:
    """Train SB3's TD3 for `episodes` episodes on `world`, with `eval_episodes` noiseless evaluation episodes
    (on `eval_world`, seeded apart) before training and every `eval_every` episodes; the curve is rewritten to
    `path` at every evaluation. `updates_due(env steps, updates done)`, if given, sets the gradient steps after
    each rollout (instead of a fixed `gradient_steps`)."""
    from stable_baselines3.common.callbacks import BaseCallback

    model = sb3_model(world, seed, **(model_overrides or {}))
    started = time.perf_counter()
    result = {
        "side": "sb3",
        "seed": seed,
        "episodes": episodes,
        "eval_every": eval_every,
        "episode_steps": world.episode_steps,
        "settings": {
            "learning_starts": model.learning_starts,
            "batch_size": model.batch_size,
            "gamma": model.gamma,
            "tau": model.tau,
            "learning_rate": model.learning_rate,
            "policy_delay": model.policy_delay,
            "target_policy_noise": model.target_policy_noise,
            "target_noise_clip": model.target_noise_clip,
            "train_freq": str(model.train_freq),
            "gradient_steps": model.gradient_steps,
            "net_arch": model.policy_kwargs.get("net_arch", "default [400, 300]"),
            "action_noise_std": ACTION_NOISE_STD,
            "buffer_size": model.buffer_size,
        },
        **(record or {}),
        "curve": [],
        "finished": False,
    }

    def log_evaluation(episodes_done: int) -> None:
        recent = [info["r"] for info in list(model.ep_info_buffer or [])[-eval_every:]] if episodes_done else []
        result["curve"].append(
            {
                "episodes": episodes_done,
                **evaluate(model, eval_world, eval_episodes),
                "train_return": float(np.mean(recent)) if recent else None,  # the last eval_every episodes, with noise
                "updates": int(model._n_updates),
                "env_steps": int(model.num_timesteps),
                "wall_s": round(time.perf_counter() - started, 1),
            }
        )
        write_json(path, result)

    class Evaluations(BaseCallback):
        """Counts finished episodes; evaluates at the start of the next rollout, i.e. after the updates that SB3
        makes once a rollout is collected (as the platform evaluates after a round's updates)."""

        def __init__(self):
            super().__init__()
            self.episodes, self.due = 0, False

        def _on_step(self) -> bool:
            if self.locals["dones"][0]:
                self.episodes += 1
                self.due = self.episodes % eval_every == 0
            return True

        def _on_rollout_start(self) -> None:
            if self.due:
                log_evaluation(self.episodes)
                self.due = False

        def _on_rollout_end(self) -> None:  # SB3 trains right after this, on `gradient_steps`
            if updates_due is not None:
                model.gradient_steps = updates_due(model.num_timesteps, model._n_updates)

    callback = Evaluations()
    log_evaluation(0)
    model.learn(total_timesteps=episodes * world.episode_steps, callback=callback)
    if callback.due:  # the last rollout's evaluation, after its updates
        log_evaluation(callback.episodes)
    result.update(
        finished=True,
        wall_s=round(time.perf_counter() - started, 1),
        updates=int(model._n_updates),
        env_steps=int(model.num_timesteps),
        final_return=final_score(result["curve"], episodes),
    )
    write_json(path, result)
    world.close()
    eval_world.close()
    return result
