"""Statistics of run scores: a run's score, each cell's mean and IQM with stratified-bootstrap CIs, the CI of a
difference of cell means, the probability of improvement, performance profiles and mean learning curves.

The aggregate statistics are rliable's (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice"):
mean and interquartile mean with stratified-bootstrap CIs, probability of improvement, performance profiles.
The thesis's own mean ± std stays beside them, since that is what Table 6.1 reports. Everything here is a pure
function of scores and curves, so it can be tested on hand-made numbers.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterable, Sequence

import numpy as np
from rliable import library as rly
from rliable import metrics as rly_metrics

History = list[tuple[int, float]]  # (training episodes, success rate in [0, 1])


NOT_LEARNED_THRESHOLD = 10.0  # percent: the thesis's runs that did not learn (its "failed experiments", Fig. 6.7)


def did_not_learn(score):
    """A run score (percent; a float or an array) at or below NOT_LEARNED_THRESHOLD. Rounded first: a mean of
    k/40 successes that is 10 % exactly comes out of float arithmetic as 10.000000000000002."""
    return np.round(score, 6) <= NOT_LEARNED_THRESHOLD


RESAMPLES = (
    2000  # bootstrap resamples per CI (rliable's default for performance profiles; its bootstrap loops in Python)
)


PI_RESAMPLES = 1000  # for P(improvement), whose rliable statistic (a Mann-Whitney U test) costs 1 ms per resample


def binomial_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson (exact) interval of a proportion from `successes` of `trials`: the failure rate of a row
    beside the thesis's 45-50 % (section 6.6). Exact because a row has 8-16 seeds, where the normal
    approximation is poor near 0 and 1."""
    # scipy only for this quantile
    from scipy.stats import beta

    if not 0 <= successes <= trials or trials < 1:
        raise ValueError(f"binomial_interval: {successes} of {trials}")
    tail = (1 - confidence) / 2
    low = 0.0 if successes == 0 else float(beta.ppf(tail, successes, trials - successes + 1))
    high = 1.0 if successes == trials else float(beta.ppf(1 - tail, successes + 1, trials - successes))
    return low, high


def run_score(history: Sequence[tuple[int, float]]) -> float:
    """Table 6.1's number for one run: the mean of all its evaluations (not the last), in percent."""
    if not history:
        raise ValueError("a run without evaluations has no score")
    return 100.0 * float(np.mean([value for _, value in history]))


@contextlib.contextmanager
def numpy_seed(seed: int):
    """rliable's stratified bootstrap draws from NumPy's global generator: seed it for reproducible CIs, and put
    back the state it had."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def score_matrix(values: Iterable[float]) -> np.ndarray:
    """rliable's score matrix: one row per run, one column per task (the one world)."""
    return np.asarray(list(values), dtype=float).reshape(-1, 1)


def interval_estimates(
    values: Iterable[float], confidence: float = 0.95, n_resamples: int = RESAMPLES, seed: int = 0
) -> dict[str, tuple[float, float, float]]:
    """Mean and interquartile mean of one cell's run scores, each with its stratified-bootstrap percentile CI
    (rliable; Agarwal et al. 2021): {"mean": (estimate, low, high), "iqm": (...)}. No normality assumption,
    and run scores are bimodal (runs that never learn sit near 0)."""
    scores = score_matrix(values)
    if scores.size == 0:
        return {name: (math.nan,) * 3 for name in ("mean", "iqm")}
    with numpy_seed(seed):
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


def pair_interval(a_values, b_values, statistic, confidence, n_resamples, seed) -> tuple[float, float, float]:
    """statistic(a, b) and its CI, the groups resampled independently (different runs)."""
    with numpy_seed(seed):
        points, intervals = rly.get_interval_estimates(
            {"pair": [score_matrix(a_values), score_matrix(b_values)]},
            lambda x, y: np.array([statistic(x, y)]),
            reps=n_resamples,
            confidence_interval_size=confidence,
        )
    return float(points["pair"][0]), float(intervals["pair"][0, 0]), float(intervals["pair"][1, 0])


def mean_difference(x: np.ndarray, y: np.ndarray) -> float:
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
    return pair_interval(a, b, mean_difference, confidence, n_resamples, seed)[1:]


def probability_of_improvement(a_values: Iterable[float], b_values: Iterable[float]) -> float:
    """P(a random a-run scores above a random b-run), ties counting 1/2 (rliable's, the Mann-Whitney U statistic
    over the number of pairs): an effect size that, unlike a difference of means, one lucky seed cannot dominate."""
    a, b = score_matrix(a_values), score_matrix(b_values)
    if a.size == 0 or b.size == 0:
        return math.nan
    return float(rly_metrics.probability_of_improvement(a, b))


def cell_statistics(scores: Sequence[float]) -> dict:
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
        "n_not_learned": int(did_not_learn(x).sum()),
    }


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


PROFILE_TAUS = np.linspace(0.0, 100.0, 101)  # run scores in percent


def performance_profile(
    scores: Sequence[float], n_resamples: int = 2000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """rliable's score distribution: the fraction of runs scoring above each tau in PROFILE_TAUS, and its
    stratified-bootstrap CI [2, len(taus)]."""
    with numpy_seed(seed):
        profiles, cis = rly.create_performance_profile({"cell": score_matrix(scores)}, PROFILE_TAUS, reps=n_resamples)
    return profiles["cell"], cis["cell"]
