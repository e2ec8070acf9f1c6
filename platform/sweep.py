"""Grid sweeps: an ablation grid as data (`sweeps/<name>.yaml`), expanded into runs, planned and launched.

A sweep file has a name, rows (a label with a base composition, one varied parameter and its values; or a
label with any overrides), seeds, a budget and the metric its table reports. Each (row, value) is a cell (a
row of overrides is one cell); each cell and seed is a run,
identified by its run key (a hash of the resolved config and seed). Cells that resolve to the same config,
like AS n = 1 and `default`, share their runs, so each run happens once.

    python -m platform plan sweep=smoke_grid
    python -m platform sweep=smoke_grid [seeds=2] [budget=local] [any.hydra=override ...]
    python -m platform status sweep=smoke_grid
    python -m platform report sweep=smoke_grid
"""

from __future__ import annotations

import contextlib
import dataclasses
from pathlib import Path
from platform import tracking
from platform.build import validate
from platform.config import (
    ConfigError,
    compose_run,
    did_you_mean,
    no_store,
    require_store,
    split_overrides,
    store_exists,
    tracking_uri,
)
from platform.launch import detached_tracking_server, in_flight, launch, local_tracking_server, validate_launcher
from platform.paths import SWEEPS_DIR, run_dir
from platform.records import write_records
from platform.saturation import SATURATED_FRACTION, saturated_since
from platform.sweep_kinds import Plan, measured_cost, speed_benchmark_cost, sweep_path, title
from platform.sweep_schema import check_sweep, row_cells

import yaml
from omegaconf import DictConfig, OmegaConf, open_dict


@dataclasses.dataclass(frozen=True)
class Cell:
    row: str
    param: str
    value: object


@dataclasses.dataclass
class PlannedRun:
    key: str
    seed: int
    cfg: DictConfig
    cells: list[Cell]

    @property
    def run_dir(self) -> Path:
        return run_dir(self.cfg, self.key)


def sweep_names() -> list[str]:
    """Every sweep file, as `sweep=` names it: its path under sweeps/ without .yaml (studies/failure_rate)."""
    return sorted(path.relative_to(SWEEPS_DIR).with_suffix("").as_posix() for path in SWEEPS_DIR.rglob("*.yaml"))


def load_sweep(name: str) -> dict:
    """sweeps/<name>.yaml (`name` may name a subfolder: studies/failure_rate), or a sweep file anywhere given by its
    path (`sweep=my/sweeps/study.yaml`), checked against its schema, with `file`: the name as the command line
    gives it."""
    path = sweep_path(name)
    inside = name.endswith(".yaml") or SWEEPS_DIR.resolve() in path.parents
    if not path.is_file() or not inside:
        names = sweep_names()
        guess = did_you_mean(name, names)
        raise ConfigError(f"sweep: no sweep named {name!r} in {SWEEPS_DIR} ({guess}available: {', '.join(names)})")
    try:
        sweep = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise ConfigError(f"{path}: not YAML: {' '.join(str(error).split())}") from None
    check_sweep(sweep, path)
    return {**sweep, "file": name}


def expand(sweep: dict, overrides: list[str]) -> list[PlannedRun]:
    """Every run of the sweep, duplicates merged, each config validated before anything starts."""
    sweep_level, per_run = split_overrides(overrides)
    seeds = sweep_level.get("seeds", sweep["seeds"])
    runs: dict[str, PlannedRun] = {}
    for row in sweep["rows"]:
        for param, value, cell_overrides in row_cells(row):
            cell = Cell(row["label"], param, value)
            cfg = compose_run(
                [f"budget={sweep['budget']}", *cell_overrides, *per_run, f"tracking.experiment={sweep['name']}"]
            )
            try:
                validate(cfg)
            except ConfigError as error:
                where = f"{param}={value}" if param else " ".join(cell_overrides)
                raise ConfigError(f"{error} (sweep row {row['label']!r}, {where})") from None
            for seed in range(sweep_level.get("seeds", row.get("seeds", seeds))):
                seeded = cfg.copy()
                with open_dict(seeded):
                    seeded.seed = seed
                key = tracking.run_key(OmegaConf.to_container(seeded, resolve=True), seed)
                runs.setdefault(key, PlannedRun(key, seed, seeded, [])).cells.append(cell)
    return list(runs.values())


