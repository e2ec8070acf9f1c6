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
import json
import sys
import time
from pathlib import Path
from platform import tracking
from platform.checkpoint import CHECKPOINT, check_resumable, computation, load_checkpoint, save_checkpoint
from platform.config import ConfigError, compose_run, config_errors, no_store, store_exists, tracking_uri
from platform.families.jobs import (
    check_counts,
    finished_runs,
    job_identity,
    require_keys,
    run_in_worker,
    run_sweep_jobs,
    split_workers,
    sweep_plan,
)
from platform.sweep_kinds import Plan

import torch
from omegaconf import DictConfig, OmegaConf

CONFIG_NAME = "curiosity"
FINISHED, FINAL_AGENT = "finished.json", "final_agent.pt"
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

    check_counts(cfg, {"seed": 0, "episodes": 1, "checkpoint_every": 1, "threads": 1})
    if cfg.env.name != "two_arms_cubes":
        raise ConfigError(f"env: the curiosity family runs in two_arms_cubes, got {cfg.env.name!r}")
    env, _, _ = build_run(cfg)
    env.close()


def run_job(cfg: DictConfig, extra_tags: dict[str, str] | None = None) -> dict:
    """Train one run, tracked in MLflow, from its checkpoint if a killed one left it; a finished run (same run key)
    is not rerun."""
    from platform.families.curiosity_train import build_run, run_episode  # torch, TorchRL and MuJoCo

    key, run_dir = job_identity(cfg)
    if (run_dir / FINISHED).exists():
        print(f"run {key} already finished ({run_dir})")
        return json.loads((run_dir / FINISHED).read_text())
    torch.set_num_threads(cfg.threads)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    env, curious, buffer = build_run(cfg)
    checkpoint = run_dir / CHECKPOINT
    start_over = str(cfg.resume).lower() == "false"
    if start_over:
        checkpoint.unlink(missing_ok=True)
    computed = computation(cfg)  # a resume under other thread counts would not give this run's numbers
    check_resumable(checkpoint, key, curious.device, computed)
    label = f"{cfg.learner.name}-{cfg.intrinsic.mode}" + (
        f"-{cfg.intrinsic.target_error}" if cfg.intrinsic.mode == "target" else ""
    )
    tracker = tracking.RunTracker(
        tracking_uri=tracking_uri(cfg),
        experiment=cfg.tracking.experiment,
        run_dir=run_dir,
        run_key=key,
        run_name=f"{label}-seed{cfg.seed}",
        tags={"family": "curiosity", "learner": cfg.learner.name, "mode": cfg.intrinsic.mode, "seed": str(cfg.seed)}
        | (extra_tags or {}),
        params=tracking.flatten_config(resolved),
    )
    if start_over and tracker.metrics_path.exists():
        tracker.truncate_history(-1)  # the earlier attempt's episodes are not this run's
    tracker.start(resume=not start_over)  # the MLflow run a killed run left, or a new one
    with tracker:
        (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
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
        summary = {"run_key": key, "mlflow_run_id": tracker.run_id, "wall_s": wall, "episodes": episode}
        tracker.set_tags({"wall_s": f"{wall:.1f}"})
        (run_dir / FINISHED).write_text(json.dumps(summary, indent=1))
        tracker.log_artifact(run_dir / FINISHED)
    env.close()
    print(f"run {key}: {label} seed {cfg.seed}, {episode} episodes in {wall:.0f} s")
    return summary


def main(args: list[str]) -> None:
    """`python -m platform curiosity [overrides]`: one run."""
    if any(arg in ("--help", "-h", "help") for arg in args):
        print(USAGE, end="")
        return
    with config_errors(args, CONFIG_NAME):  # a bad key, or a checkpoint that cannot resume: one line
        cfg = compose_job(args)
        check(cfg)
        run_job(cfg)


# -- sweeps ------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Job:
    key: str
    row: str
    learner: str
    seed: int
    cfg: DictConfig
    run_dir: Path


def expand(sweep: dict, overrides: list[str]) -> list[Job]:
    """One run per (row, learner, seed), seed-major (a partly run sweep has every curve at fewer seeds), each
    config composed and checked before anything runs."""
    _, overrides = split_workers(sweep, overrides)
    require_keys(sweep, SWEEP_KEYS)
    jobs = []
    for seed in range(sweep["seeds"]):
        for row in sweep["rows"]:
            for learner in sweep["learners"]:
                cfg = compose_job(
                    [
                        f"learner={learner}",
                        *row["overrides"],
                        f"seed={seed}",
                        *sweep.get("overrides", []),
                        *overrides,
                        f"tracking.experiment={sweep['name']}",
                    ]
                )
                try:
                    check(cfg)
                except ConfigError as error:
                    raise ConfigError(f"{error} (sweep row {row['label']!r}, learner {learner})") from None
                key, run_dir = job_identity(cfg)
                jobs.append(Job(key, row["label"], learner, seed, cfg, run_dir))
    return jobs


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    """Every run not finished yet, `workers` at once (each in its own process) under a parent MLflow run; then
    the report."""
    jobs = expand(sweep, overrides)
    workers, _ = split_workers(sweep, overrides)

    def run(job: Job, tags: dict[str, str]) -> int:
        code = run_in_worker("platform.families.curiosity", job.cfg, job.run_dir, {"row": job.row} | tags)
        if code:
            print(f"run {job.key}: log in {job.run_dir / 'launch.log'}", file=sys.stderr)
        return code

    codes = run_sweep_jobs(
        sweep, jobs, "curiosity", overrides, run, lambda job: f"{job.row}, {job.learner}, seed {job.seed}", workers
    )
    report(sweep, overrides)
    return codes


def status(sweep: dict, overrides: list[str]) -> str:
    jobs = expand(sweep, overrides)
    finished = finished_runs(jobs)
    lines = [f"{'row':<16} {'learner':<8} {'seed':>4} {'state':<10} key"]
    for job in jobs:
        state = "finished" if job.key in finished else "started" if (job.run_dir / CHECKPOINT).exists() else "missing"
        lines.append(f"{job.row:<16} {job.learner:<8} {job.seed:>4} {state:<10} {job.key}")
    lines.append(f"{sum(job.key not in finished for job in jobs)} of {len(jobs)} runs left")
    if not store_exists(tracking_uri(jobs[0].cfg)):
        lines.append(f"{no_store(tracking_uri(jobs[0].cfg))}: nothing has run here")
    return "\n".join(lines)


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The sweep's runs (row x learner x seed), those finished, and their cost from the finished runs' wall times."""
    jobs = expand(sweep, overrides)
    finished = finished_runs(jobs)
    cells = [f"{'row':<16} {'learners':<12} {'runs':>5} {'finished':>8}"]
    for row in sweep["rows"]:
        mine = [job for job in jobs if job.row == row["label"]]
        done = sum(job.key in finished for job in mine)
        cells.append(f"{row['label']:<16} {', '.join(sweep['learners']):<12} {len(mine):>5} {done:>8}")
    first = jobs[0].cfg
    budget = f"{first.episodes} episodes of {first.env.num_envs} worlds x {first.env.episode_steps} control steps"
    return sweep_plan(sweep, jobs, "curiosity", finished, cells, budget)


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    from platform.families.curiosity_report import write_report  # matplotlib: only to draw

    return write_report(sweep, expand(sweep, overrides))


def run_files(config: str, tag_file: str) -> None:
    """A sweep worker: the run its launcher wrote, with the sweep's tags."""
    run_job(OmegaConf.load(config), json.loads(Path(tag_file).read_text()))


if __name__ == "__main__":
    run_files(*sys.argv[1:])
