"""Failure rate beside the thesis's: per row, the finished seeds that failed (a run's mean success over all its
evaluations at or below the thesis's 10 %, section 6.6 and Fig. 6.7) and those saturated from some evaluation to
the last (platform/saturation.py), each as k/n with a Clopper-Pearson 95 % interval, beside the table's
`thesis` share (the thesis: 45-50 % of its default runs failed)."""

from __future__ import annotations

from collections.abc import Mapping
from platform.report.stats import NOT_LEARNED_THRESHOLD, binomial_interval, did_not_learn
from platform.report.tables.iqm import run_value
from platform.report.tables.saturation import selected
from platform.report.text import md_row
from platform.saturation import SATURATION_METRICS, saturated_since

NOTE = (
    f"Failed: a run's mean evaluation success (Table 6.1's score) <= {NOT_LEARNED_THRESHOLD:g} %, the thesis's "
    "failed experiments. Stuck: saturated at every evaluation from some point to the last. [95 % Clopper-Pearson "
    "interval of the share]."
)


def share(k: int, n: int) -> str:
    low, high = binomial_interval(k, n)
    return f"{k}/{n} = {100 * k / n:.0f} % [{100 * low:.0f}, {100 * high:.0f}]"


def stuck(evaluations) -> bool:
    for name in SATURATION_METRICS:
        history = [(e["episodes"], e[name]) for e in evaluations if name in e]
        if history:
            return saturated_since(history) is not None
    return False


def failure_rate_table(sweep: Mapping, spec: Mapping, runs_by_cell: Mapping, planned_by_cell: Mapping) -> list[str]:
    lines = [md_row("configuration", "seeds", "failed [CI]", "stuck saturated [CI]", "thesis"), "|---" * 5 + "|"]
    labels = {row["label"] for row in selected(sweep["rows"], spec.get("rows"))}
    thesis = spec.get("thesis", {})
    for (label, _), runs in runs_by_cell.items():
        if label not in labels:
            continue
        scores = [s for s in (run_value(e, "success") for e in runs) if s is not None]
        n = len(scores)
        seeds = f"{n} of {planned_by_cell[(label, _)]}"
        if not n:
            lines.append(md_row(label, seeds, "-", "-", thesis.get(label, "-")))
            continue
        failed = sum(bool(did_not_learn(score)) for score in scores)
        lines.append(md_row(label, seeds, share(failed, n), share(sum(map(stuck, runs)), n), thesis.get(label, "-")))
    return lines
