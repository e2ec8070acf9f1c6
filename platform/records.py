"""A finished run's record in git: `<run key>.json` in a sweep's records folder, {"run_key", then what the
sweep's kind keeps of the run}, small enough to commit, so that a report can be rebuilt on a clone whose machine
never saw the run. A grid's records keep the run's evaluations (platform.report.runs reads them), a family's
what its figures need (its report reads them); this one writer writes them all."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path
from platform.paths import FINISHED, ROOT, write_whole
from typing import Protocol, TypeVar


class RecordedRun(Protocol):
    key: str  # the run key
    run_dir: Path  # the run's directory


Run = TypeVar("Run", bound=RecordedRun)


def write_records(runs: Iterable[Run], folder: str | Path, record_of: Callable[[Run], dict]) -> int:
    """For each of `runs` whose run directory holds a finished run, {"run_key": its key, **record_of(run)} as
    `<run key>.json` in `folder` (relative to the repository root), each written whole or not at all (a temporary
    file beside it, then os.replace); the number written. A folder that is itself a committed finished run
    directory (a grid sweep's `records:` may name one) gets none."""
    folder = ROOT / folder
    if (folder / FINISHED).exists():
        return 0
    written = 0
    for run in runs:
        if not (run.run_dir / FINISHED).exists():
            continue
        folder.mkdir(parents=True, exist_ok=True)
        write_whole(folder / f"{run.key}.json", json.dumps({"run_key": run.key, **record_of(run)}) + "\n")
        written += 1
    return written
