"""What every family's single run does alike: check its counters and its resume mode, name its run key and
directory, skip a finished run, check that its checkpoint can resume, track it in MLflow, mark it finished, and
start it from the command line or as a sweep's worker process. The training between is each family's own."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from platform import tracking
from platform.checkpoint import CHECKPOINT, check_resumable, computation
from platform.config import ConfigError, config_errors, tracking_uri
from platform.paths import FINISHED, run_dir, write_whole

import torch
from omegaconf import DictConfig, OmegaConf

RESUME = ("auto", "false")  # auto: go on from the run directory's checkpoint; false: start over
PARTIAL = "partial.json"  # the results of a run's trainings so far, where a run is several independent trainings


def write_partial(run_dir: Path, results: dict[tuple[int, int], dict], seconds: float) -> None:
    """The results per (seed, d_z) of the trainings done so far, and the seconds they took in all sittings."""
    write_whole(
        run_dir / PARTIAL, json.dumps({"seconds": seconds, "results": {f"{s},{d}": r for (s, d), r in results.items()}})
    )


def read_partial(run_dir: Path) -> tuple[dict[tuple[int, int], dict], float]:
    """What `write_partial` kept of a killed run (nothing where it kept nothing); a damaged file is one line."""
    path = run_dir / PARTIAL
    if not path.exists():
        return {}, 0.0
    try:
        kept = json.loads(path.read_text())
        results = {tuple(int(v) for v in k.split(",")): r for k, r in kept["results"].items()}
        return results, float(kept["seconds"])
    except (ValueError, KeyError, TypeError) as error:
        raise ConfigError(
            f"{path}: damaged ({type(error).__name__}: {error}); delete it to start the run over"
        ) from None


def check_counts(cfg: DictConfig, lowest: dict[str, int]) -> None:
    """Each key of `lowest` an int >= its value, and `resume` one of RESUME: one ConfigError line each."""
    for key, low in lowest.items():
        value = cfg[key]
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise ConfigError(f"{key}: expected an int >= {low}, got {value!r}")
    if str(cfg.resume).lower() not in RESUME:
        raise ConfigError(f"resume: expected one of {', '.join(RESUME)}, got {cfg.resume!r}")


def job_identity(cfg: DictConfig) -> tuple[str, Path]:
    """A run's key (its resolved config but `checkpoint_every`, and its seed) and its directory."""
    resolved = OmegaConf.to_container(cfg, resolve=True)
    key = tracking.run_key({k: v for k, v in resolved.items() if k != "checkpoint_every"}, cfg.seed)
    return key, run_dir(cfg, key)


def finished_summary(key: str, run_dir: Path) -> dict | None:
    """The summary of the finished run in `run_dir` (said in one line): a finished run is not rerun; None where
    the run has not finished."""
    if not (run_dir / FINISHED).exists():
        return None
    print(f"run {key} already finished ({run_dir})")
    return json.loads((run_dir / FINISHED).read_text())


def resumable_checkpoint(cfg: DictConfig, key: str, run_dir: Path, device: torch.device) -> tuple[Path, bool, dict]:
    """The run's checkpoint path, whether the run starts over (`resume=false`, whose checkpoint goes) and the
    computation its numbers depend on; a checkpoint that cannot resume here (damaged, another device or thread
    count: a resume would not give this run's numbers) raises its one line."""
    checkpoint = run_dir / CHECKPOINT
    start_over = str(cfg.resume).lower() == "false"
    if start_over:
        checkpoint.unlink(missing_ok=True)
    computed = computation(cfg)
    check_resumable(checkpoint, key, device, computed)
    return checkpoint, start_over, computed


def start_tracker(
    cfg: DictConfig, key: str, run_dir: Path, run_name: str, tags: dict[str, str], start_over: bool = False
) -> tracking.RunTracker:
    """The run's tracker (metrics.jsonl in its directory, its MLflow run with the resolved config as params),
    started on the MLflow run a killed run left, or on a new one where the run starts over (whose earlier
    attempt's history is not this run's); the resolved config written beside the metrics."""
    resolved = OmegaConf.to_container(cfg, resolve=True)
    params = tracking.flatten_config(resolved)
    tracker = tracking.RunTracker(tracking_uri(cfg), cfg.tracking.experiment, run_dir, key, run_name, tags, params)
    if start_over and tracker.metrics_path.exists():
        tracker.truncate_history(-1)
    tracker.start(resume=not start_over)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
    return tracker


def finish_run(tracker: tracking.RunTracker, fields: dict, artifacts: tuple[str, ...] = ()) -> dict:
    """The run's summary (its run key, MLflow run id and `fields`, among them `wall_s`) written as finished.json,
    which marks it finished, and logged to MLflow with the run directory's `artifacts`; the wall time as a tag."""
    summary = {"run_key": tracker.run_key, "mlflow_run_id": tracker.run_id, **fields}
    tracker.set_tags({"wall_s": f"{fields['wall_s']:.1f}"})
    write_whole(tracker.run_dir / FINISHED, json.dumps(summary, indent=1))
    for name in (FINISHED, *artifacts):
        tracker.log_artifact(tracker.run_dir / name)
    return summary


def run_command(
    args: list[str],
    usage: str,
    config_name: str,
    compose: Callable[[list[str]], DictConfig],
    check: Callable[[DictConfig], object],
    run: Callable[[DictConfig], dict],
) -> None:
    """`python -m platform FAMILY [overrides]`: `usage` for --help, else one run, composed and checked before it
    is created; a bad key, or a checkpoint that cannot resume, is one line."""
    if any(arg in ("--help", "-h", "help") for arg in args):
        print(usage, end="")
        return
    with config_errors(args, config_name):
        cfg = compose(args)
        check(cfg)
        run(cfg)


def run_worker(run: Callable[[DictConfig, dict[str, str]], dict], config: str, tag_file: str) -> None:
    """A sweep worker process (`python -m platform.families.FAMILY RUN.yaml TAGS.json`): the run its launcher
    wrote, with the sweep's tags."""
    run(OmegaConf.load(config), json.loads(Path(tag_file).read_text()))
