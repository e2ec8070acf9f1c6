"""Table 6.1 from our runs, beside the thesis's: scores, bootstrap statistics, verdicts, table, figures.

The aggregate statistics are rliable's (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice"):
mean and interquartile mean with stratified-bootstrap CIs, probability of improvement, performance profiles.
The thesis's own mean ± std stays beside them, since that is what Table 6.1 reports.

A run's score is the thesis metric (the mean of all its evaluation success rates, in percent); a cell
(row label, value) is the list of its finished seeds' scores. Everything here is a pure function of
scores and curves except `collect` (reads MLflow) and the writers (`learning_curve_figures`,
`write_report`), so the statistics can be tested on hand-made numbers.

Verdict rules (`evaluate_finding`), on the stratified-bootstrap CI of a difference of cell means, in points:
- greater (a > b): holds if the CI of a - b lies above 0, contradicted if it lies below 0.
- not_greater (a does not improve on b): contradicted if the CI lies above 0 (a improves, however little);
  otherwise holds if its upper bound is below the margin; checked in this order, so the rules never overlap.
- equivalent (the cells do not differ): contradicted if some pairwise CI lies entirely outside
  [-margin, margin]; holds if every pairwise CI lies inside (-margin, margin).
- anything else, or a cell with fewer than 2 finished seeds: inconclusive.
- no finished run in any of the finding's cells: no runs (e.g. a preset nobody ran).
"""

from __future__ import annotations

import contextlib
import csv
import io
import itertools
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from platform.tracking import latest_runs_by_key

import numpy as np
from rliable import library as rly
from rliable import metrics as rly_metrics

Cell = tuple[str, float]  # (row label, value); 5 and 5.0 are the same dict key
History = list[tuple[int, float]]  # (training episodes, success rate in [0, 1])

NOT_LEARNED_THRESHOLD = 10.0  # percent: the thesis's runs that did not learn (its "failed experiments", Fig. 6.7)
RESAMPLES = (
    2000  # bootstrap resamples per CI (rliable's default for performance profiles; its bootstrap loops in Python)
)
PI_RESAMPLES = 1000  # for P(improvement), whose rliable statistic (a Mann-Whitney U test) costs 1 ms per resample
MIN_SEEDS = 2  # below this a cell has no spread, so no verdict
HOLDS, CONTRADICTED, INCONCLUSIVE, NO_RUNS = "holds", "contradicted", "inconclusive", "no runs"
CAVEAT = "At budgets below `thesis` or with few seeds, verdicts are not evidence about the thesis."


# -- statistics ------------------------------------------------------------------------------------


def run_score(history: Sequence[tuple[int, float]]) -> float:
    """Table 6.1's number for one run: the mean of all its evaluations (not the last), in percent."""
    if not history:
        raise ValueError("a run without evaluations has no score")
    return 100.0 * float(np.mean([value for _, value in history]))


@contextlib.contextmanager
def _numpy_seed(seed: int):
    """rliable's stratified bootstrap draws from NumPy's global generator: seed it for reproducible CIs, and put
    back the state it had."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def _runs(values: Iterable[float]) -> np.ndarray:
    """rliable's score matrix: one row per run, one column per task (the one world)."""
    return np.asarray(list(values), dtype=float).reshape(-1, 1)


def interval_estimates(
    values: Iterable[float], confidence: float = 0.95, n_resamples: int = RESAMPLES, seed: int = 0
) -> dict[str, tuple[float, float, float]]:
    """Mean and interquartile mean of one cell's run scores, each with its stratified-bootstrap percentile CI
    (rliable; Agarwal et al. 2021): {"mean": (estimate, low, high), "iqm": (...)}. No normality assumption,
    and run scores are bimodal (runs that never learn sit near 0)."""
    scores = _runs(values)
    if scores.size == 0:
        return {name: (math.nan,) * 3 for name in ("mean", "iqm")}
    with _numpy_seed(seed):
        points, intervals = rly.get_interval_estimates(
            {"cell": scores},
            lambda x: np.array([rly_metrics.aggregate_mean(x), rly_metrics.aggregate_iqm(x)]),
            reps=n_resamples,
            confidence_interval_size=confidence,
        )
    (mean, iqm), ((mean_low, iqm_low), (mean_high, iqm_high)) = points["cell"], intervals["cell"]
    return {
        "mean": (float(mean), float(mean_low), float(mean_high)),
        "iqm": (float(iqm), float(iqm_low), float(iqm_high)),
    }


