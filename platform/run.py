"""The life of one run: its key and directory, MLflow, resume or skip, training, artifacts."""
from __future__ import annotations

import json
import shutil
import signal
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from platform import tracking
from platform.train import train

FINISHED = "finished.json"


def run_identity(cfg: DictConfig) -> tuple[str, Path]:
    resolved = OmegaConf.to_container(cfg, resolve=True)
    key = tracking.run_key(resolved, cfg.seed)
    return key, Path(cfg.output_dir).resolve() / cfg.tracking.experiment / key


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

    resolved = OmegaConf.to_container(cfg, resolve=True)
    tracker = tracking.RunTracker(
        tracking_uri=cfg.tracking.uri or tracking.default_tracking_uri(Path.cwd()),
        experiment=cfg.tracking.experiment,
        run_dir=run_dir,
        run_key=key,
        run_name=f"{cfg.agent.name}-{cfg.target.name}-{cfg.env.name}-seed{cfg.seed}",
        tags={"preset": str(cfg.preset), "agent": cfg.agent.name, "env": cfg.env.name, "target": cfg.target.name,
              "budget": cfg.budget.name, "seed": str(cfg.seed), **(extra_tags or {})},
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
        tracker.log_figure_learning_curve("step", ["eval/success", "eval/success_final"], run_dir / "learning_curve.png",
                                          x_label="training episodes")
        tracker.log_artifact(run_dir / "final_agent.pt")
        summary["run_key"], summary["mlflow_run_id"] = key, tracker.run_id
        finished.write_text(json.dumps(summary, indent=1))
    return summary
