"""Chapter 5's active efficient coding, online, as a platform family: one run, the sweep of Figs. 5.5-5.8, its report.

A run is one seed of the online experiment of section 5.4 (platform/families/binocular_train.py has its loop): N
binocular worlds, the two pathways' autoencoders and a DQN critic per joint. Its run key hashes the resolved
conf/binocular.yaml; its metrics are per episode (training) and per evaluation (the test sets), in metrics.jsonl
and MLflow; it checkpoints at episode ends and resumes exactly.

    python -m platform binocular seed=1 episodes=200
    python -m platform sweep=ch5_online [launcher.workers=2]
    python -m platform status sweep=ch5_online
    python -m platform report sweep=ch5_online

A sweep file (`family: binocular`) lists `seeds`, `overrides` for every run, `workers` (runs at once), `records`
and `findings` (platform/families/binocular_report.py).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path
from platform import tracking
from platform.checkpoint import load_checkpoint, save_checkpoint
from platform.config import ConfigError, compose_run
from platform.families import runs
from platform.families.jobs import SweepJob, require_keys, sweep_in_workers, sweep_jobs, sweep_plan, sweep_status
from platform.sweep_kinds import Plan

import torch
from omegaconf import DictConfig

CONFIG_NAME = "binocular"
FINAL_AGENT = "final_agent.pt"
# the test sets of the untrained learner (the random-weights control) and of the trained one
INITIAL_SETS, FINAL_SETS = "test_sets_initial.json", "test_sets_final.json"
SWEEP_KEYS = ("family", "name", "seeds")
GROUPS = {"env": "env", "aec_encoder": "aec_encoder", "aec_learner": "aec_learner"}  # config group -> its kind
USAGE = """\
usage: python -m platform binocular [GROUP=CHOICE ...] [key=value ...]: one run of Chapter 5's online experiment
  two eyes learn to verge, cyclo-verge and track a moving screen, rewarded by their autoencoders' improvement
  e.g. python -m platform binocular seed=1 episodes=200
  groups: env, aec_encoder@parvo, aec_encoder@magno, aec_learner (python -m platform list shows their choices)
  keys: seed, episodes, updates_per_episode, eval_every, evaluation.{stimuli,distance,starts,points,iterations},
        checkpoint_every, threads, resume (auto|false), output_dir, tracking.uri, tracking.experiment
"""


# -- one run -----------------------------------------------------------------------------------------


def compose_job(overrides: list[str]) -> DictConfig:
    return compose_run(overrides, CONFIG_NAME)


def check(cfg: DictConfig) -> None:
    """Every top-level key and every component's keys, before anything is created: one ConfigError line each."""
    from platform.families.binocular_train import build_run  # torch and TorchRL: only to build

    runs.check_counts(
        cfg,
        {"seed": 0, "episodes": 1, "updates_per_episode": 1, "eval_every": 1, "checkpoint_every": 1, "threads": 1},
    )
    if cfg.env.name != "binocular":
        raise ConfigError(f"env: the binocular family runs in the binocular world, got {cfg.env.name!r}")
    env, *_ = build_run(cfg)
    env.close()


