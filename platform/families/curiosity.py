"""Chapter 4's prediction-based intrinsic motivation as a platform family: one run, the sweep of Fig. 4.1, its report.

A run is one learner (`learner=sac|td3`) under one reward mode (`intrinsic=maximize|minimize|target`) and seed in
the two-arms-and-cubes world (platform/families/curiosity_train.py has its loop). Its run key hashes the resolved
conf/curiosity.yaml; its metrics are per episode, in metrics.jsonl and MLflow; it checkpoints and resumes.

    python -m platform curiosity intrinsic=minimize learner=td3 seed=1 episodes=40
    python -m platform sweep=ch4_fig_4_1 [launcher.workers=2]
    python -m platform status sweep=ch4_fig_4_1
    python -m platform report sweep=ch4_fig_4_1
    python -m platform render run=runs/ch4_fig_4_1/<run key>

A sweep file (`family: curiosity`) lists `rows` (a label and the overrides of one reward mode), `learners`,
`seeds`, `overrides` for every run, `workers` (runs at once) and `findings` (platform/families/curiosity_report.py).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path
from platform.checkpoint import load_checkpoint, save_checkpoint
from platform.config import ConfigError, compose_run
from platform.families import runs
from platform.families.jobs import SweepJob, require_keys, sweep_in_workers, sweep_jobs, sweep_plan, sweep_status
from platform.sweep_kinds import Plan

import torch
from omegaconf import DictConfig

CONFIG_NAME = "curiosity"
FINAL_AGENT = "final_agent.pt"
SWEEP_KEYS = ("family", "name", "rows", "learners", "seeds")
GROUPS = {"env": "env", "intrinsic": "intrinsic", "learner": "learner"}  # config group -> the kind it builds
USAGE = """\
usage: python -m platform curiosity [GROUP=CHOICE ...] [key=value ...]: one run of Chapter 4's intrinsic motivation
  a goal-free learner in the two-arms-and-cubes world, rewarded by a forward model's prediction error
  e.g. python -m platform curiosity intrinsic=minimize learner=td3 seed=1 episodes=40
  groups: env, intrinsic, learner (python -m platform list shows their choices)
  keys: seed, episodes, checkpoint_every, threads, resume (auto|false), output_dir, tracking.uri, tracking.experiment
"""


# -- one run -----------------------------------------------------------------------------------------


def compose_job(overrides: list[str]) -> DictConfig:
    return compose_run(overrides, CONFIG_NAME)


def check(cfg: DictConfig) -> None:
    """Every top-level key and every component's keys, before anything is created: one ConfigError line each."""
    from platform.families.curiosity_train import build_run  # torch, TorchRL and MuJoCo: only to build

    runs.check_counts(cfg, {"seed": 0, "episodes": 1, "checkpoint_every": 1, "threads": 1})
    if cfg.env.name != "two_arms_cubes":
        raise ConfigError(f"env: the curiosity family runs in two_arms_cubes, got {cfg.env.name!r}")
    env, _, _ = build_run(cfg)
    env.close()


