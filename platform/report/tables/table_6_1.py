"""Table 6.1, ours beside the thesis's: per (row, value) the cell's mean ± std [CI], IQM [CI] and runs that did
not learn, as markdown, LaTeX and CSV."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from platform.report.stats import NOT_LEARNED_THRESHOLD, cell_statistics
from platform.report.text import md_row, value_text
from platform.report.verdicts import Cell
from platform.sweep_schema import row_cells


def _thesis_values(thesis_csv_path: str | Path) -> dict[Cell, float]:
    with open(thesis_csv_path, newline="") as f:
        return {(r["row"], float(r["value"])): float(r["mean_success_rate_percent"]) for r in csv.DictReader(f)}


def build_table(
    sweep: Mapping, scores_by_cell: Mapping[Cell, Sequence[float]], thesis_csv_path: str | Path, metric_label: str
) -> list[dict]:
    """One entry per (row, value) in sweep order: our cell statistics and the thesis's value (matched on
    row label and numeric value). `metric_label` heads our column (what was measured, at what budget)."""
    thesis = _thesis_values(thesis_csv_path)
    table = []
    for row in sweep["rows"]:
        for param, value, _ in row_cells(row):
            stats = cell_statistics(list(scores_by_cell.get((row["label"], value), [])))
            table.append(
                {
                    "row": row["label"],
                    "parameter": param,
                    "value": value,
                    "comparable": bool(row.get("comparable", True)),
                    **stats,
                    "missing": stats["n_finished"] == 0,
                    "thesis": thesis.get((row["label"], float(value))) if param else None,
                    "metric": metric_label,
                }
            )
    return table


def _ours_text(entry: Mapping, pm: str = "±") -> str:
    if entry["missing"]:
        return "missing"
    spread = f" {pm} {entry['std']:.1f}" if math.isfinite(entry["std"]) else ""
    return (
        f"{entry['mean']:.1f}{spread} [{entry['ci_low']:.1f}, {entry['ci_high']:.1f}] "
        f"(n={entry['n_finished']}, not learned {entry['n_not_learned']})"
    )


def _iqm_text(entry: Mapping) -> str:
    return "" if entry["missing"] else f"{entry['iqm']:.1f} [{entry['iqm_ci_low']:.1f}, {entry['iqm_ci_high']:.1f}]"


def _thesis_text(entry: Mapping) -> str:
    return "n/a" if entry["thesis"] is None else f"{entry['thesis']:.2f}"


def _row_text(entry: Mapping) -> str:
    return entry["row"] + ("" if entry["comparable"] else "*")


def _metric(table: Sequence[Mapping]) -> str:
    return table[0]["metric"] if table else ""


FOOTNOTE = "* uses a different network or different parameters, and is excluded from the comparison (as in Table 6.1)."


TABLE_NOTE = (
    f"Ours: mean ± std of the run scores [95 % stratified-bootstrap CI of the mean] (finished runs; runs scoring "
    f"<= {NOT_LEARNED_THRESHOLD:g} % did not learn; Fig. 6.7 leaves them out). IQM: interquartile mean, "
    "the mean of the middle half of the runs [its CI]; CIs from rliable. Thesis: Table 6.1's mean."
)


def to_markdown(table: Sequence[Mapping]) -> str:
    """Ours as "mean ± std [CI] (n, not learned)" and the IQM [CI], beside the thesis's mean."""
    lines = [
        md_row("Architecture", "Parameter", "Value", f"Ours: {_metric(table)}", "IQM", "Thesis (Table 6.1)"),
        "|---|---|---|---|---|---|",
    ]
    lines += [
        md_row(_row_text(e), e["parameter"], value_text(e["value"]), _ours_text(e), _iqm_text(e), _thesis_text(e))
        for e in table
    ]
    lines += ["", TABLE_NOTE]
    if not all(e["comparable"] for e in table):
        lines += ["", FOOTNOTE]
    return "\n".join(lines) + "\n"


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "|": r"$|$",
}


def _latex_escape(text: str) -> str:
    return "".join(_LATEX_SPECIAL.get(char, char) for char in text)


def to_latex(table: Sequence[Mapping]) -> str:
    """A plain tabular (no packages needed) with the same columns as the markdown table."""

    def cells(*texts: str) -> str:
        return " & ".join(texts) + r" \\"

    lines = [
        r"\begin{tabular}{llllll}",
        r"\hline",
        cells("Architecture", "Parameter", "Value", _latex_escape(f"Ours: {_metric(table)}"), "IQM", "Thesis"),
        r"\hline",
    ]
    lines += [
        cells(
            _latex_escape(_row_text(e)),
            _latex_escape(e["parameter"]),
            value_text(e["value"]),
            _ours_text(e, pm=r"$\pm$"),
            _iqm_text(e),
            _thesis_text(e),
        )
        for e in table
    ]
    lines.append(r"\hline")
    if not all(e["comparable"] for e in table):
        lines.append(r"\multicolumn{6}{l}{" + _latex_escape(FOOTNOTE) + r"} \\")
    lines.append(r"\end{tabular}")
    return "\n".join(lines) + "\n"


CSV_FIELDS = (
    "row",
    "parameter",
    "value",
    "comparable",
    "mean",
    "std",
    "ci_low",
    "ci_high",
    "n_finished",
    "n_not_learned",
    "iqm",
    "iqm_ci_low",
    "iqm_ci_high",
    "missing",
    "thesis",
    "metric",
)


def to_csv(table: Sequence[Mapping]) -> str:
    """The numbers themselves (no formatting), for further analysis; a thesis value not in Table 6.1 is empty."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=CSV_FIELDS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows({**e, "thesis": "" if e["thesis"] is None else e["thesis"]} for e in table)
    return out.getvalue()
