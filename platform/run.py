"""The life of one run: its key and directory, MLflow, resume or skip, training, artifacts."""
from __future__ import annotations

import json
import shutil
import signal
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from platform import tracking
from platform.build import ConfigError
from platform.train import CHECKPOINT, train

FINISHED = "finished.json"


def run_identity(cfg: DictConfig) -> tuple[str, Path]:
    resolved = OmegaConf.to_container(cfg, resolve=True)
    key = tracking.run_key(resolved, cfg.seed)
    return key, Path(cfg.output_dir).resolve() / cfg.tracking.experiment / key


def check_extension(cfg: DictConfig) -> None:
    """`extend_from` must be a finished run of this config with a smaller budget that ended on an evaluation
    round. Then this run is the one a fresh start would give: the budget only sets where the loop stops, and
    the shorter run evaluated (and drew env randomness) exactly where the longer one does; a shorter run
    that ended between evaluation rounds made an extra final evaluation."""
    if not cfg.extend_from:
        return
    source = Path(cfg.extend_from)
    if not (source / FINISHED).exists() or not (source / CHECKPOINT).exists():
        raise ConfigError(f"extend_from: {source} is not a finished run directory (no {FINISHED} and {CHECKPOINT})")
    mine = OmegaConf.to_container(cfg, resolve=True)
    theirs = OmegaConf.to_container(OmegaConf.load(source / "config.yaml"), resolve=True)
    for config in (mine, theirs):
        config["budget"].pop("episodes", None)
        config["budget"].pop("name", None)
    if tracking.run_key(mine, cfg.seed) != tracking.run_key(theirs, theirs["seed"]):
        raise ConfigError(f"extend_from: {source} was trained with another config (only budget.episodes may differ)")
    counters = torch.load(source / CHECKPOINT, weights_only=False)["counters"]
    if counters["episodes"] >= cfg.budget.episodes:
        raise ConfigError(f"extend_from: {source} already has {counters['episodes']} episodes, not fewer than {cfg.budget.episodes}")
    if counters["round"] % cfg.budget.eval_every_rounds:
        raise ConfigError(f"extend_from: {source} ended on round {counters['round']}, not an evaluation round, so it differs from a longer run")


def start_from_shorter_run(cfg: DictConfig, run_dir: Path) -> str:
    """Seed `run_dir` with the checkpoint and metrics of `cfg.extend_from` (see `check_extension`); returns
    that run's key."""
    check_extension(cfg)
    source = Path(cfg.extend_from)
    run_dir.mkdir(parents=True, exist_ok=True)
    for name in (CHECKPOINT, tracking.METRICS_FILE):
        shutil.copyfile(source / name, run_dir / name)
    return source.name


def _exit_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


def run(cfg: DictConfig, extra_tags: dict[str, str] | None = None, should_stop=None) -> dict:
    """Train one composed config, tracked in MLflow; resumable and idempotent by run key.

    `extra_tags` label a sweep's child runs (row, param, value, and `mlflow.parentRunId`); `should_stop`
    is asked after every evaluation (see `train`)."""
    key, run_dir = run_identity(cfg)
    finished = run_dir / FINISHED
    if cfg.resume is False and run_dir.exists():
        shutil.rmtree(run_dir)
    elif finished.exists():
        summary = json.loads(finished.read_text())
        print(f"run {key} already finished ({run_dir}); resume=false starts it over")
        return summary

    extra_tags = dict(extra_tags or {})
    if cfg.extend_from and not (run_dir / CHECKPOINT).exists():
        extra_tags["extended_from"] = start_from_shorter_run(cfg, run_dir)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    tracker = tracking.RunTracker(
        tracking_uri=cfg.tracking.uri or tracking.default_tracking_uri(Path.cwd()),
        experiment=cfg.tracking.experiment,
        run_dir=run_dir,
        run_key=key,
        run_name=f"{cfg.agent.name}-{cfg.target.name}-{cfg.env.name}-seed{cfg.seed}",
        tags={"preset": str(cfg.preset), "agent": cfg.agent.name, "env": cfg.env.name, "target": cfg.target.name,
              "budget": cfg.budget.name, "seed": str(cfg.seed), **extra_tags},
        params=tracking.flatten_config(resolved),
    )
    # SLURM preemption and `kill` send SIGTERM: exit through Python so MLflow marks the run KILLED; the
    # checkpoint and metrics.jsonl are already on disk, and re-running the command resumes it.
    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    with tracker:
        tracker.start(resume=cfg.resume is not False)
        run_dir.mkdir(parents=True, exist_ok=True)
        config_file = run_dir / "config.yaml"
        config_file.write_text(OmegaConf.to_yaml(resolved))
        tracker.log_artifact(config_file)
        print(f"run {key}: {run_dir}  (MLflow run {tracker.run_id}, {tracker.tracking_uri})")
        summary = train(cfg, run_dir, tracker, resume=cfg.resume is not False, should_stop=should_stop)
        tracker.log_figure_learning_curve("step", [["eval/success", "eval/success_final"], "eval/return"], run_dir / "learning_curve.png",
                                          x_label="training episodes")
        tracker.log_artifact(run_dir / "final_agent.pt")
        summary["run_key"], summary["mlflow_run_id"] = key, tracker.run_id
        finished.write_text(json.dumps(summary, indent=1))
    return summary