def keys_by_cell(runs: list[PlannedRun]) -> dict[tuple[str, object], list[str]]:
    table: dict[tuple[str, object], list[str]] = {}
    for planned in runs:
        for cell in planned.cells:
            table.setdefault((cell.row, cell.value), []).append(planned.key)
    return table


_expanded: dict[tuple[str, tuple[str, ...]], list[PlannedRun]] = {}


def planned_runs(sweep: dict, overrides: list[str]) -> list[PlannedRun]:
    """`expand`, once per sweep and overrides in a process: `plan` and `run_sweep` of one command share it (composing
    and validating Table 6.1's 34 cells takes half a minute), and the launcher is checked with them."""
    key = (yaml.safe_dump(sweep, sort_keys=True), tuple(overrides))
    if key not in _expanded:
        runs = expand(sweep, overrides)
        validate_launcher(runs[0].cfg.launcher)
        _expanded[key] = runs
    return _expanded[key]


def runs_in_store(uri: str, experiment: str, keys: set[str], status: str | None = None) -> dict:
    """The latest MLflow run of each of `keys` (of `status`, if given), {} where there is no store: only reading,
    never creating one."""
    if not store_exists(uri):
        return {}
    return {key: run for key, run in tracking.latest_runs_by_key(uri, experiment, status).items() if key in keys}


def store_line(uri: str) -> str:
    return f"MLflow {uri}" if store_exists(uri) else no_store(uri)


def core_seconds(run) -> float:
    """A finished MLflow run's training time (summed over its sittings; for runs from before that was recorded,
    its MLflow start to end) times its torch threads."""
    seconds = run.data.tags.get("train_seconds")
    wall = float(seconds) if seconds is not None else (run.info.end_time - run.info.start_time) / 1000
    return wall * int(run.data.tags.get("threads", "1"))