def run_job(cfg: DictConfig, extra_tags: dict[str, str] | None = None) -> dict:
    """Train one run, tracked in MLflow, from its checkpoint if a killed one left it; a finished run (same run key)
    is not rerun."""
    from platform.families.curiosity_train import build_run, run_episode  # torch, TorchRL and MuJoCo

    key, run_dir = runs.job_identity(cfg)
    if (summary := runs.finished_summary(key, run_dir)) is not None:
        return summary
    torch.set_num_threads(cfg.threads)
    env, curious, buffer = build_run(cfg)
    checkpoint, start_over, computed = runs.resumable_checkpoint(cfg, key, run_dir, curious.device)
    label = f"{cfg.learner.name}-{cfg.intrinsic.mode}" + (
        f"-{cfg.intrinsic.target_error}" if cfg.intrinsic.mode == "target" else ""
    )
    tags = {"family": "curiosity", "learner": cfg.learner.name, "mode": cfg.intrinsic.mode, "seed": str(cfg.seed)}
    tracker = runs.start_tracker(cfg, key, run_dir, f"{label}-seed{cfg.seed}", tags | (extra_tags or {}), start_over)
    with tracker:
        episode, iteration, spent = 0, 0, 0.0
        if checkpoint.exists():
            counters = load_checkpoint(checkpoint, curious, buffer, env)
            episode, iteration, spent = counters["episodes"], counters["iterations"], counters["wall_s"]
            torch.set_rng_state(counters["torch_rng"])
            tracker.truncate_history(episode - 1)
            print(f"run {key}: resumed from {checkpoint} after episode {episode}")
        started = time.perf_counter() - spent
        while episode < cfg.episodes:
            statistics, iteration = run_episode(env, curious, buffer, iteration)
            tracker.log_metrics(statistics | {"iterations": iteration}, step=episode)
            episode += 1
            if episode % cfg.checkpoint_every == 0 or episode == cfg.episodes:
                counters = {
                    "episodes": episode,
                    "iterations": iteration,
                    "wall_s": time.perf_counter() - started,
                    "torch_rng": torch.get_rng_state(),
                }
                save_checkpoint(checkpoint, curious, buffer, env, counters, computed)
        wall = time.perf_counter() - started
        torch.save(curious.state_dict(), run_dir / FINAL_AGENT)
        summary = runs.finish_run(tracker, {"wall_s": wall, "episodes": episode})
    env.close()
    print(f"run {key}: {label} seed {cfg.seed}, {episode} episodes in {wall:.0f} s")
    return summary


def main(args: list[str]) -> None:
    """`python -m platform curiosity [overrides]`: one run."""
    runs.run_command(args, USAGE, CONFIG_NAME, compose_job, check, run_job)


# -- sweeps ------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Job(SweepJob):
    row: str
    learner: str
    seed: int


def expand(sweep: dict, overrides: list[str]) -> list[Job]:
    """One run per (row, learner, seed), seed-major (a partly run sweep has every curve at fewer seeds), each
    config composed and checked before anything runs."""
    require_keys(sweep, SWEEP_KEYS)
    cells = (
        (
            [f"learner={learner}", *row["overrides"], f"seed={seed}"],
            f"sweep row {row['label']!r}, learner {learner}",
            (row["label"], learner, seed),
        )
        for seed in range(sweep["seeds"])
        for row in sweep["rows"]
        for learner in sweep["learners"]
    )
    return sweep_jobs(sweep, overrides, cells, compose_job, check, runs.job_identity, Job)


def describe(job: Job) -> str:
    return f"{job.row}, {job.learner}, seed {job.seed}"


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    """Every run not finished yet, each in its own process, under a parent MLflow run; then the report."""
    codes = sweep_in_workers(
        sweep, overrides, "curiosity", expand(sweep, overrides), describe, lambda job: {"row": job.row}
    )
    report(sweep, overrides)
    return codes


def status(sweep: dict, overrides: list[str]) -> str:
    def row(job: Job, state: str) -> str:
        return f"{job.row:<16} {job.learner:<8} {job.seed:>4} {state:<10} {job.key}"

    return sweep_status(expand(sweep, overrides), f"{'row':<16} {'learner':<8} {'seed':>4} {'state':<10} key", row)


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The sweep's runs (row x learner x seed), those finished, and their cost from the finished runs' wall times."""
    jobs = expand(sweep, overrides)
    columns = f"{'row':<16} {'learners':<12} {'runs':>5} {'finished':>8}"

    def row(label: str, mine: list[Job], done: int) -> str:
        return f"{label:<16} {', '.join(sweep['learners']):<12} {len(mine):>5} {done:>8}"

    first = jobs[0].cfg
    budget = f"{first.episodes} episodes of {first.env.num_envs} worlds x {first.env.episode_steps} control steps"
    return sweep_plan(sweep, jobs, "curiosity", columns, lambda job: job.row, row, budget)


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    from platform.families.curiosity_report import write_report  # matplotlib: only to draw

    return write_report(sweep, expand(sweep, overrides))


if __name__ == "__main__":
    runs.run_worker(run_job, *sys.argv[1:])
