"""The report's table kinds. Table 6.1 (`table_6_1`) is every grid's table.md; a sweep's `tables` adds others,
each a function (sweep, its table spec, finished runs' evaluations by cell, planned runs by cell) -> markdown
lines, written one after another into tables.md."""

from __future__ import annotations

from collections.abc import Mapping
from platform.report.runs import finished_evaluations
from platform.report.tables import failure_rate, iqm, saturation

TABLE_KINDS = {
    "saturation": (saturation.saturation_table, saturation.NOTE),
    "peers": (saturation.peers_table, saturation.NOTE),
    "iqm": (iqm.iqm_table, iqm.NOTE),
    "failure_rate": (failure_rate.failure_rate_table, failure_rate.NOTE),
}
SATURATION_METRICS = ("dead_tanh_fraction", "saturated_actions")


def metrics_read(sweep: Mapping) -> list[str]:
    """The eval metrics (without `eval/`) the sweep's tables read: the saturation measures, each table's `final`
    metrics and its `metric`, and the sweep's metric."""
    names = [*SATURATION_METRICS, sweep["metric"].removeprefix("eval/")]
    for spec in sweep.get("tables", []):
        names += [*spec.get("final", []), spec.get("metric", sweep["metric"]).removeprefix("eval/")]
    return list(dict.fromkeys(names))


def to_markdown(sweep: Mapping, runs_by_cell: Mapping, planned_by_cell: Mapping) -> str:
    """tables.md: each of the sweep's `tables`, its title as a heading, then its note once per kind."""
    lines = [f"# Tables of {sweep['name']}", ""]
    notes = []
    for index, spec in enumerate(sweep.get("tables", [])):
        table, note = TABLE_KINDS[spec["kind"]]
        title = spec.get("title", f"{spec['kind']} {index + 1}")
        lines += [f"## {title}", ""]
        lines += [*table(sweep, spec, runs_by_cell, planned_by_cell), ""]
        notes += [note] if note not in notes else []
    return "\n".join([*lines, *notes]) + "\n"


def extra_tables(sweep: Mapping, tracking_uri: str, keys_by_cell: Mapping, records: Mapping) -> str | None:
    """tables.md for the sweep's `tables` (None without them), from its finished runs in MLflow or `records`."""
    if not sweep.get("tables"):
        return None
    keys = {key for cell_keys in keys_by_cell.values() for key in cell_keys}
    found = finished_evaluations(tracking_uri, sweep["name"], keys, metrics_read(sweep), records)
    runs_by_cell = {cell: [found[k] for k in cell_keys if k in found] for cell, cell_keys in keys_by_cell.items()}
    return to_markdown(sweep, runs_by_cell, {cell: len(cell_keys) for cell, cell_keys in keys_by_cell.items()})