def cells_in_file_order(sweep: dict, by_cell: dict) -> list:
    """`keys_by_cell`'s items in the sweep file's order of rows and values (a shared run lists its cells early)."""
    rows = {row["label"]: row for row in sweep["rows"]}
    order = list(rows)

    def position(item):
        (label, value), _ = item
        values = rows[label].get("values", [])
        return order.index(label), values.index(value) if value in values else 0

    return sorted(by_cell.items(), key=position)


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The grid's cells, runs per cell and in all, the budget, what has finished and the episodes left."""
    runs = planned_runs(sweep, overrides)
    first = runs[0].cfg
    uri = tracking_uri(first)
    finished = runs_in_store(uri, sweep["name"], {run.key for run in runs}, "FINISHED")
    by_key = {run.key: run for run in runs}
    cells = [f"{'row':<34} {'value':>8} {'runs':>5} {'finished':>8} {'episodes/run':>12}"]
    for (row, value), keys in cells_in_file_order(sweep, keys_by_cell(runs)):
        episodes = by_key[keys[0]].cfg.budget.episodes
        done = sum(key in finished for key in keys)
        cells.append(f"{row:<34} {value!s:>8} {len(keys):>5} {done:>8} {episodes:>12}")
    shared = sum(len(keys) for keys in keys_by_cell(runs).values()) - len(runs)
    cells.append(
        f"{len(keys_by_cell(runs))} cells, {len(runs)} runs"
        + (f" ({shared} of the cells' runs are another cell's too: the same config, run once)" if shared else "")
    )
    budgets = sorted({(run.cfg.budget.episodes, run.cfg.budget.eval_every_rounds) for run in runs})
    budget = f"{first.budget.name}: " + "; ".join(f"{e} episodes, evaluated every {r} rounds" for e, r in budgets)
    durations = [(core_seconds(run), float(by_key[key].cfg.budget.episodes)) for key, run in finished.items()]
    return Plan(
        title=title(sweep, "grid"),
        cells=cells,
        runs=len(runs),
        finished=len(finished),
        budget=budget,
        work_left=sum(run.cfg.budget.episodes for run in runs if run.key not in finished),
        unit="episode",
        cost=measured_cost(durations, "episode") or speed_benchmark_cost(),
        launcher=first.launcher.name,
        store=store_line(uri),
    )


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    """Launch every run neither finished nor in flight under a parent MLflow run, then write the report;
    with launcher.detach, submit them and return (see platform/launch.py:detached_tracking_server)."""
    runs = planned_runs(sweep, overrides)
    first = runs[0].cfg
    launcher = first.launcher
    uri = tracking_uri(first)
    name = sweep["file"]
    sweep_dir = Path(first.output_dir).resolve() / sweep["name"]
    finished = set(runs_in_store(uri, sweep["name"], {run.key for run in runs}, "FINISHED"))
    # Runs of an earlier detached submission that are still queued or running are not submitted twice.
    running = (
        {key: job for key, job in in_flight(sweep_dir / "_server").items() if key not in finished}
        if launcher.name == "slurm"
        else {}
    )
    from platform.run import FINISHED, check_finished, run_identity  # torch and the components: to run a sweep

    for planned in runs:  # a finished run counts only if it ran under this command's threads (or resume=force)
        if planned.key in finished and (run_identity(planned.cfg)[1] / FINISHED).exists():
            check_finished(planned.cfg, planned.key, run_identity(planned.cfg)[1])
    todo = [planned for planned in runs if planned.key not in finished and planned.key not in running]
    workers = launcher.workers
    print(
        f"sweep {sweep['name']}: {len(runs)} runs, {len(runs) - len(todo) - len(running)} finished, "
        f"{len(todo)} to run, {workers} worker(s)"
        + (
            f"; {len(running)} in flight in SLURM job {', '.join(sorted({j.split('_')[0] for j in running.values()}))}"
            if running
            else ""
        )
    )
    detach = launcher.get("detach", False)
    if detach and running and not todo:
        print(follow_up(name, overrides))
        return []

    # Jobs in processes of their own (workers, submitit) must not write one SQLite file at once: one server does.
    parallel_sqlite = (workers > 1 or launcher.name != "local") and uri.startswith("sqlite:///")
    server = dict(
        server_dir=sweep_dir / "_server",
        host=launcher.get("tracking_host", "127.0.0.1"),
        port=launcher.get("tracking_port"),
        auth=launcher.get("tracking_auth", False),
    )
    if parallel_sqlite and detach and todo:
        shared_server = detached_tracking_server(uri, **server)
    elif parallel_sqlite:
        shared_server = local_tracking_server(uri, **server)
    else:
        shared_server = contextlib.nullcontext(uri)
    with shared_server as shared_uri:
        parent = tracking.RunTracker(
            shared_uri,
            sweep["name"],
            sweep_dir / "_sweep",
            f"sweep:{sweep['name']}",
            sweep["name"],
            {"sweep": sweep["name"], "kind": "sweep"},
            {"sweep.file": str(sweep_path(name)), "sweep.overrides": " ".join(overrides)},
        )
        with parent:
            parent_id = parent.start()
            jobs = []
            for planned in todo:
                cell = planned.cells[0]
                tags = {
                    "row": cell.row,
                    "param": cell.param,
                    "value": str(cell.value),
                    "mlflow.parentRunId": parent_id,
                    "cells": "; ".join(f"{c.row} {c.param}={c.value}" for c in planned.cells),
                }
                jobs.append((planned.key, planned.cfg, tags))
            codes = launch(jobs, launcher, shared_uri, first.seeds_per_process)
    if detach and todo:
        print(follow_up(name, overrides))
        return codes
    failed = [job[0] for job, code in zip(jobs, codes) if code != 0]
    if failed:
        print(
            f"{len(failed)} run(s) failed: {', '.join(failed)} (logs in {sweep_dir / '_launch'}); "
            "re-run the sweep to retry them"
        )
    report(sweep, overrides)
    return codes


