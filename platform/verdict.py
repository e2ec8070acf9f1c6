"""The four verdicts a finding can get, beside the thesis's words, in every family's report.

- holds: the measured values meet the finding's rule, stated in its sweep file before the runs;
- contradicted: they break it beyond the repetitions' spread;
- inconclusive: neither (too few repetitions, or a value within the spread of the rule's edge);
- no runs: nothing the finding reads has finished.

`three_way` and `share_verdict` are the two rules the families' findings share on their cases.
"""

from __future__ import annotations

HOLDS, CONTRADICTED, INCONCLUSIVE, NO_RUNS = "holds", "contradicted", "inconclusive", "no runs"


def three_way(passed: list[bool], failed_all: bool | None = None) -> str:
    """holds if every case passed, contradicted if `failed_all` (by default: if none passed), else inconclusive;
    no runs without a case."""
    if not passed:
        return NO_RUNS
    if all(passed):
        return HOLDS
    return CONTRADICTED if (not any(passed) if failed_all is None else failed_all) else INCONCLUSIVE


def share_verdict(passed: int, total: int, share: float) -> str:
    """holds if at least `share` of the cases pass, contradicted if at most 1 - share do, else inconclusive."""
    if total == 0:
        return NO_RUNS
    if passed >= share * total:
        return HOLDS
    return CONTRADICTED if passed <= (1 - share) * total else INCONCLUSIVE
