"""Verdicts on a sweep's findings, from the stratified-bootstrap CI of a difference of cell means, in points:

- greater (a > b): holds if the CI of a - b lies above 0, contradicted if it lies below 0.
- not_greater (a does not improve on b): contradicted if the CI lies above 0 (a improves, however little);
  otherwise holds if its upper bound is below the margin; checked in this order, so the rules never overlap.
- equivalent (the cells do not differ): contradicted if some pairwise CI lies entirely outside
  [-margin, margin]; holds if every pairwise CI lies inside (-margin, margin).
- anything else, or a cell with fewer than 2 finished seeds: inconclusive.
- no finished run in any of the finding's cells: no runs (e.g. a preset nobody ran).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from platform.report.stats import PI_RESAMPLES, RESAMPLES, mean_difference, pair_interval
from platform.report.text import value_text
from platform.verdict import CONTRADICTED, HOLDS, INCONCLUSIVE, NO_RUNS

import numpy as np
from rliable import metrics as rly_metrics

Cell = tuple[str, float]  # (row label, value); 5 and 5.0 are the same dict key


MIN_SEEDS = 2  # below this a cell has no spread, so no verdict


CAVEAT = "At budgets below `thesis` or with few seeds, verdicts are not evidence about the thesis."


def cell_name(cell: Cell) -> str:
    return f"{cell[0]} [{value_text(cell[1])}]"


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
            return CONTRADICTED, (f"the CI of {cell_name(first)} - {cell_name(second)} lies outside ±{margin:g} points")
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
        names = ", ".join(f"{cell_name(cell)} has {len(scores[cell])}" for cell in short)
        return {**result, "verdict": INCONCLUSIVE, "reason": f"too few finished seeds (< {MIN_SEEDS}): {names}"}

    def compare(a: Cell, b: Cell) -> tuple[float, float, float, float, float, float]:
        """mean(a) - mean(b) with its CI, and P(a > b) with its CI (rliable)."""
        difference, low, high = pair_interval(scores[a], scores[b], mean_difference, confidence, n_resamples, seed)
        p = pair_interval(scores[a], scores[b], rly_metrics.probability_of_improvement, confidence, PI_RESAMPLES, seed)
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


def finding_cells(finding: Mapping) -> list[Cell]:
    refs = finding["cells"] if finding["kind"] == "equivalent" else [finding["a"], finding["b"]]
    return [(ref["row"], ref["value"]) for ref in refs]