def follow_up(name: str, overrides: list[str]) -> str:
    """How to follow a detached sweep, from any shell in the repository root."""
    same = " ".join([f"sweep={name}", *(o for o in overrides if not o.lstrip("+").startswith("launcher"))])
    return "\n".join(
        [
            "detached: the jobs run on without this shell; the sweep's tracking server stops when they have all ended",
            f"  follow:  python -m platform status {same}",
            f"  results: python -m platform report {same}",
            "  again:   the same sweep command submits only the runs neither finished nor in flight",
        ]
    )


def status(sweep: dict, overrides: list[str]) -> str:
    """Per row: finished, running, failed and missing runs; an ETA from the finished runs' durations; and which
    runs' policies are saturated. Only the sweep's own runs count, not its parent run."""
    runs = planned_runs(sweep, overrides)
    uri = tracking_uri(runs[0].cfg)
    planned = {planned.key for planned in runs}
    by_key = runs_in_store(uri, sweep["name"], planned)
    durations = [
        (r.info.end_time - r.info.start_time) / 1000
        for r in by_key.values()
        if r.info.status == "FINISHED" and r.info.end_time
    ]
    lines = [f"{'row':<34} {'value':>8} {'finished':>8} {'running':>8} {'failed':>7} {'missing':>8}"]
    for (row, value), keys in keys_by_cell(runs).items():
        states = [by_key[k].info.status if k in by_key else "MISSING" for k in keys]
        counts = {s: states.count(s) for s in ("FINISHED", "RUNNING", "FAILED", "KILLED", "MISSING")}
        lines.append(
            f"{row:<34} {value!s:>8} {counts['FINISHED']:>8} {counts['RUNNING']:>8} "
            f"{counts['FAILED'] + counts['KILLED']:>7} {counts['MISSING']:>8}"
        )
    remaining = sum(1 for key in planned if by_key.get(key) is None or by_key[key].info.status != "FINISHED")
    if durations:
        eta_hours = remaining * sum(durations) / len(durations) / 3600
        lines.append(
            f"{remaining} of {len(runs)} runs left; ETA {eta_hours:.1f} h one at a time "
            f"(mean duration of {len(durations)} finished runs)"
        )
    else:
        lines.append(f"{remaining} of {len(runs)} runs left; no finished run yet to estimate an ETA")
    if not store_exists(uri):
        return "\n".join([*lines, f"{no_store(uri)}: nothing has run here"])
    return "\n".join([*lines, *saturated_runs(uri, by_key)])


def saturated_runs(uri: str, by_key: dict) -> list[str]:
    """One line per run (MLflow runs by run key) whose policy is saturated at its last evaluation, and since when."""
    if not by_key:
        return []
    # seconds to import: only when reading runs
    from mlflow import MlflowClient

    client = MlflowClient(uri)
    lines = []
    for key, run in sorted(by_key.items(), key=lambda item: item[1].info.run_name or item[0]):
        history = [(m.step, m.value) for m in client.get_metric_history(run.info.run_id, "eval/dead_tanh_fraction")]
        since = saturated_since(history)
        if since is not None:
            lines.append(
                f"{run.info.run_name} ({key}): saturated since episode {since} "
                f"(eval/dead_tanh_fraction >= {SATURATED_FRACTION:g} at every evaluation since)"
            )
    return lines


PRESETS = ("thesis", "standard")  # conf/preset/: critic targets at insertion (the thesis), at sampling (standard TD3)


def split_preset(overrides: list[str]) -> tuple[str, list[str]]:
    """The preset asked for (the last `preset=`, else conf/config.yaml's default) and the other overrides:
    the report expands the sweep once per preset, whichever preset the command named."""
    asked = [o.partition("=")[2] for o in overrides if o.partition("=")[0] == "preset"]
    return (asked[-1] if asked else PRESETS[0]), [o for o in overrides if o.partition("=")[0] != "preset"]