def bootstrap_ci(
    values: Iterable[float], confidence: float = 0.95, n_resamples: int = RESAMPLES, seed: int = 0
) -> tuple[float, float]:
    """Stratified-bootstrap CI of the mean (see `interval_estimates`)."""
    return interval_estimates(values, confidence, n_resamples, seed)["mean"][1:]


def _pair_interval(a_values, b_values, statistic, confidence, n_resamples, seed) -> tuple[float, float, float]:
    """statistic(a, b) and its CI, the groups resampled independently (different runs)."""
    with _numpy_seed(seed):
        points, intervals = rly.get_interval_estimates(
            {"pair": [_runs(a_values), _runs(b_values)]},
            lambda x, y: np.array([statistic(x, y)]),
            reps=n_resamples,
            confidence_interval_size=confidence,
        )
    return float(points["pair"][0]), float(intervals["pair"][0, 0]), float(intervals["pair"][1, 0])


def _mean_difference(x: np.ndarray, y: np.ndarray) -> float:
    return rly_metrics.aggregate_mean(x) - rly_metrics.aggregate_mean(y)


def difference_ci(
    a_values: Iterable[float],
    b_values: Iterable[float],
    confidence: float = 0.95,
    n_resamples: int = RESAMPLES,
    seed: int = 0,
) -> tuple[float, float]:
    """Stratified-bootstrap CI of mean(a) - mean(b)."""
    a, b = list(a_values), list(b_values)
    if not a or not b:
        return math.nan, math.nan
    return _pair_interval(a, b, _mean_difference, confidence, n_resamples, seed)[1:]


def probability_of_improvement(a_values: Iterable[float], b_values: Iterable[float]) -> float:
    """P(a random a-run scores above a random b-run), ties counting 1/2 (rliable's, the Mann-Whitney U statistic
    over the number of pairs): an effect size that, unlike a difference of means, one lucky seed cannot dominate."""
    a, b = _runs(a_values), _runs(b_values)
    if a.size == 0 or b.size == 0:
        return math.nan
    return float(rly_metrics.probability_of_improvement(a, b))


def cell_statistics(scores: Sequence[float], not_learned_threshold: float = NOT_LEARNED_THRESHOLD) -> dict:
    """One table cell: the mean keeps the runs that did not learn, as Table 6.1 does; n_not_learned counts what
    Fig. 6.7 drops; the IQM (mean of the middle half of the runs) is what one run's luck moves least."""
    x = np.asarray(scores, dtype=float)
    estimates = interval_estimates(x)
    return {
        "mean": estimates["mean"][0],
        "std": float(x.std(ddof=1)) if x.size >= 2 else math.nan,
        "ci_low": estimates["mean"][1],
        "ci_high": estimates["mean"][2],
        "iqm": estimates["iqm"][0],
        "iqm_ci_low": estimates["iqm"][1],
        "iqm_ci_high": estimates["iqm"][2],
        "n_finished": int(x.size),
        "n_not_learned": int((x <= not_learned_threshold).sum()),
    }


# -- verdicts --------------------------------------------------------------------------------------


