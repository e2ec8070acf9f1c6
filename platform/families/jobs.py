"""What every family's runs and sweeps do alike: check a run's counters and its resume mode, name its run key and
directory, check the sweep file's keys, read which of its runs MLflow holds as finished (by run key, the latest
run of each), and run the others under one parent MLflow run, in this process or in worker processes."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from platform import tracking
from platform.config import ConfigError, no_store, store_exists, tracking_uri
from platform.paths import ROOT
from platform.sweep_kinds import Plan, measured_cost, title
from typing import Protocol

from omegaconf import DictConfig, OmegaConf

RESUME = ("auto", "false")  # auto: go on from the run directory's checkpoint; false: start over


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
    return key, Path(cfg.output_dir).resolve() / cfg.tracking.experiment / key


class SweepJob(Protocol):
    key: str  # the run key
    cfg: DictConfig  # the run's composed config


def require_keys(sweep: dict, keys: Sequence[str]) -> None:
    for key in keys:
        if key not in sweep:
            raise ConfigError(f"sweep.{key}: missing in sweep {sweep.get('name')!r}")


def split_workers(sweep: dict, overrides: list[str]) -> tuple[int, list[str]]:
    """`launcher.workers=N` (runs at once, as the RL grid's sweeps take it; default: the sweep's `workers`, else
    1) and the other overrides."""
    workers = [o for o in overrides if o.startswith("launcher.workers=")]
    rest = [o for o in overrides if o not in workers]
    text = workers[-1].split("=", 1)[1] if workers else str(sweep.get("workers", 1))
    if not text.isdigit() or int(text) < 1:
        raise ConfigError(f"launcher.workers: expected an int >= 1, got {text!r}")
    return int(text), rest


def finished_runs(jobs: Sequence[SweepJob]) -> dict[str, object]:
    """The finished MLflow runs of these jobs by run key (not the sweep's parent run, nor other runs of the
    experiment); none where the store does not exist (a read-only command must not create one)."""
    if not jobs:
        return {}
    cfg = jobs[0].cfg
    uri = tracking_uri(cfg)
    if not store_exists(uri):
        return {}
    keys = {job.key for job in jobs}
    runs = tracking.latest_runs_by_key(uri, cfg.tracking.experiment)
    return {key: run for key, run in runs.items() if key in keys and run.info.status == "FINISHED"}


def sweep_plan(
    sweep: dict, jobs: Sequence[SweepJob], family: str, finished: dict, cells: list[str], budget: str, unit: str = "run"
) -> Plan:
    """A family sweep's `plan`: its runs, those finished (`finished_runs(jobs)`), and the cost of the rest from the
    finished runs' wall times (times their threads: core-seconds)."""
    first = jobs[0].cfg
    timed = [
        (float(run.data.tags["wall_s"]) * first.threads, 1.0) for run in finished.values() if "wall_s" in run.data.tags
    ]
    uri = tracking_uri(first)
    return Plan(
        title=title(sweep, f"family {family}"),
        cells=cells,
        runs=len(jobs),
        finished=len(finished),
        budget=budget,
        work_left=sum(job.key not in finished for job in jobs),
        unit=unit,
        cost=measured_cost(timed, unit),
        launcher="local",
        store=f"MLflow {uri}" if store_exists(uri) else no_store(uri),
    )


def read_records(folders: Sequence[str]) -> dict[str, dict]:
    """The committed records of a sweep's finished runs (`<run key>.json` in each of the sweep's `records:`
    folders), by run key: a report reads them where the run directory is not on this machine."""
    records = {}
    for folder in folders:
        for path in sorted((ROOT / folder).glob("*.json")):
            records[path.stem] = json.loads(path.read_text())
    return records


def write_records(jobs: Sequence, folder: Path, record_of: Callable[[object], dict]) -> int:
    """For each job whose run directory holds a finished run, `record_of(job)` as `<run key>.json` in `folder`,
    small enough to commit; the number written."""
    folder.mkdir(parents=True, exist_ok=True)
    written = 0
    for job in jobs:
        if (job.run_dir / "finished.json").exists():
            record = {"run_key": job.key, **record_of(job)}
            (folder / f"{job.key}.json").write_text(json.dumps(record, separators=(",", ":")) + "\n")
            written += 1
    return written


def run_in_worker(module: str, cfg: DictConfig, run_dir: Path, tags: dict[str, str]) -> int:
    """One run in a fresh `python -m MODULE RUN.yaml TAGS.json` process (the family module's `__main__`), its output
    appended to the run's launch.log; its exit code."""
    run_dir.mkdir(parents=True, exist_ok=True)
    config, tag_file = run_dir / "launch.yaml", run_dir / "launch_tags.json"
    config.write_text(OmegaConf.to_yaml(cfg))
    tag_file.write_text(json.dumps(tags))
    with open(run_dir / "launch.log", "a") as log:
        command = [sys.executable, "-m", module, str(config), str(tag_file)]
        return subprocess.run(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT).returncode


def run_sweep_jobs(
    sweep: dict,
    jobs: Sequence[SweepJob],
    family: str,
    overrides: list[str],
    run: Callable[[SweepJob, dict[str, str]], int],
    describe: Callable[[SweepJob], str],
    workers: int = 1,
) -> list[int]:
    """`run(job, tags)` for every job MLflow does not hold as finished, `workers` at once, under one parent MLflow
    run of the sweep (its id in the tags, as `mlflow.parentRunId`); their exit codes. A failed run is named with
    `describe(job)` and does not stop the others: a rerun of the sweep retries it."""
    finished = finished_runs(jobs)
    todo = [job for job in jobs if job.key not in finished]
    print(
        f"sweep {sweep['name']}: {len(jobs)} runs, {len(jobs) - len(todo)} finished, {len(todo)} to run, "
        f"{workers} at once"
    )
    first = jobs[0].cfg
    parent = tracking.RunTracker(
        tracking_uri(first),
        sweep["name"],
        Path(first.output_dir).resolve() / sweep["name"] / "_sweep",
        f"sweep:{sweep['name']}",
        sweep["name"],
        {"sweep": sweep["name"], "kind": "sweep", "family": family},
        {"sweep.overrides": " ".join(overrides)},
    )
    started = time.perf_counter()
    with parent:
        parent_id = parent.start()

        def launch(job: SweepJob) -> int:
            code = run(job, {"mlflow.parentRunId": parent_id})
            if code:
                print(f"run {job.key} ({describe(job)}) failed: exit {code}", file=sys.stderr)
            return code

        with ThreadPoolExecutor(workers) as pool:
            codes = list(pool.map(launch, todo))
        parent.set_tags({"wall_s": f"{time.perf_counter() - started:.1f}"})
    print(f"sweep {sweep['name']}: {len(todo)} runs in {time.perf_counter() - started:.0f} s")
    return codes
