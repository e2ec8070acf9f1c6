"""One training run, top to bottom: the thesis's schedule (facts file, "Training schedule").

Rounds of N parallel episodes. Every `eval_every_rounds` rounds, before that round's collection, one
noiseless episode per env is evaluated and the run checkpoints. After each collection the episodes become
replay items, and critic steps run until every item collected so far was used 8 times on average; the
actor trains in every other round. Metrics go to `metrics.jsonl` in the run directory and to MLflow.
"""
from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict
from tqdm import tqdm

from platform.build import build_agent, build_buffer, build_env
from platform.checkpoint import CHECKPOINT, load_checkpoint, save_checkpoint
from platform.tracking import RunTracker


@torch.no_grad()
def run_episodes(env, agent, explore: bool) -> tuple[TensorDict, dict[str, float]]:
    """One synchronous episode in each of the N envs; returns the steps [N, T] and episode statistics."""
    td = env.reset()
    goal = td["goal"]
    success_any = td["success"].squeeze(-1).clone()  # the thesis code counts the first observation too
    steps, movements = [], []
    observation = td["observation"]
    for _ in range(env.episode_steps // agent.n_actions):
        plan = agent.act(observation, goal, explore)
        movements.append(plan)
        for k in range(agent.n_actions):
            nxt = env.step(TensorDict(action=plan["action"][:, k], batch_size=env.batch_size))["next"]
            steps.append({"observation": observation, "action": plan["action"][:, k], "reward": nxt["reward"].squeeze(-1),
                          "next_observation": nxt["observation"], "toggles": nxt["toggles"].squeeze(-1)})
            success_any |= nxt["success"].squeeze(-1)
            observation = nxt["observation"]
    episode = TensorDict({key: torch.stack([s[key] for s in steps], dim=1) for key in steps[0]}, batch_size=[env.num_envs, len(steps)])
    episode["goal"] = goal[:, None].expand(-1, len(steps), -1)
    # Movement-level facts (the noise, the executed z), repeated over the movement's steps.
    episode["explored"] = torch.stack([m["explored"] for m in movements], 1).repeat_interleave(agent.n_actions, 1)
    episode["noise_norm"] = torch.cat([m["noise_norm"] for m in movements], 1)
    on_z = torch.stack([m["on_z"] for m in movements], 1)
    on_actions = torch.stack([m["on_actions"] for m in movements], 1)
    episode["on_z"] = on_z.repeat_interleave(agent.n_actions, 1)
    episode["z"] = torch.stack([m["z"] for m in movements], 1).repeat_interleave(agent.n_actions, 1)
    stats = {
        "success": success_any.float().mean().item(),
        "success_final": nxt["success"].float().mean().item(),
        "return": episode["reward"].sum(1).mean().item(),
        "toggles_per_episode": episode["toggles"].sum(1).mean().item(),
        # a policy whose tanh output saturates has a zero actor gradient and cannot come back (bench/results/demo_calibration)
        "saturated_actions": (episode["action"].abs() >= 0.99).float().mean().item(),
        "explore_fraction": (on_z | on_actions).float().mean().item(),
        "noise_on_z_fraction": on_z.float().mean().item(),
        "noise_on_actions_fraction": on_actions.float().mean().item(),
    }
    return episode, stats


def train(cfg: DictConfig, run_dir: Path, tracker: RunTracker, resume: bool,
          should_stop: Callable[[int, dict[str, float]], bool] | None = None) -> dict[str, float]:
    """`should_stop(episodes, evaluation)` is asked after every evaluation (a hyper-parameter search's pruner)."""
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)  # network initialisation
    env = build_env(cfg, seed=cfg.seed)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    agent.seed(cfg.seed)
    buffer = build_buffer(cfg)
    buffer.seed(cfg.seed + 3)

    rounds = math.ceil(cfg.budget.episodes / env.num_envs)
    checkpoint = run_dir / CHECKPOINT
    counters = {"round": 0, "episodes": 0, "items": 0, "updates": 0, "evaluated_round": -1}
    if resume and checkpoint.exists():
        counters = load_checkpoint(checkpoint, agent, buffer, env)
        tracker.truncate_history(counters["episodes"])
        # Where it picked up, in the log and in MLflow: a resumed run must be told apart from one restarted.
        print(f"resumed from {checkpoint} at {counters['episodes']} episodes (round {counters['round']})", flush=True)
        tracker.set_tags({"resumed_from_episodes": counters["episodes"]})
    else:  # a fresh start, or a run killed before its first checkpoint: what it logged is redone
        tracker.truncate_history(-1)

    progress = tqdm(total=rounds * env.num_envs, initial=counters["episodes"], unit="ep", disable=not cfg.progress, dynamic_ncols=True)
    evaluation, stopped_early = {}, False
    for round_index in range(counters["round"], rounds + 1):
        if round_index % cfg.budget.eval_every_rounds == 0 or round_index == rounds:
            if counters["evaluated_round"] != round_index:
                _, evaluation = run_episodes(env, agent, explore=False)
                tracker.log_metrics({f"eval/{k}": evaluation[k] for k in ("success", "success_final", "return", "toggles_per_episode", "saturated_actions")}, step=counters["episodes"])
                tracker.log_running_score(counters["episodes"])
                counters.update(round=round_index, evaluated_round=round_index)
                save_checkpoint(checkpoint, agent, buffer, env, counters)
                stopped_early = should_stop is not None and round_index < rounds and bool(should_stop(counters["episodes"], evaluation))
        if round_index == rounds or stopped_early:
            break

        started = time.perf_counter()
        episode, collection = run_episodes(env, agent, explore=True)
        collect_seconds = time.perf_counter() - started
        items = agent.make_items(episode)
        buffer.extend(items)
        counters["items"] += items.batch_size[0]

        started = time.perf_counter()
        losses: dict[str, list[float]] = {}
        for _ in range(agent.updates_due(counters["items"], counters["updates"])):
            batch = buffer.sample(agent.batch_size)
            for key, value in agent.update(batch, agent.trains_actor(round_index, counters["updates"])).items():
                losses.setdefault(key, []).append(value)
            counters["updates"] += 1
        update_seconds = time.perf_counter() - started
        n_updates = len(losses.get("critic_loss", []))

        counters["episodes"] += env.num_envs
        counters["round"] = round_index + 1
        train_metrics = {f"train/{k}": v for k, v in collection.items()}
        train_metrics.update({f"train/{k}": sum(v) / len(v) for k, v in losses.items()})
        tracker.log_metrics(train_metrics, step=counters["episodes"])
        speed = {"speed/env_steps_per_s": env.num_envs * env.episode_steps / collect_seconds,
                 "speed/updates_per_s": n_updates / update_seconds if n_updates else 0.0}
        tracker.log_metrics(speed, step=counters["episodes"])
        progress.update(env.num_envs)
        progress.set_postfix(success=f"{evaluation.get('success', float('nan')):.2f}", ret=f"{evaluation.get('return', float('nan')):.1f}",
                             env_sps=f"{speed['speed/env_steps_per_s']:.0f}", upd_s=f"{speed['speed/updates_per_s']:.1f}", refresh=False)
    progress.close()
    env.close()
    torch.save(agent.state_dict(), run_dir / "final_agent.pt")
    return {"rounds": rounds, "episodes": counters["episodes"], "updates": counters["updates"], "stopped_early": stopped_early,
            **{f"final_eval/{k}": v for k, v in evaluation.items()}}


def resolved(cfg: DictConfig) -> dict:
    return OmegaConf.to_container(cfg, resolve=True)
