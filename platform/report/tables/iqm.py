"""IQM with CIs: per cell, the interquartile mean and the mean of its run scores (a run's score: the mean of
all its evaluations of the table's `metric`, in percent for success rates), each with its stratified-bootstrap
CI (rliable), and the finished seeds."""

from __future__ import annotations

from collections.abc import Mapping
from platform.report.stats import interval_estimates
from platform.report.tables.saturation import selected
from platform.report.text import md_row, number, value_text

NOTE = "IQM: interquartile mean, the mean of the middle half of the runs; [95 % stratified-bootstrap CI] (rliable)."


def run_value(evaluations, name: str) -> float | None:
    values = [e[name] for e in evaluations if name in e]
    if not values:
        return None
    scale = 100.0 if name.startswith("success") else 1.0
    return scale * sum(values) / len(values)


def iqm_table(sweep: Mapping, spec: Mapping, runs_by_cell: Mapping, planned_by_cell: Mapping) -> list[str]:
    name = spec.get("metric", sweep["metric"]).removeprefix("eval/")
    lines = [md_row("configuration", "value", "seeds", f"IQM of {name} [CI]", f"mean of {name} [CI]"), "|---" * 5 + "|"]
    labels = {row["label"] for row in selected(sweep["rows"], spec.get("rows"))}
    for (label, value), runs in runs_by_cell.items():
        if label not in labels:
            continue
        scores = [v for v in (run_value(e, name) for e in runs) if v is not None]
        seeds = f"{len(scores)} of {planned_by_cell[(label, value)]}"
        if not scores:
            lines.append(md_row(label, value_text(value), seeds, "-", "-"))
            continue
        estimates = interval_estimates(scores)
        iqm, mean = estimates["iqm"], estimates["mean"]
        lines.append(
            md_row(
                label,
                value_text(value),
                seeds,
                f"{number(iqm[0])} [{number(iqm[1])}, {number(iqm[2])}]",
                f"{number(mean[0])} [{number(mean[1])}, {number(mean[2])}]",
            )
        )
    return lines