def _value_text(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def _cell_name(cell: Cell) -> str:
    return f"{cell[0]} [{_value_text(cell[1])}]"


def _greater_verdict(low: float, high: float, margin: float) -> tuple[str, str]:
    if low > 0:
        return HOLDS, "the CI of a - b lies above 0"
    if high < 0:
        return CONTRADICTED, "the CI of a - b lies below 0"
    return INCONCLUSIVE, "the CI of a - b contains 0"


def _not_greater_verdict(low: float, high: float, margin: float) -> tuple[str, str]:
    if low > 0:
        return CONTRADICTED, "the CI of a - b lies above 0: a improves on b"
    if high < margin:
        return HOLDS, f"the CI of a - b lies below the margin ({margin:g} points)"
    return INCONCLUSIVE, f"the CI of a - b contains 0 and reaches the margin ({margin:g} points)"


def _equivalent_verdict(pairs: Sequence[tuple], margin: float) -> tuple[str, str]:
    """`pairs`: (higher cell, lower cell, estimate, ci_low, ci_high, p_improvement) for every pair of cells."""
    for first, second, _, low, high, _ in pairs:
        if low > margin or high < -margin:
            return CONTRADICTED, (
                f"the CI of {_cell_name(first)} - {_cell_name(second)} lies outside ±{margin:g} points"
            )
    if all(-margin < low and high < margin for _, _, _, low, high, _ in pairs):
        return HOLDS, f"every pairwise CI lies within ±{margin:g} points"
    return INCONCLUSIVE, f"some pairwise CI reaches ±{margin:g} points"


def evaluate_finding(
    finding: Mapping,
    scores_by_cell: Mapping[Cell, Sequence[float]],
    margin: float = 5.0,
    *,
    confidence: float = 0.95,
    n_resamples: int = RESAMPLES,
    seed: int = 0,
) -> dict:
    """Verdict on one of the sweep's `findings` (rules in the module docstring).

    estimate, ci_low, ci_high and p_improvement are about a - b; for `equivalent`, about the pair of cells
    whose means differ most, higher minus lower (so the estimate is the largest absolute difference)."""
    kind = finding["kind"]
    if kind not in ("greater", "not_greater", "equivalent"):
        raise ValueError(f"finding {finding['id']}: unknown kind {kind!r}")
    cells = finding_cells(finding)
    scores = {cell: list(scores_by_cell.get(cell, [])) for cell in cells}
    result = {
        "id": finding["id"],
        "claim": finding["claim"],
        "kind": kind,
        "estimate": math.nan,
        "ci_low": math.nan,
        "ci_high": math.nan,
        "p_improvement": math.nan,
        "p_improvement_ci_low": math.nan,
        "p_improvement_ci_high": math.nan,
    }
    if not any(scores.values()):
        return {**result, "verdict": NO_RUNS, "reason": "no finished run in any of its cells"}
    short = [cell for cell in cells if len(scores[cell]) < MIN_SEEDS]
    if short:
        names = ", ".join(f"{_cell_name(cell)} has {len(scores[cell])}" for cell in short)
        return {**result, "verdict": INCONCLUSIVE, "reason": f"too few finished seeds (< {MIN_SEEDS}): {names}"}

    def compare(a: Cell, b: Cell) -> tuple[float, float, float, float, float, float]:
        """mean(a) - mean(b) with its CI, and P(a > b) with its CI (rliable)."""
        difference, low, high = _pair_interval(scores[a], scores[b], _mean_difference, confidence, n_resamples, seed)
        p = _pair_interval(scores[a], scores[b], rly_metrics.probability_of_improvement, confidence, PI_RESAMPLES, seed)
        return difference, low, high, *p

    if kind == "equivalent":
        ordered = [
            sorted(pair, key=lambda cell: np.mean(scores[cell]), reverse=True)
            for pair in itertools.combinations(cells, 2)
        ]
        compared = [(higher, lower, *compare(higher, lower)) for higher, lower in ordered]
        verdict, reason = _equivalent_verdict([c[:6] for c in compared], margin)
        _, _, estimate, low, high, p, p_low, p_high = max(compared, key=lambda c: c[2])
    else:
        estimate, low, high, p, p_low, p_high = compare(cells[0], cells[1])
        verdict, reason = (_greater_verdict if kind == "greater" else _not_greater_verdict)(low, high, margin)
    return {
        **result,
        "estimate": estimate,
        "ci_low": low,
        "ci_high": high,
        "p_improvement": p,
        "p_improvement_ci_low": p_low,
        "p_improvement_ci_high": p_high,
        "verdict": verdict,
        "reason": reason,
    }


# -- the table -------------------------------------------------------------------------------------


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
        for value in row["values"]:
            stats = cell_statistics(list(scores_by_cell.get((row["label"], value), [])))
            table.append(
                {
                    "row": row["label"],
                    "parameter": row["param"],
                    "value": value,
                    "comparable": bool(row.get("comparable", True)),
                    **stats,
                    "missing": stats["n_finished"] == 0,
                    "thesis": thesis.get((row["label"], float(value))),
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


def _md_row(*texts: str) -> str:
    """A markdown table row; labels such as "|z|" must not split cells."""
    return "| " + " | ".join(t.replace("|", "\\|") for t in texts) + " |"


TABLE_NOTE = (
    f"Ours: mean ± std of the run scores [95 % stratified-bootstrap CI of the mean] (finished runs; runs scoring "
    f"<= {NOT_LEARNED_THRESHOLD:g} % did not learn; Fig. 6.7 leaves them out). IQM: interquartile mean, "
    "the mean of the middle half of the runs [its CI]; CIs from rliable. Thesis: Table 6.1's mean."
)


def to_markdown(table: Sequence[Mapping]) -> str:
    """Ours as "mean ± std [CI] (n, not learned)" and the IQM [CI], beside the thesis's mean."""
    lines = [
        _md_row("Architecture", "Parameter", "Value", f"Ours: {_metric(table)}", "IQM", "Thesis (Table 6.1)"),
        "|---|---|---|---|---|---|",
    ]
    lines += [
        _md_row(_row_text(e), e["parameter"], _value_text(e["value"]), _ours_text(e), _iqm_text(e), _thesis_text(e))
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
            _value_text(e["value"]),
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


# -- figures ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FigureSpec:
    number: str  # "6.6": the thesis figure, and the row `figure` key that selects it
    title: str
    prefix: str  # rows without a `figure` key: comparable rows whose label starts with this
    drop_failed: bool = False  # Fig. 6.7: runs scoring <= NOT_LEARNED_THRESHOLD removed


FIGURES = (
    FigureSpec("6.6", "default agent", "default ("),
    FigureSpec(
        "6.7", f"default agent, runs scoring <= {NOT_LEARNED_THRESHOLD:g} % removed", "default (", drop_failed=True
    ),
    FigureSpec("6.8", "AS agent", "AS"),
    FigureSpec("6.9", "BN agent", "BN"),
    FigureSpec("6.10", "H-TD3 agent", "H-TD3"),
)


def _in_figure(row: Mapping, spec: FigureSpec) -> bool:
    """A row's optional `figure` key (a quoted number or a list of them: YAML reads 6.10 as 6.1) names its
    figures; without it, the label prefix decides, and non-comparable rows (appendix figures) are left out."""
    if "figure" in row:
        wanted = row["figure"]
        return spec.number in ([wanted] if isinstance(wanted, str) else [str(w) for w in wanted])
    return bool(row.get("comparable", True)) and row["label"].startswith(spec.prefix)


def mean_curve(histories: Sequence[Sequence[tuple[int, float]]]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(steps, mean %, std %) over seeds, on the steps every run evaluated at (seeds may evaluate at
    different episodes); std is 0 for a single run; None if nothing is common."""
    if not histories:
        return None
    by_step = [dict(history) for history in histories]
    steps = sorted(set.intersection(*(set(h) for h in by_step)))
    if not steps:
        return None
    values = 100.0 * np.array([[h[step] for step in steps] for h in by_step])
    std = values.std(axis=0, ddof=1) if len(by_step) >= 2 else np.zeros(len(steps))
    return np.array(steps), values.mean(axis=0), std


Panel = tuple[Mapping, list[tuple[object, int, tuple[np.ndarray, np.ndarray, np.ndarray]]]]


def figure_panels(sweep: Mapping, curves_by_cell: Mapping[Cell, Sequence[History]], spec: FigureSpec) -> list[Panel]:
    """What one figure shows, apart from drawing it: per row of the figure, (row, [(value, n runs, mean
    curve)]) for the values that have a curve, after Fig. 6.7's filter where the spec asks for it."""
    panels = []
    for row in (row for row in sweep["rows"] if _in_figure(row, spec)):
        lines = []
        for value in row["values"]:
            runs = list(curves_by_cell.get((row["label"], value), []))
            if spec.drop_failed:
                runs = [h for h in runs if run_score(h) > NOT_LEARNED_THRESHOLD]
            curve = mean_curve(runs)
            if curve is not None:
                lines.append((value, len(runs), curve))
        panels.append((row, lines))
    return panels


def _draw(spec: FigureSpec, panels: Sequence[Panel], path: Path) -> None:
    # matplotlib only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(5 * len(panels), 4), layout="constrained")
    FigureCanvasAgg(figure)  # Agg without pyplot: no global backend, no GUI
    for index, (row, lines) in enumerate(panels):
        axes = figure.add_subplot(1, len(panels), index + 1)
        name = row["param"].rsplit(".", 1)[-1]
        for value, n_runs, (steps, mean, std) in lines:
            (line,) = axes.plot(steps, mean, label=f"{name} = {_value_text(value)} (n={n_runs})")
            axes.fill_between(steps, mean - std, mean + std, color=line.get_color(), alpha=0.2)
        if lines:
            axes.legend(fontsize=8)
        else:
            axes.text(0.5, 0.5, "no finished runs", ha="center", va="center", transform=axes.transAxes)
        axes.set_title(row["label"], fontsize=10)
        axes.set_xlabel("training episodes")
        axes.set_ylabel("success rate (%)")
        axes.set_ylim(0, 100)
        axes.grid(alpha=0.3)
    figure.suptitle(f"Fig. {spec.number}: {spec.title}")
    figure.savefig(path, dpi=100)


def learning_curve_figures(
    sweep: Mapping, curves_by_cell: Mapping[Cell, Sequence[History]], out_dir: str | Path
) -> list[Path]:
    """Figs. 6.6-6.10 as fig_6_6.png ...: one panel per sweep row, one line per value, mean ± std over
    seeds shaded; a figure without rows in this sweep is skipped."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for spec in FIGURES:
        panels = figure_panels(sweep, curves_by_cell, spec)
        if panels:
            path = out_dir / f"fig_{spec.number.replace('.', '_')}.png"
            _draw(spec, panels, path)
            paths.append(path)
    return paths


def finding_cells(finding: Mapping) -> list[Cell]:
    refs = finding["cells"] if finding["kind"] == "equivalent" else [finding["a"], finding["b"]]
    return [(ref["row"], ref["value"]) for ref in refs]


PROFILE_TAUS = np.linspace(0.0, 100.0, 101)  # run scores in percent


def performance_profile(
    scores: Sequence[float], n_resamples: int = 2000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """rliable's score distribution: the fraction of runs scoring above each tau in PROFILE_TAUS, and its
    stratified-bootstrap CI [2, len(taus)]."""
    with _numpy_seed(seed):
        profiles, cis = rly.create_performance_profile({"cell": _runs(scores)}, PROFILE_TAUS, reps=n_resamples)
    return profiles["cell"], cis["cell"]


def performance_profile_figures(
    sweep: Mapping, scores_by_cell: Mapping[Cell, Sequence[float]], out_dir: str | Path
) -> list[Path]:
    """profile_<ID>.png per finding with a finished run: one line (with its CI band) per cell of the finding."""
    # matplotlib only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for finding in sweep.get("findings", []):
        cells = [cell for cell in finding_cells(finding) if scores_by_cell.get(cell)]
        if not cells:
            continue
        figure = Figure(figsize=(6, 4), layout="constrained")
        FigureCanvasAgg(figure)
        axes = figure.add_subplot()
        for cell in cells:
            profile, ci = performance_profile(scores_by_cell[cell])
            (line,) = axes.plot(PROFILE_TAUS, profile, label=f"{_cell_name(cell)} (n={len(scores_by_cell[cell])})")
            axes.fill_between(PROFILE_TAUS, ci[0], ci[1], color=line.get_color(), alpha=0.2)
        axes.set_xlabel("run score τ (mean evaluation success, %)")
        axes.set_ylabel("fraction of runs scoring above τ")
        axes.set_ylim(-0.02, 1.02)
        axes.grid(alpha=0.3)
        axes.legend(fontsize=8)
        axes.set_title(f"{finding['id']}: {finding['claim']}", fontsize=9)
        path = out_dir / f"profile_{finding['id']}.png"
        figure.savefig(path, dpi=100)
        paths.append(path)
    return paths


# -- MLflow input ----------------------------------------------------------------------------------


def _history(client, run_id: str, metric: str) -> History:
    """One value per step, the last logged: a resumed run that re-evaluates a step must not count twice."""
    by_step = {m.step: m.value for m in sorted(client.get_metric_history(run_id, metric), key=lambda m: m.timestamp)}
    return sorted(by_step.items())


def collect(
    tracking_uri: str, experiment: str, keys_by_cell: Mapping[Cell, Sequence[str]], metric: str = "eval/success"
) -> tuple[dict[Cell, list[float]], dict[Cell, list[History]]]:
    """Scores and curves of each cell's FINISHED runs, found by their `run_key` tag. A key without a finished
    run (running, failed, killed, absent) or without evaluations is not a finished seed of its cell."""
    from mlflow import MlflowClient  # seconds to import: only when reading runs

    client = MlflowClient(tracking_uri)
    found = client.get_experiment_by_name(experiment)
    if found is None:
        raise ValueError(f"no MLflow experiment {experiment!r} at {tracking_uri}")
    run_ids = {key: run.info.run_id for key, run in latest_runs_by_key(tracking_uri, experiment, "FINISHED").items()}
    wanted = {key for keys in keys_by_cell.values() for key in keys if key in run_ids}
    histories = {key: _history(client, run_ids[key], metric) for key in wanted}
    curves_by_cell = {cell: [histories[k] for k in keys if histories.get(k)] for cell, keys in keys_by_cell.items()}
    scores_by_cell = {cell: [run_score(h) for h in curves] for cell, curves in curves_by_cell.items()}
    return scores_by_cell, curves_by_cell


# -- output ----------------------------------------------------------------------------------------


def _number(x: float, digits: int = 1) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "n/a"


PRESET_NOTE = (
    "preset=thesis: each critic target computed once, when its item enters the buffer (the thesis's "
    "code). preset=standard: targets recomputed from the current target networks whenever a batch is "
    "sampled, with standard TD3's other choices (conf/preset/standard.yaml)."
)


def _verdicts_by_preset(findings_by_preset: Mapping[str, Sequence[Mapping]]) -> list[str]:
    """One row per finding, one verdict column per preset: does the claim survive the other targets?"""
    presets = list(findings_by_preset)
    lines = [
        _md_row("ID", "Claim", "Kind", *(f"Verdict (preset={p})" for p in presets)),
        "|---" * (3 + len(presets)) + "|",
    ]
    for same_finding in zip(*findings_by_preset.values()):
        first = same_finding[0]
        lines.append(_md_row(first["id"], first["claim"], first["kind"], *(f["verdict"] for f in same_finding)))
    return lines


def _finding_details(findings: Sequence[Mapping]) -> list[str]:
    """Estimates and reasons of one preset; one line instead of a table of n/a when nothing ran under it."""
    if findings and all(f["verdict"] == NO_RUNS for f in findings):
        return ["No finished runs."]
    lines = [_md_row("ID", "Estimate", "CI", "P(improvement) [CI]", "Verdict", "Why"), "|---|---|---|---|---|---|"]
    lines += [
        _md_row(
            f["id"],
            _number(f["estimate"]),
            f"[{_number(f['ci_low'])}, {_number(f['ci_high'])}]",
            f"{_number(f['p_improvement'], 2)} "
            f"[{_number(f['p_improvement_ci_low'], 2)}, {_number(f['p_improvement_ci_high'], 2)}]",
            f["verdict"],
            f["reason"],
        )
        for f in findings
    ]
    return lines


SATURATION_NOTE = (
    "Finished runs of the main table whose greedy policy ends saturated (float32 tanh exactly +-1, so no actor "
    "gradient: section 6.6); their cells' scores include them."
)


def _findings_markdown(
    findings_by_preset: Mapping[str, Sequence[Mapping]],
    figures: Sequence[Path],
    out_dir: Path,
    saturated: Sequence[str] = (),
) -> str:
    lines = [
        "# Findings of Table 6.1",
        "",
        CAVEAT,
        "",
        PRESET_NOTE,
        "",
        *_verdicts_by_preset(findings_by_preset),
        "",
        "Differences are in percentage points of the run score (mean of all evaluations); CIs are 95 % "
        "stratified-bootstrap percentile intervals (rliable); P(improvement) = P(a random a-run scores above a "
        "random b-run). profile_<ID>.png: each cell's performance profile, the fraction of its runs scoring above "
        "each score, with its CI band.",
    ]
    for preset, findings in findings_by_preset.items():
        lines += ["", f"## preset={preset}", "", *_finding_details(findings)]
    lines += ["", "## Saturated policies", "", SATURATION_NOTE, ""]
    lines += [f"- {line}" for line in saturated] or ["None of the finished runs."]
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"- [{Path(p).name}]({os.path.relpath(p, out_dir)})" for p in figures]
    return "\n".join(lines) + "\n"


def write_report(
    out_dir: str | Path,
    table: Sequence[Mapping],
    findings_by_preset: Mapping[str, Sequence[Mapping]],
    figures: Sequence[Path] = (),
    other_tables: Mapping[str, Sequence[Mapping]] | None = None,
    saturated: Sequence[str] = (),
) -> dict[str, Path]:
    """table.md/.tex/.csv (the preset asked for), findings.md (a verdict column per preset, the `saturated`
    runs, links to the figures), and table_<preset>.md/.csv for each of `other_tables`; returns every file by
    name, figures too."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    texts = {
        "table.md": to_markdown(table),
        "table.tex": to_latex(table),
        "table.csv": to_csv(table),
        "findings.md": _findings_markdown(findings_by_preset, figures, out_dir, saturated),
    }
    for preset, other in (other_tables or {}).items():
        texts[f"table_{preset}.md"], texts[f"table_{preset}.csv"] = to_markdown(other), to_csv(other)
    written = {}
    for name, text in texts.items():
        written[name] = out_dir / name
        written[name].write_text(text)
    return {**written, **{Path(p).name: Path(p) for p in figures}}
