"""Studies made of many CLI runs: configurations (rows of overrides) x seeds, resumable by run key.

Used by bench/td3_bridge.py and bench/saturation_study.py. A run is `python -m platform <overrides> seed=<k>`
(resume=auto: a finished run key is skipped, an interrupted one resumes from its checkpoint); tables are built
from the run directories' metrics.jsonl, whatever has finished, without running anything.

Run directories (`runs/`) are not in git and do not survive a fresh clone; each run's evaluations are therefore
also kept as a record in the study's results folder (`<results>/runs/<run key>.json`, committed with the table),
rewritten from its run directory whenever this checkout has one. A table reads the record when the run directory
is gone, so a study's table can be rebuilt on any clone and its finished runs are never run twice for it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from platform.build import validate  # noqa: E402
from platform.run import FINISHED, run_identity  # noqa: E402
from platform.sweep import compose_run  # noqa: E402
from platform.tracking import read_metrics  # noqa: E402

SATURATED = 0.5  # a policy with more than half its action components saturated counts as saturated
# The dead-gradient measure (float32 tanh exactly +-1); runs from before it existed have only |a| >= 0.99.
SATURATION_METRICS = ("eval/dead_tanh_fraction", "eval/saturated_actions")


@dataclass
class Row:
    """One configuration of a study: a label for the table, and the overrides on top of the study's base."""

    id: str
    label: str
    overrides: list[str]
    seeds: int = 8
    note: str = ""
    extra: dict = field(default_factory=dict)


def seeds_from(text: str) -> list[int]:
    """'0-7' -> [0..7]; '3' -> [3]; '0,4,5' -> [0, 4, 5]."""
    seeds = []
    for part in text.split(","):
        first, _, last = part.partition("-")
        seeds += range(int(first), int(last or first) + 1)
    return seeds


def planned(overrides: list[str]) -> tuple[str, Path]:
    """The run key and directory `python -m platform <overrides>` would use (validated, nothing runs)."""
    cfg = compose_run(overrides)
    validate(cfg)
    return run_identity(cfg)


def resolved(overrides: list[str]) -> dict:
    from omegaconf import OmegaConf

    return OmegaConf.to_container(compose_run(overrides), resolve=True)


def is_finished(run_dir: Path) -> bool:
    return (run_dir / FINISHED).exists()


def run_cli(overrides: list[str], log: Path) -> float:
    """One CLI run, its output appended to `log`; returns wall-clock seconds. Raises on a failed run."""
    log.parent.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    with log.open("a") as out:
        out.write(f"\n$ python -m platform {' '.join(overrides)}\n")
        out.flush()
        code = subprocess.run(
            [sys.executable, "-m", "platform", *overrides], cwd=ROOT, stdout=out, stderr=subprocess.STDOUT
        ).returncode
    if code:
        raise RuntimeError(f"run failed (exit {code}): python -m platform {' '.join(overrides)}; see {log}")
    return time.perf_counter() - started


def evaluations(run_dir: Path) -> list[dict]:
    """Every evaluation of a run (finished or not): {"episodes", and each eval/* metric without its prefix}."""
    rows = read_metrics(run_dir)
    by_step: dict[int, dict] = {}
    for row in rows:
        evals = {k.split("/", 1)[1]: v for k, v in row["metrics"].items() if k.startswith("eval/")}
        if evals:
            by_step.setdefault(row["step"], {"episodes": row["step"]}).update(evals)
    return [by_step[step] for step in sorted(by_step)]


def run_record(records: Path, key: str, run_dir: Path) -> tuple[list[dict], bool]:
    """A run's evaluations and whether it finished: from its run directory when this checkout has one (and then
    its record `records/<key>.json` is rewritten, atomically), else from that record; ([], False) if neither."""
    path = records / f"{key}.json"
    if run_dir.exists():
        evals, finished = evaluations(run_dir), is_finished(run_dir)
        if evals:
            records.mkdir(parents=True, exist_ok=True)
            temporary = path.with_suffix(".json.tmp")
            temporary.write_text(json.dumps({"run_key": key, "finished": finished, "evaluations": evals}) + "\n")
            os.replace(temporary, path)
        return evals, finished
    if not path.exists():
        return [], False
    try:
        record = json.loads(path.read_text())
        if record["run_key"] != key:
            raise ValueError(f"holds run key {record['run_key']}")
        return record["evaluations"], bool(record["finished"])
    except (ValueError, KeyError, TypeError) as error:
        raise SystemExit(f"damaged run record {path}: {error}") from None


def saturation_metric(evals: list[dict]) -> str | None:
    """The saturation measure a run has: the dead-tanh fraction, else the |a| >= 0.99 fraction."""
    for metric in SATURATION_METRICS:
        name = metric.split("/", 1)[1]
        if evals and all(name in e for e in evals):
            return name
    return None


def value_at(evals: list[dict], episodes: int, name: str):
    """The metric at the evaluation made after `episodes` training episodes, or None if there is none."""
    return next((e[name] for e in evals if e["episodes"] == episodes and name in e), None)


def saturated_since(evals: list[dict], name: str) -> int | None:
    """The first evaluation's episode from which every later evaluation is saturated (None: not saturated at the
    end)."""
    since = None
    for e in evals:
        if e[name] > SATURATED:
            since = e["episodes"] if since is None else since
        else:
            since = None
    return since


def fraction(flags: list[bool | None]) -> str:
    known = [f for f in flags if f is not None]
    return f"{sum(known)}/{len(known)}" if known else "-"


def run_rows(
    rows: list[Row], seeds: list[int], common: list[str], log: Path, records: Path, dry_run: bool = False
) -> None:
    """Every (row, seed) run not finished yet (by its run directory or its record under `records`), one after
    another; unfinished ones resume from their checkpoints, and each finished one's record is written. A row that
    does not compose in this checkout (an option not in it) is reported and skipped; the others run, then the call
    fails naming the skipped rows."""
    skipped = []
    for row in rows:
        for seed in [s for s in seeds if s < row.seeds]:
            overrides = [*common, *row.overrides, f"seed={seed}"]
            try:
                key, run_dir = planned(overrides)
            except Exception as error:
                print(f"{row.id}: not composable here, skipped: {str(error).splitlines()[0]}", flush=True)
                skipped.append(row.id)
                break
            if run_record(records, key, run_dir)[1]:
                print(f"{row.id} seed {seed}: finished ({key})", flush=True)
                continue
            if dry_run:
                print(f"{row.id} seed {seed}: would run {key}: python -m platform {' '.join(overrides)}", flush=True)
                continue
            wall = run_cli(overrides, log)
            run_record(records, key, run_dir)
            print(f"{row.id} seed {seed}: {key} done in {wall:.0f} s", flush=True)
    if skipped and not dry_run:
        raise SystemExit(f"rows not composable in this checkout: {', '.join(skipped)}")
