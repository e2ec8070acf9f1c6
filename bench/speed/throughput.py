"""Throughput of the two halves of a run: env steps/s of the batched arm-and-buttons world and critic
(+ actor) updates/s of the thesis networks, and what the replay buffers between them cost (items stored/s,
batches sampled/s).  Run on demand, not in CI:

    .venv/bin/python bench/speed/throughput.py [--threads 2] [--out bench/results/speed.json]

A thesis run is 2500 rounds of 40 x 150 env steps plus ~187 critic steps per round (`default`), so these
two numbers give its duration: rounds * (6000 / env_steps_per_s + 187.5 / updates_per_s), plus storing its
6000 items and sampling its 187.5 batches.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402
from platform.build import build_agent  # noqa: E402
from platform.sweep import compose_run  # noqa: E402
from platform.train import run_episodes  # noqa: E402

import torch  # noqa: E402
from tensordict import TensorDict  # noqa: E402

from components.envs.arm_buttons.model import ARM_STATE_VALUES, DEFAULT_ACTUATORS, JOINTS  # noqa: E402
from components.registry import get  # noqa: E402

BUTTONS = len(DEFAULT_ACTUATORS)  # the thesis world's 4 buttons
OBSERVATION = ARM_STATE_VALUES + BUTTONS


def env_speed(num_envs: int, steps: int) -> float:
    env = get("env", "arm_buttons").factory(num_envs=num_envs, seed=0)
    env.reset()
    started = time.perf_counter()
    for _ in range(steps):
        env.step(TensorDict(action=torch.rand(num_envs, env.action_dim) * 2 - 1, batch_size=[num_envs]))
    elapsed = time.perf_counter() - started
    env.close()
    return num_envs * steps / elapsed


def composed_agent(
    n_actions: int,
    observation_dim: int = OBSERVATION,
    goal_dim: int = BUTTONS,
    action_dim: int = JOINTS,
    overrides: tuple[str, ...] = (),
):
    """The thesis's default agent (n = 1) or AS (n > 1), built from the config as a run builds it."""
    cfg = compose_run(["agent=td3", f"agent.n={n_actions}", *overrides])
    torch.manual_seed(0)
    agent = build_agent(cfg, observation_dim, goal_dim, action_dim)
    agent.seed(0)
    return agent


def update_speed(n_actions: int, updates: int, train_actor: bool) -> float:
    agent = composed_agent(n_actions)
    batch = TensorDict(
        {
            "observation": torch.randn(256, n_actions, OBSERVATION),
            "action": torch.rand(256, n_actions, JOINTS) * 2 - 1,
            "goal": torch.randint(0, 2, (256, BUTTONS)).float(),
            "target": torch.randn(256, n_actions),
        },
        [256],
    )
    for _ in range(3):
        agent.update(batch, train_actor)
    started = time.perf_counter()
    for _ in range(updates):
        agent.update(batch, train_actor)
    return updates / (time.perf_counter() - started)


def thesis_items(count: int, n_actions: int) -> TensorDict:
    """Replay items of the thesis world's shapes (arm state and switches, a command per joint, the goal)."""
    return TensorDict(
        {
            "observation": torch.randn(count, n_actions, OBSERVATION),
            "action": torch.rand(count, n_actions, JOINTS) * 2 - 1,
            "goal": torch.randint(0, 2, (count, BUTTONS)).float(),
            "target": torch.randn(count, n_actions),
        },
        [count],
    )


def buffer_speed(name: str, rounds: int) -> tuple[float, float]:
    """Items stored/s and batches of 256 sampled/s of a registered buffer over thesis rounds of `default`
    (6000 items and 188 batches each), from empty until well past its 100000 items."""
    buffer = get("buffer", name).factory()
    buffer.seed(0)
    items = thesis_items(6000, 1)
    stored = sampled = 0.0
    for _ in range(rounds):
        started = time.perf_counter()
        buffer.extend(items)
        stored += time.perf_counter() - started
        started = time.perf_counter()
        for _ in range(188):
            buffer.sample(256)
        sampled += time.perf_counter() - started
    return rounds * 6000 / stored, rounds * 188 / sampled


def collection_speed(num_envs: int, episodes: int) -> float:
    """Env steps/s of whole exploring episodes with the default agent acting (policy, noise, bookkeeping)."""
    env = get("env", "arm_buttons").factory(num_envs=num_envs, seed=0)
    agent = composed_agent(1, env.obs_dim, env.goal_dim, env.action_dim)
    run_episodes(env, agent, explore=True)
    started = time.perf_counter()
    for _ in range(episodes):
        run_episodes(env, agent, explore=True)
    elapsed = time.perf_counter() - started
    env.close()
    return num_envs * env.episode_steps * episodes / elapsed


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--env-steps", type=int, default=150)
    parser.add_argument("--updates", type=int, default=100)
    parser.add_argument("--buffer-rounds", type=int, default=25)
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "speed.json"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    result = {
        "host": platform.node(),
        "processor": platform.processor(),
        "cores": os.cpu_count(),
        "torch_threads": args.threads,
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "env_steps_per_s_40_worlds": env_speed(40, args.env_steps),
        "collection_env_steps_per_s_40_worlds": collection_speed(40, args.episodes),
        "critic_updates_per_s_n1": update_speed(1, args.updates, train_actor=False),
        "critic_and_actor_updates_per_s_n1": update_speed(1, args.updates, train_actor=True),
        "critic_updates_per_s_n5": update_speed(5, args.updates // 5, train_actor=False),
    }
    for name in ("cycling", "uniform"):
        stored, sampled = buffer_speed(name, args.buffer_rounds)
        result[f"buffer_{name}_items_stored_per_s"], result[f"buffer_{name}_batches_sampled_per_s"] = stored, sampled
    per_round = (
        6000 / result["env_steps_per_s_40_worlds"]
        + 93.75 / result["critic_updates_per_s_n1"]
        + 93.75 / result["critic_and_actor_updates_per_s_n1"]
        + 6000 / result["buffer_cycling_items_stored_per_s"]
        + 187.5 / result["buffer_cycling_batches_sampled_per_s"]
    )
    result["thesis_run_hours_default_estimate"] = 2500 * per_round / 3600
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
