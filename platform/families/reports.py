"""What every family's report does alike: the committed records of a sweep's finished runs (read where a run
directory is not on this machine, written as runs finish), the report folder, drawing its figures headless, and
findings.md (the sweep's title, what ran, each finding's verdict, the numbers behind them)."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from platform.paths import ROOT
from platform.records import write_records


def read_records(folders: Sequence[str]) -> dict[str, dict]:
    """The committed records of a sweep's finished runs (`<run key>.json` in each of the sweep's `records:`
    folders), by run key: a report reads them where the run directory is not on this machine."""
    records = {}
    for folder in folders:
        for path in sorted((ROOT / folder).glob("*.json")):
            records[path.stem] = json.loads(path.read_text())
    return records


def finished_data(sweep: dict, jobs: Sequence, data_of: Callable[[object, dict[str, dict]], object]) -> list[tuple]:
    """(job, its data) for each finished run of the sweep: `data_of(job, records)` reads it from the run directory,
    else from the sweep's committed `records` (None: the run has not finished)."""
    records = read_records(sweep.get("records", []))
    found = ((job, data_of(job, records)) for job in jobs)
    return [(job, data) for job, data in found if data is not None]


def report_folder(sweep: dict, jobs: Sequence, finished: int, record_of: Callable[[object], dict]) -> Path | None:
    """The sweep's report folder, once the records of its finished runs are written to its first `records:`
    folder (small, committed as they come); None, said in one line, where the report found no run `finished`."""
    if not finished:
        print(f"report {sweep['name']}: no finished runs yet (python -m platform status sweep={sweep['name']})")
        return None
    if sweep.get("records"):
        written = write_records(jobs, sweep["records"][0], record_of)
        print(f"records: {written} finished runs in {sweep['records'][0]}")
    return Path(jobs[0].cfg.output_dir).resolve() / sweep["name"] / "report"


def finished_cells(
    sweep: dict,
    jobs: Sequence,
    data_of: Callable[[object, dict[str, dict]], object],
    cell_of: Callable[[object], tuple],
    record_of: Callable[[object], dict],
) -> tuple[dict[tuple, list], Path | None]:
    """The finished runs' data (`finished_data`) by their cell `cell_of(job)`, in the jobs' order, and the report
    folder (`report_folder`: None where no run finished)."""
    cells: dict[tuple, list] = {}
    for job, data in finished_data(sweep, jobs, data_of):
        cells.setdefault(cell_of(job), []).append(data)
    return cells, report_folder(sweep, jobs, len(cells), record_of)


def pyplot():
    """matplotlib.pyplot on the headless Agg backend."""
    import matplotlib  # matplotlib only when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the headless backend is chosen

    return plt


def save_figure(fig, path: Path) -> Path:
    """`fig` laid out, written to `path` at 110 dpi and closed."""
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path


def write_findings(
    sweep: dict,
    out: Path,
    files: dict[str, Path],
    ran: str,
    finding_of: Callable[[dict], dict],
    numbers: list[str],
) -> dict[str, Path]:
    """findings.md in `out`: the sweep's title, what `ran`, each finding's verdict and evidence (`finding_of(spec)`)
    and the table of the `numbers` behind them; `files` (the figures) and it, each said in a line."""
    lines = [f"# {sweep.get('title', sweep['name'])}: findings", "", ran, ""]
    lines += ["| id | claim | verdict | evidence |", "|---|---|---|---|"]
    for spec in sweep.get("findings", []):
        result = finding_of(spec)
        lines.append(f"| {spec['id']} | {spec['claim']} | {result['verdict']} | {result['evidence']} |")
    files["findings"] = out / "findings.md"
    files["findings"].write_text("\n".join([*lines, "", *numbers]) + "\n")
    for name, path in files.items():
        print(f"{name}: {path}")
    return files