def run_job(cfg: DictConfig, extra_tags: dict[str, str] | None = None) -> dict:
    """Train one run, tracked in MLflow, from its checkpoint if a killed one left it; a finished run (same run key)
    is not rerun."""
    from platform.families.binocular_train import build_run, evaluate, make_eval_env, run_episode  # torch

    key, run_dir = runs.job_identity(cfg)
    if (summary := runs.finished_summary(key, run_dir)) is not None:
        return summary
    torch.set_num_threads(cfg.threads)
    env, agent, buffer, evaluation = build_run(cfg)
    eval_env = make_eval_env(cfg, env, evaluation)
    checkpoint, start_over, computed = runs.resumable_checkpoint(cfg, key, run_dir, agent.device)
    tags = {"family": "binocular", "seed": str(cfg.seed)} | (extra_tags or {})
    tracker = runs.start_tracker(cfg, key, run_dir, f"binocular-seed{cfg.seed}", tags, start_over)
    steps = env.spec.episode_steps

    def test(episode: int) -> dict[str, float]:
        whole = episode in (0, cfg.episodes)  # the untrained and the trained learner's sets are kept
        metrics, sets = evaluate(eval_env, agent.learner, evaluation, steps, whole)
        if whole:
            name = INITIAL_SETS if episode == 0 else FINAL_SETS
            (run_dir / name).write_text(json.dumps({"episode": episode, "sets": sets}, separators=(",", ":")))
        return metrics

    with tracker:
        episode, spent = 0, 0.0
        if checkpoint.exists():
            counters = load_checkpoint(checkpoint, agent, buffer, env)
            episode, spent = counters["episodes"], counters["wall_s"]
            torch.set_rng_state(counters["torch_rng"])
            tracker.truncate_history(episode)
            print(f"run {key}: resumed from {checkpoint} after episode {episode}")
        else:
            tracker.truncate_history(-1)  # a run killed before its first checkpoint starts over
            tracker.log_metrics(test(0) | {"iterations": 0}, step=0)  # the untrained learner
        started = time.perf_counter() - spent
        while episode < cfg.episodes:
            statistics = run_episode(env, agent.learner, buffer, cfg.updates_per_episode)
            episode += 1
            if episode % cfg.eval_every == 0 or episode == cfg.episodes:
                statistics |= test(episode)
            tracker.log_metrics(statistics | {"iterations": episode * steps}, step=episode)
            if episode % cfg.checkpoint_every == 0 or episode == cfg.episodes:
                counters = {
                    "episodes": episode,
                    "wall_s": time.perf_counter() - started,
                    "torch_rng": torch.get_rng_state(),
                }
                save_checkpoint(checkpoint, agent, buffer, env, counters, computed)
        wall = time.perf_counter() - started
        torch.save(agent.state_dict(), run_dir / FINAL_AGENT)
        summary = runs.finish_run(tracker, {"wall_s": wall, "episodes": episode}, (INITIAL_SETS, FINAL_SETS))
    env.close()
    eval_env.close()
    print(f"run {key}: seed {cfg.seed}, {episode} episodes in {wall:.0f} s")
    return summary


def main(args: list[str]) -> None:
    """`python -m platform binocular [overrides]`: one run."""
    runs.run_command(args, USAGE, CONFIG_NAME, compose_job, check, run_job)


# -- sweeps ------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Job(SweepJob):
    seed: int


def expand(sweep: dict, overrides: list[str]) -> list[Job]:
    """One run per seed, each config composed and checked before anything runs."""
    require_keys(sweep, SWEEP_KEYS)
    check_findings(sweep.get("findings", []))
    cells = (([f"seed={seed}"], None, (seed,)) for seed in range(sweep["seeds"]))
    return sweep_jobs(sweep, overrides, cells, compose_job, check, runs.job_identity, Job)


def check_findings(findings: list[dict]) -> None:
    """The joints a finding names, and the iterations of a `within_iterations` one: one ConfigError line each."""
    from components.agents.aec import JOINTS  # torch and TorchRL: only where a sweep names joints

    for index, spec in enumerate(findings):
        for joint in spec.get("joints", []):
            if joint not in JOINTS:
                raise ConfigError(f"findings[{index}].joints: {joint!r} is not one of {', '.join(JOINTS)}")
        if spec["kind"] == "within_iterations" and not 0 <= spec.get("iterations", -1):
            raise ConfigError(f"findings[{index}].iterations: a within_iterations finding needs an int >= 0")


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    """Every run not finished yet, each in its own process, under a parent MLflow run; then the report."""
    codes = sweep_in_workers(sweep, overrides, "binocular", expand(sweep, overrides), lambda job: f"seed {job.seed}")
    report(sweep, overrides)
    return codes


def status(sweep: dict, overrides: list[str]) -> str:
    def row(job: Job, state: str) -> str:
        done = tracking.read_metrics(job.run_dir)
        return f"{job.seed:>4} {state:<10} {done[-1]['step'] if done else 0:>9} {job.key}"

    return sweep_status(expand(sweep, overrides), f"{'seed':>4} {'state':<10} {'episodes':>9} key", row)


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The sweep's runs (one per seed), those finished, and their cost from the finished runs' wall times."""
    jobs = expand(sweep, overrides)
    first = jobs[0].cfg
    budget = (
        f"{first.episodes} episodes of {first.env.num_envs} worlds x {first.env.episode_steps} iterations, "
        f"{first.updates_per_episode} update(s) of {first.aec_learner.batch_size} after each"
    )

    def row(_: str, mine: list[Job], done: int) -> str:  # one cell: all the seeds
        return f"{len(mine):>5} {done:>8}"

    return sweep_plan(sweep, jobs, "binocular", f"{'seeds':>5} {'finished':>8}", lambda job: "seeds", row, budget)


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    from platform.families.binocular_report import write_report  # matplotlib: only to draw

    return write_report(sweep, expand(sweep, overrides))


if __name__ == "__main__":
    runs.run_worker(run_job, *sys.argv[1:])
