"""The report's input: each cell's finished runs, from MLflow, else from the sweep's committed run records.

A run record (`<records folder>/<run key>.json`: {"run_key", "finished", "evaluations": [{"episodes", and each
eval/* metric without its prefix}]}) keeps a finished run's evaluations in git, as does a committed finished run
directory, so a study's tables can be rebuilt on a clone whose MLflow store never saw its runs. Record folders
are relative to the repository root.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from platform.build import ConfigError
from platform.config import store_exists
from platform.paths import FINISHED, ROOT
from platform.report.stats import History, run_score
from platform.report.verdicts import Cell
from platform.tracking import latest_runs_by_key, read_metrics

Evaluations = list[dict]  # a run's evaluations in order: {"episodes": n, "<metric>": value, ...}


def run_dir_evaluations(run_dir: Path) -> Evaluations:
    """A run directory's evaluations from its metrics.jsonl: {"episodes", each eval/* metric without its prefix}."""
    by_step: dict[int, dict] = {}
    for row in read_metrics(run_dir):
        evals = {k.removeprefix("eval/"): v for k, v in row["metrics"].items() if k.startswith("eval/")}
        if evals:
            by_step.setdefault(row["step"], {"episodes": row["step"]}).update(evals)
    return [by_step[step] for step in sorted(by_step)]


def run_record(run) -> dict:
    """A finished grid run's record (platform.records writes it): its evaluations, from its `run_dir`."""
    return {"finished": True, "evaluations": run_dir_evaluations(run.run_dir)}


def read_records(folders: Iterable[str]) -> dict[str, Evaluations]:
    """The evaluations of every finished run recorded in `folders`, by run key: a folder of run records, or a
    committed finished run directory (its finished.json names its run key); a damaged record is one line."""
    records = {}
    for folder in folders:
        if (ROOT / folder / FINISHED).exists():
            finished = ROOT / folder / FINISHED
            try:
                records[json.loads(finished.read_text())["run_key"]] = run_dir_evaluations(ROOT / folder)
            except (ValueError, KeyError, TypeError) as error:
                raise ConfigError(f"{finished}: damaged run record: {error}") from None
            continue
        for path in sorted((ROOT / folder).glob("*.json")):
            try:
                record = json.loads(path.read_text())
                if record["run_key"] != path.stem:
                    raise ValueError(f"holds run key {record['run_key']}")
                if record["finished"]:
                    records[path.stem] = list(record["evaluations"])
            except (ValueError, KeyError, TypeError) as error:
                raise ConfigError(f"{path}: damaged run record: {error}") from None
    return records


def _history(client, run_id: str, metric: str) -> History:
    """One value per step, the last logged: a resumed run that re-evaluates a step must not count twice."""
    by_step = {m.step: m.value for m in sorted(client.get_metric_history(run_id, metric), key=lambda m: m.timestamp)}
    return sorted(by_step.items())


def _store_client(tracking_uri: str, records: Mapping):
    """The store's MlflowClient; None for a study read from its committed records alone where no store is (a
    client of a SQLite store that is not there creates it)."""
    if records and not store_exists(tracking_uri):
        return None
    from mlflow import MlflowClient  # seconds to import: only when reading runs

    return MlflowClient(tracking_uri)


def _finished_run_ids(client, tracking_uri: str, experiment: str, records: Mapping) -> dict[str, str]:
    if client is None:
        return {}
    if client.get_experiment_by_name(experiment) is None:
        if records:
            return {}
        raise ValueError(f"no MLflow experiment {experiment!r} at {tracking_uri}")
    return {key: run.info.run_id for key, run in latest_runs_by_key(tracking_uri, experiment, "FINISHED").items()}


def finished_evaluations(
    tracking_uri: str,
    experiment: str,
    keys: Iterable[str],
    metrics: Sequence[str],
    records: Mapping[str, Evaluations] | None = None,
) -> dict[str, Evaluations]:
    """Each finished run's evaluations of `metrics` (names without `eval/`), by run key: from its MLflow run,
    else from its record."""
    records = records or {}
    client = _store_client(tracking_uri, records)
    run_ids = _finished_run_ids(client, tracking_uri, experiment, records)
    found = {}
    for key in keys:
        if key in run_ids:
            by_step: dict[int, dict] = {}
            for name in metrics:
                for step, value in _history(client, run_ids[key], f"eval/{name}"):
                    by_step.setdefault(step, {"episodes": step})[name] = value
            found[key] = [by_step[step] for step in sorted(by_step)]
        elif key in records:
            found[key] = records[key]
    return found


def collect(
    tracking_uri: str,
    experiment: str,
    keys_by_cell: Mapping[Cell, Sequence[str]],
    metric: str = "eval/success",
    records: Mapping[str, Evaluations] | None = None,
) -> tuple[dict[Cell, list[float]], dict[Cell, list[History]]]:
    """Scores and curves of each cell's FINISHED runs, found by their `run_key` tag (else in `records`). A key
    without a finished run (running, failed, killed, absent) or without evaluations is not a finished seed."""
    records = records or {}
    client = _store_client(tracking_uri, records)
    run_ids = _finished_run_ids(client, tracking_uri, experiment, records)
    name = metric.removeprefix("eval/")
    histories = {}
    for key in {key for keys in keys_by_cell.values() for key in keys}:
        if key in run_ids:
            histories[key] = _history(client, run_ids[key], metric)
        elif key in records:
            histories[key] = [(e["episodes"], e[name]) for e in records[key] if name in e]
    curves_by_cell = {cell: [histories[k] for k in keys if histories.get(k)] for cell, keys in keys_by_cell.items()}
    scores_by_cell = {cell: [run_score(h) for h in curves] for cell, curves in curves_by_cell.items()}
    return scores_by_cell, curves_by_cell