def rows_preset(sweep: dict) -> str | None:
    """None if no row names its preset; else the presets its rows run under, comma-joined (a row that names
    none runs under conf/config.yaml's): such a sweep is reported as its rows set them."""
    named = [
        [o.partition("=")[2] for o in cell if o.startswith("preset=")]
        for r in sweep["rows"]
        for *_, cell in row_cells(r)
    ]
    if not any(named):
        return None
    return ",".join(sorted({presets[-1] if presets else PRESETS[0] for presets in named}))


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    """Table 6.1 for the preset asked for (ours beside the thesis's), each finding's verdict under every preset
    (does it still hold with standard TD3's targets?) and Figs. 6.6-6.10, from MLflow."""
    from platform import report as reporting  # rliable and matplotlib: seconds to import, for this command only

    sweep["metric"] = split_overrides(overrides)[0].get("metric", sweep["metric"])
    asked, rest = split_preset(overrides)
    if rows_preset(sweep):  # its rows choose their preset (the bridge starts from preset=reference)
        asked, presets, runs = rows_preset(sweep), [rows_preset(sweep)], {rows_preset(sweep): expand(sweep, rest)}
    else:
        presets = [asked, *(p for p in PRESETS if p != asked)]
        runs = {preset: expand(sweep, [*rest, f"preset={preset}"]) for preset in presets}
    first = runs[asked][0].cfg
    uri = tracking_uri(first)
    store = store_exists(uri)
    if not sweep.get("records"):  # a study with committed records reports from them where no store is
        require_store(uri, sweep["file"])
    out_dir = Path(first.output_dir).resolve() / sweep["name"] / "_report"
    if store and sweep.get("records"):
        written = write_records(runs[asked], sweep["records"][0], reporting.run_record)
        print(f"report: {written} run records in {sweep['records'][0]}")
    records = reporting.read_records(sweep.get("records", []))
    collected = {
        preset: reporting.collect(uri, sweep["name"], keys_by_cell(runs[preset]), sweep["metric"], records)
        for preset in presets
    }
    thesis_csv = SWEEPS_DIR / sweep.get("thesis_table", "table_6_1.csv")
    tables = {
        preset: reporting.build_table(sweep, scores, thesis_csv, f"{sweep['metric']}, preset={preset}")
        for preset, (scores, _) in collected.items()
    }
    findings = {
        preset: [reporting.evaluate_finding(finding, scores) for finding in sweep.get("findings", [])]
        for preset, (scores, _) in collected.items()
    }
    other_tables = {p: tables[p] for p in presets[1:] if not all(entry["missing"] for entry in tables[p])}
    figures = [
        *reporting.learning_curve_figures(sweep, collected[asked][1], out_dir),
        *reporting.performance_profile_figures(sweep, collected[asked][0], out_dir),
    ]
    planned = {run.key for run in runs[asked]}
    in_store = tracking.latest_runs_by_key(uri, sweep["name"], "FINISHED") if store else {}
    saturated = saturated_runs(uri, {k: r for k, r in in_store.items() if k in planned})
    extra = reporting.extra_tables(sweep, uri, keys_by_cell(runs[asked]), records)
    files = reporting.write_report(out_dir, tables[asked], findings, figures, other_tables, saturated, extra)
    print(files["table.md"].read_text())
    print(files["findings.md"].read_text())
    if not store:
        print(f"report: {out_dir}/ ({', '.join(sorted(files))}), from the committed records ({no_store(uri)})")
        return files
    parent = tracking.log_sweep_report(uri, sweep["name"], out_dir, files, {"sweep": sweep["name"], "kind": "sweep"})
    print(where_to_look(out_dir, files, uri, parent.experiment_id, first.tracking.get("ui_port", tracking.UI_PORT)))
    return files


def where_to_look(
    out_dir: Path, files: dict[str, Path], tracking_uri: str, experiment_id: str, ui_port: int = tracking.UI_PORT
) -> str:
    """The lines a sweep or report ends with: the report's files, and how to open the runs in MLflow."""
    ui = tracking.how_to_open(tracking_uri, experiment_id, ui_port)
    return "\n".join(
        [f"report: {out_dir}/ ({', '.join(sorted(files))})", f'MLflow: {ui} (README, "Comparing runs in MLflow")']
    )
