"""What every family's sweeps do alike: check the sweep file's keys, compose and check each of its runs, read
which of its runs MLflow holds as finished (by run key, the latest run of each), run the others under one parent
MLflow run, in this process or in worker processes, and say how far it is."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from platform import tracking
from platform.checkpoint import CHECKPOINT
from platform.config import ConfigError, no_store, store_exists, tracking_uri
from platform.paths import ROOT
from platform.sweep_kinds import Plan, measured_cost, title
from typing import TypeVar

from omegaconf import DictConfig, OmegaConf


@dataclasses.dataclass
class SweepJob:
    """One run of a family's sweep; a family's `Job` adds the coordinates of its cell."""

    key: str  # the run key
    cfg: DictConfig  # the run's composed config
    run_dir: Path  # the run's directory


Job = TypeVar("Job", bound=SweepJob)


def require_keys(sweep: dict, keys: Sequence[str]) -> None:
    for key in keys:
        if key not in sweep:
            raise ConfigError(f"sweep.{key}: missing in sweep {sweep.get('name')!r}")


def sweep_jobs(
    sweep: dict,
    overrides: list[str],
    cells: Iterable[tuple[list[str], str | None, tuple]],
    compose: Callable[[list[str]], DictConfig],
    check: Callable[[DictConfig], object],
    identity: Callable[[DictConfig], tuple[str, Path]],
    job: Callable[..., Job],
) -> list[Job]:
    """A family sweep's runs, one per cell `(own overrides, where, coordinates)`, all composed and checked before
    anything runs: each from its `own` overrides, then the sweep's `overrides`, then the command line's (but
    `launcher.workers`, the launcher's), in the sweep's experiment; a bad key is one ConfigError line, naming the
    cell `where`. Each is `job(key, cfg, run_dir, *coordinates)`, keyed by the family's `identity`."""
    _, overrides = split_workers(sweep, overrides)
    jobs = []
    for own, where, coordinates in cells:
        cfg = compose([*own, *sweep.get("overrides", []), *overrides, f"tracking.experiment={sweep['name']}"])
        try:
            check(cfg)
        except ConfigError as error:
            if where is None:
                raise
            raise ConfigError(f"{error} ({where})") from None
        key, run_dir = identity(cfg)
        jobs.append(job(key, cfg, run_dir, *coordinates))
    return jobs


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
    sweep: dict,
    jobs: Sequence[SweepJob],
    family: str,
    columns: str,
    group_of: Callable[[SweepJob], str],
    row: Callable[[str, list, int], str],
    budget: str,
    unit: str = "run",
) -> Plan:
    """A family sweep's `plan`: under the header `columns`, a cell per group of its runs (`group_of(job)`, in the
    jobs' order), `row(group, its jobs, how many of them are finished)`; the finished runs (`finished_runs`), and
    the cost of the rest from their wall times (times their threads: core-seconds)."""
    finished = finished_runs(jobs)
    groups: dict[str, list] = {}
    for job in jobs:
        groups.setdefault(group_of(job), []).append(job)
    cells = [columns, *(row(group, mine, sum(job.key in finished for job in mine)) for group, mine in groups.items())]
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


def run_in_worker(module: str, job: SweepJob, tags: dict[str, str]) -> int:
    """One run in a fresh `python -m MODULE RUN.yaml TAGS.json` process (the family module's `__main__`), its output
    appended to the run's launch.log (named where the run fails); its exit code."""
    job.run_dir.mkdir(parents=True, exist_ok=True)
    config, tag_file, log = (job.run_dir / name for name in ("launch.yaml", "launch_tags.json", "launch.log"))
    config.write_text(OmegaConf.to_yaml(job.cfg))
    tag_file.write_text(json.dumps(tags))
    with open(log, "a") as output:
        command = [sys.executable, "-m", module, str(config), str(tag_file)]
        code = subprocess.run(command, cwd=ROOT, stdout=output, stderr=subprocess.STDOUT).returncode
    if code:
        print(f"run {job.key}: log in {log}", file=sys.stderr)
    return code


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


def sweep_in_workers(
    sweep: dict,
    overrides: list[str],
    family: str,
    jobs: Sequence[SweepJob],
    describe: Callable[[SweepJob], str],
    own_tags: Callable[[SweepJob], dict[str, str]] = lambda job: {},
) -> list[int]:
    """`run_sweep_jobs` with each run in a worker process of its family's module (`run_in_worker`), tagged with
    `own_tags(job)` and the sweep's tags; their exit codes."""
    workers, _ = split_workers(sweep, overrides)

    def run(job: SweepJob, tags: dict[str, str]) -> int:
        return run_in_worker(f"platform.families.{family}", job, own_tags(job) | tags)

    return run_sweep_jobs(sweep, jobs, family, overrides, run, describe, workers)


def run_state(job: SweepJob, finished: dict) -> str:
    """finished (MLflow holds it as finished), started (its run directory holds a checkpoint) or missing."""
    return "finished" if job.key in finished else "started" if (job.run_dir / CHECKPOINT).exists() else "missing"


def sweep_status(jobs: Sequence[SweepJob], header: str, row: Callable[[SweepJob, str], str]) -> str:
    """A family sweep's `status`: `header`, a `row(job, its run_state)` per run, how many are left, and whether
    its MLflow store exists."""
    finished = finished_runs(jobs)
    lines = [header, *(row(job, run_state(job, finished)) for job in jobs)]
    lines.append(f"{sum(job.key not in finished for job in jobs)} of {len(jobs)} runs left")
    uri = tracking_uri(jobs[0].cfg)
    if not store_exists(uri):
        lines.append(f"{no_store(uri)}: nothing has run here")
    return "\n".join(lines)
