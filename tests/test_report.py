"""platform.report on hand-computed numbers, the real thesis CSV and a real MLflow sqlite store (no mocks)."""

import csv
import io
import json
import math
from pathlib import Path
from platform import report
from platform.tracking import default_tracking_uri
from types import SimpleNamespace

import numpy as np
import pytest
from mlflow import MlflowClient

THESIS_CSV = (
    Path(__file__).resolve().parents[1] / "sweeps" / "table_6_1.csv"
)  # a copy of ../shared/reference/table_6_1.csv
needs_thesis_csv = pytest.mark.skipif(not THESIS_CSV.exists(), reason=f"no thesis table at {THESIS_CSV}")


def test_run_score_is_the_mean_of_all_evaluations_in_percent():
    assert report.run_score([(0, 0.0), (10, 0.5), (20, 1.0), (30, 0.3)]) == pytest.approx(45.0)
    with pytest.raises(ValueError):
        report.run_score([])


def test_bootstrap_ci_covers_the_mean_is_deterministic_and_shrinks():
    sample = np.random.default_rng(3).normal(50.0, 10.0, size=20)
    low, high = report.bootstrap_ci(sample)
    assert low < sample.mean() < high
    assert report.bootstrap_ci(sample, seed=7) == report.bootstrap_ci(sample, seed=7)
    assert report.bootstrap_ci(sample, seed=7) != report.bootstrap_ci(sample, seed=8)
    big = np.random.default_rng(3).normal(50.0, 10.0, size=2000)
    big_low, big_high = report.bootstrap_ci(big)
    assert big_high - big_low < (high - low) / 4  # width ~ 1/sqrt(n): 10x fewer -> ~sqrt(100)=10x wider
    narrow = report.bootstrap_ci(sample, confidence=0.5)
    assert low < narrow[0] < narrow[1] < high
    assert report.bootstrap_ci([42.0]) == (42.0, 42.0)
    assert all(math.isnan(x) for x in report.bootstrap_ci([]))


def test_difference_ci_sign_and_probability_of_improvement():
    rng = np.random.default_rng(0)
    high, low = rng.normal(80, 5, 10), rng.normal(30, 5, 10)
    ci = report.difference_ci(high, low)
    assert 0 < ci[0] < high.mean() - low.mean() < ci[1]
    reverse = report.difference_ci(low, high)
    assert reverse[1] < 0
    assert all(math.isnan(x) for x in report.difference_ci([], [1.0]))
    assert report.probability_of_improvement([2, 3], [1, 2]) == pytest.approx(0.875)
    assert report.probability_of_improvement([1, 2], [2, 3]) == pytest.approx(0.125)
    assert report.probability_of_improvement([5, 5], [5]) == pytest.approx(0.5)
    assert report.probability_of_improvement(high, low) == 1.0
    assert math.isnan(report.probability_of_improvement([], [1]))


def test_cell_statistics_by_hand():
    stats = report.cell_statistics([5.0, 40.0, 60.0])
    assert stats["mean"] == pytest.approx(35.0)
    # deviations -30, 5, 25: (900 + 25 + 625) / 2 = 775
    assert stats["std"] == pytest.approx(math.sqrt(775.0))
    assert stats["n_finished"] == 3 and stats["n_not_learned"] == 1
    assert stats["ci_low"] < 35.0 < stats["ci_high"]
    assert report.cell_statistics([10.0, 10.5])["n_not_learned"] == 1  # the thesis: not learned = not exceeding 10 %
    one = report.cell_statistics([70.0])
    assert one["mean"] == 70.0 and math.isnan(one["std"]) and (one["ci_low"], one["ci_high"]) == (70.0, 70.0)
    empty = report.cell_statistics([])
    assert empty["n_finished"] == 0 and math.isnan(empty["mean"]) and math.isnan(empty["ci_low"])


# -- verdicts --------------------------------------------------------------------------------------

RNG = np.random.default_rng(11)
HIGH = list(RNG.normal(80, 3, 10))
LOW = list(RNG.normal(30, 3, 10))
NOISY_A = list(RNG.normal(50, 30, 5))
NOISY_B = list(RNG.normal(52, 30, 5))


def pair(kind, a_scores, b_scores, **kwargs):
    finding = {"id": "T", "claim": "a vs b", "kind": kind, "a": {"row": "A", "value": 1}, "b": {"row": "B", "value": 1}}
    return report.evaluate_finding(finding, {("A", 1): a_scores, ("B", 1): b_scores}, **kwargs)


def test_greater_verdicts():
    held = pair("greater", HIGH, LOW)
    assert held["verdict"] == "holds"
    assert held["estimate"] == pytest.approx(np.mean(HIGH) - np.mean(LOW))
    assert 0 < held["ci_low"] < held["estimate"] < held["ci_high"] and held["p_improvement"] == 1.0
    assert set(held) >= {"id", "claim", "kind", "estimate", "ci_low", "ci_high", "p_improvement", "verdict", "reason"}
    assert pair("greater", LOW, HIGH)["verdict"] == "contradicted"
    assert pair("greater", NOISY_A, NOISY_B)["verdict"] == "inconclusive"


def test_not_greater_verdicts():
    assert pair("not_greater", LOW, HIGH)["verdict"] == "holds"  # far below: surely no improvement
    same = [50.0, 51.0, 49.0, 50.5, 49.5, 50.2]
    assert pair("not_greater", same, [s + 0.1 for s in same])["verdict"] == "holds"
    assert pair("not_greater", HIGH, LOW)["verdict"] == "contradicted"
    assert pair("not_greater", NOISY_A, NOISY_B)["verdict"] == "inconclusive"
    # a small but certain improvement (CI above 0, below the margin) contradicts "does not improve"
    small = pair("not_greater", [s + 2.0 for s in same], same)
    assert small["ci_low"] > 0 and small["ci_high"] < 5.0 and small["verdict"] == "contradicted"


def equivalent(groups, **kwargs):
    finding = {
        "id": "E",
        "claim": "same",
        "kind": "equivalent",
        "cells": [{"row": "R", "value": v} for v in range(len(groups))],
    }
    return report.evaluate_finding(finding, {("R", v): g for v, g in enumerate(groups)}, **kwargs)


def test_equivalent_verdicts():
    base = [80.0, 81.0, 79.0, 80.5, 79.5, 80.2, 79.8, 80.1]
    close = equivalent([base, [b + 1.0 for b in base], [b - 0.5 for b in base]])
    assert close["verdict"] == "holds"
    assert close["estimate"] == pytest.approx(1.5)  # the largest pairwise difference, higher minus lower
    assert close["ci_low"] < 1.5 < close["ci_high"]
    far = equivalent([base, [b + 20.0 for b in base], base])
    assert far["verdict"] == "contradicted" and far["estimate"] == pytest.approx(20.0)
    assert far["p_improvement"] == 1.0
    assert equivalent([NOISY_A, NOISY_B, NOISY_A])["verdict"] == "inconclusive"
    # the margin decides: a certain 3-point difference is equivalent at margin 5, not at margin 1
    shifted = [base, [b + 3.0 for b in base]]
    assert equivalent(shifted)["verdict"] == "holds"
    assert equivalent(shifted, margin=1.0)["verdict"] == "contradicted"


def test_missing_cell_is_inconclusive_with_a_reason():
    result = pair("greater", HIGH, [70.0])
    assert result["verdict"] == "inconclusive" and "B [1] has 1" in result["reason"]
    assert math.isnan(result["estimate"])
    finding = {
        "id": "M",
        "claim": "x",
        "kind": "equivalent",
        "cells": [{"row": "R", "value": 0}, {"row": "R", "value": 9}],
    }
    result = report.evaluate_finding(finding, {("R", 0): HIGH})
    assert result["verdict"] == "inconclusive" and "R [9] has 0" in result["reason"]
    with pytest.raises(ValueError):
        pair("smaller", HIGH, LOW)


HTD3_GRID = Path(__file__).resolve().parents[1] / "sweeps" / "htd3_grid.yaml"


def thesis_like_scores(means: dict) -> dict:
    """10 seeds per cell, spread ±1.5 points around the given cell means: tight enough for clear verdicts."""
    return {cell: list(mean + np.linspace(-1.5, 1.5, 10)) for cell, mean in means.items()}


@needs_thesis_csv
def test_the_thesis_numbers_satisfy_the_htd3_grid_findings_and_flipped_numbers_contradict_them():
    """F1-F6 exactly as sweeps/htd3_grid.yaml states them (greater, not_greater, equivalent), on scores around
    Table 6.1's means: the thesis's own table must support its conclusions; each number moved against its
    claim must contradict it; a preset without runs gives "no runs"."""
    import yaml

    sweep = yaml.safe_load(HTD3_GRID.read_text())
    findings = {f["id"]: f for f in sweep["findings"]}
    assert {f: findings[f]["kind"] for f in findings} == {
        "F1": "greater",
        "F2": "greater",
        "F3": "not_greater",
        "F4": "equivalent",
        "F5": "greater",
        "F6": "greater",
    }
    sweep_cells = {(row["label"], value) for row in sweep["rows"] for value in row["values"]}
    for finding in findings.values():
        refs = finding.get("cells") or [finding["a"], finding["b"]]
        assert {(ref["row"], ref["value"]) for ref in refs} <= sweep_cells, finding["id"]  # a typo would read "no runs"

    with open(THESIS_CSV, newline="") as f:
        means = {(r["row"], float(r["value"])): float(r["mean_success_rate_percent"]) for r in csv.DictReader(f)}
    thesis = {i: report.evaluate_finding(f, thesis_like_scores(means))["verdict"] for i, f in findings.items()}
    assert thesis == {"F1": "holds", "F2": "holds", "F3": "holds", "F4": "holds", "F5": "holds", "F6": "holds"}

    flipped = {
        **means,
        ("default (ada-step TD)", 0.1): 30.0,  # F1: ada-step now below 1-step's 38.92
        ("AS (ada-step TD)", 5.0): 40.0,  # F2: n = 5 below n = 1's 48.49
        ("AS (1-step TD)", 5.0): 50.0,  # F3: n = 5 improves on n = 1's 38.92
        ("BN (bottleneck size)", 200.0): 60.0,  # F4: |z| = 200 far from 80.92 and 83.75
        ("BN (exploration)", 0.0): 90.0,  # F5: no noise beats p = 0.5's 84.66
        ("H-TD3", 0.5): 95.0,
    }  # F6: H-TD3 above BN's 84.66
    verdicts = {i: report.evaluate_finding(f, thesis_like_scores(flipped))["verdict"] for i, f in findings.items()}
    assert verdicts == {i: "contradicted" for i in findings}
    assert {report.evaluate_finding(f, {})["verdict"] for f in findings.values()} == {"no runs"}


# -- table -----------------------------------------------------------------------------------------

SWEEP = {
    "name": "two_rows",
    "rows": [
        {"label": "default (ada-step TD)", "param": "exploration.p_explore", "values": [0.1, 1.0]},
        {
            "label": "default (1-step TD; low LR)",
            "param": "exploration.p_explore",
            "values": ["0.10", 1],
            "comparable": False,
        },
    ],
}


@needs_thesis_csv
def test_build_table_and_renderers_against_the_thesis_csv():
    scores = {("default (ada-step TD)", 0.1): [5.0, 40.0, 60.0], ("default (1-step TD; low LR)", 1): [50.0, 52.0]}
    table = report.build_table(SWEEP, scores, THESIS_CSV, "eval/success, smoke")
    assert [(e["row"], e["value"]) for e in table] == [
        ("default (ada-step TD)", 0.1),
        ("default (ada-step TD)", 1.0),
        ("default (1-step TD; low LR)", "0.10"),
        ("default (1-step TD; low LR)", 1),
    ]
    assert [e["thesis"] for e in table] == [48.49, 38.57, 49.99, 58.59]  # values match numerically: "1" == 1.0
    assert [e["missing"] for e in table] == [False, True, True, False]
    assert table[0]["mean"] == pytest.approx(35.0) and table[0]["n_not_learned"] == 1

    markdown = report.to_markdown(table)
    lines = markdown.splitlines()
    first = next(line for line in lines if line.startswith("| default (ada-step TD) |") and "| 0.1 |" in line)
    assert "35.0 ± 27.8 [" in first and "(n=3, not learned 1)" in first and "48.49" in first
    missing = next(line for line in lines if "| default (ada-step TD) |" in line and "| 1 |" in line)
    assert "missing" in missing and "38.57" in missing
    assert "| default (1-step TD; low LR)* |" in markdown and "default (ada-step TD)*" not in markdown
    assert "eval/success, smoke" in lines[0]

    latex = report.to_latex(table)
    assert r"\begin{tabular}" in latex and r"35.0 $\pm$ 27.8" in latex and "58.59" in latex
    assert r"exploration.p\_explore" in latex and "low LR)*" in latex and "missing" in latex

    rows = list(csv.DictReader(io.StringIO(report.to_csv(table))))
    assert len(rows) == 4 and float(rows[0]["mean"]) == pytest.approx(35.0) and rows[1]["missing"] == "True"
    assert float(rows[3]["thesis"]) == 58.59 and rows[2]["comparable"] == "False"


@needs_thesis_csv
def test_write_report(tmp_path):
    table = report.build_table(SWEEP, {("default (ada-step TD)", 0.1): [30.0, 40.0]}, THESIS_CSV, "eval/success")
    standard = report.build_table(SWEEP, {("default (ada-step TD)", 1.0): [70.0, 80.0]}, THESIS_CSV, "eval/success")
    findings = {
        "thesis": [pair("greater", HIGH, LOW), {**pair("greater", HIGH, [1.0]), "claim": "|z| does not matter"}],
        "standard": [pair("greater", LOW, HIGH), pair("greater", [], [])],
    }
    figure = tmp_path / "figs" / "fig_6_6.png"
    figure.parent.mkdir()
    figure.write_bytes(b"png")
    written = report.write_report(tmp_path / "out", table, findings, [figure], {"standard": standard})
    assert {
        "table.md",
        "table.tex",
        "table.csv",
        "findings.md",
        "fig_6_6.png",
        "table_standard.md",
        "table_standard.csv",
    } <= set(written)
    assert written["table.md"].read_text() == report.to_markdown(table)
    assert written["table_standard.csv"].read_text() == report.to_csv(standard)
    text = written["findings.md"].read_text()
    assert report.CAVEAT in text and report.PRESET_NOTE in text and "too few finished seeds" in text
    assert "| ID | Claim | Kind | Verdict (preset=thesis) | Verdict (preset=standard) |" in text
    assert "| T | a vs b | greater | holds | contradicted |" in text
    assert (
        "| T | \\|z\\| does not matter | greater | inconclusive | no runs |" in text
    )  # a "|" inside a cell does not split the row
    thesis_part, standard_part = text.split("## preset=thesis")[1].split("## preset=standard")
    assert "| T | " in thesis_part and "| holds | the CI of a - b lies above 0 |" in thesis_part
    assert "| contradicted | the CI of a - b lies below 0 |" in standard_part and "no finished run" in standard_part
    assert "../figs/fig_6_6.png" in text
    nothing = report.write_report(
        tmp_path / "none", table, {"thesis": findings["thesis"], "standard": [pair("greater", [], [])]}
    )
    standard_part, saturated_part = nothing["findings.md"].read_text().split("## preset=standard")[1].split("## Sat")
    assert standard_part.strip() == "No finished runs."
    assert saturated_part.strip().endswith("None of the finished runs.")  # no saturated run was passed


# -- figures ---------------------------------------------------------------------------------------

FULL_SWEEP = {
    "rows": [
        {"label": "default (1-step TD)", "param": "exploration.p_explore", "values": [0.1, 1.0]},
        {"label": "default (ada-step TD)", "param": "exploration.p_explore", "values": [0.1, 1.0]},
        {
            "label": "default (1-step TD; low LR)",
            "param": "exploration.p_explore",
            "values": [0.1],
            "comparable": False,
        },
        {"label": "AS (1-step TD)", "param": "agent.n", "values": [1, 5]},
        {"label": "BN (bottleneck size)", "param": "agent.bottleneck", "values": [5, 200]},
        {"label": "BN (exploration)", "param": "exploration.p_noise_on_z", "values": [0.0, 0.5]},
        {"label": "H-TD3", "param": "exploration.p_noise_on_z", "values": [0.5]},
        {"label": "custom", "param": "x", "values": [1], "figure": ["6.10"]},
    ]
}


def test_figure_rows_come_from_the_figure_key_or_the_label_prefix():
    chosen = {
        spec.number: [r["label"] for r in FULL_SWEEP["rows"] if report.in_figure(r, spec)] for spec in report.FIGURES
    }
    assert chosen == {
        "6.6": ["default (1-step TD)", "default (ada-step TD)"],
        "6.7": ["default (1-step TD)", "default (ada-step TD)"],
        "6.8": ["AS (1-step TD)"],
        "6.9": ["BN (bottleneck size)", "BN (exploration)"],
        "6.10": ["H-TD3", "custom"],
    }


def test_mean_curve_aligns_on_the_steps_every_run_has():
    steps, mean, std = report.mean_curve([[(0, 0.0), (10, 0.5), (20, 1.0)], [(0, 0.2), (15, 0.9), (20, 0.6)]])
    assert list(steps) == [0, 20]
    assert mean == pytest.approx([10.0, 80.0]) and std == pytest.approx(
        [np.std([0, 20], ddof=1), np.std([100, 60], ddof=1)]
    )
    assert list(report.mean_curve([[(5, 0.4)]])[2]) == [0.0]
    assert report.mean_curve([[(0, 0.1)], [(1, 0.1)]]) is None and report.mean_curve([]) is None


def test_figure_panels_drop_failed_runs_only_in_fig_6_7():
    good, failed = [(0, 0.2), (10, 0.6)], [(0, 0.0), (10, 0.2)]  # scores 40 % and 10 % (failed: not above 10)
    curves = {("default (1-step TD)", 0.1): [good, failed], ("default (ada-step TD)", 1.0): [failed]}
    specs = {spec.number: spec for spec in report.FIGURES}
    (row, lines), (_, ada_lines) = report.figure_panels(FULL_SWEEP, curves, specs["6.6"])
    assert row["label"] == "default (1-step TD)" and [(v, n) for v, n, _ in lines] == [(0.1, 2)]
    assert lines[0][2][1] == pytest.approx([10.0, 40.0]) and [(v, n) for v, n, _ in ada_lines] == [(1.0, 1)]
    (_, lines), (_, ada_lines) = report.figure_panels(FULL_SWEEP, curves, specs["6.7"])
    assert [(v, n) for v, n, _ in lines] == [(0.1, 1)] and lines[0][2][1] == pytest.approx([20.0, 60.0])
    assert ada_lines == []  # every run failed: an empty panel
    assert [r["label"] for r, _ in report.figure_panels(FULL_SWEEP, curves, specs["6.9"])] == [
        "BN (bottleneck size)",
        "BN (exploration)",
    ]


def test_learning_curve_figures_write_every_thesis_figure(tmp_path):
    rng = np.random.default_rng(0)

    def run(level, steps=range(0, 1000, 100)):
        return [(s, float(np.clip(level * s / 1000 + rng.normal(0, 0.05), 0, 1))) for s in steps]

    curves = {
        (row["label"], v): [run(0.8), run(0.5, range(0, 1000, 50)), run(0.0)]
        for row in FULL_SWEEP["rows"]
        for v in row["values"]
    }
    curves[("BN (exploration)", 0.5)] = []  # a cell without runs still gets its panel
    paths = report.learning_curve_figures(FULL_SWEEP, curves, tmp_path)
    assert [p.name for p in paths] == ["fig_6_6.png", "fig_6_7.png", "fig_6_8.png", "fig_6_9.png", "fig_6_10.png"]
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000
    only_as = report.learning_curve_figures({"rows": FULL_SWEEP["rows"][3:4]}, curves, tmp_path / "as")
    assert [p.name for p in only_as] == ["fig_6_8.png"]


# -- MLflow ----------------------------------------------------------------------------------------


def test_collect_reads_finished_runs_by_run_key(tmp_path):
    uri = default_tracking_uri(tmp_path)
    client = MlflowClient(uri)
    experiment_id = client.create_experiment("htd3_grid")
    client.create_run(experiment_id, run_name="sweep parent")  # no run_key: ignored

    def log(key, history, status, start_time=1000):
        run = client.create_run(experiment_id, start_time=start_time, tags={"run_key": key, "seed": key[-1]})
        for step, value in history:
            client.log_metric(run.info.run_id, "eval/success", value, step=step, timestamp=start_time + step)
            client.log_metric(run.info.run_id, "eval/success_final", 1.0, step=step, timestamp=start_time + step)
        client.set_terminated(run.info.run_id, status)
        return run.info.run_id

    log("a0", [(0, 0.0), (100, 0.4), (200, 0.8)], "FINISHED")  # 40 %
    log("a1", [(0, 0.1), (100, 0.3)], "FINISHED")  # 20 %
    log("a2", [(0, 0.9), (100, 0.9)], "FAILED")  # not a finished seed
    log("b0", [(0, 0.5), (100, 0.5)], "FINISHED", start_time=1000)  # superseded by the later finished run
    rerun = log("b0", [(0, 0.6), (100, 0.6)], "FINISHED", start_time=5000)
    client.log_metric(rerun, "eval/success", 0.9, step=100, timestamp=9999)  # a resumed re-evaluation: last wins
    log("b1", [(0, 0.2)], "KILLED", start_time=6000)
    log("b1", [(0, 0.3), (50, 0.5)], "FINISHED", start_time=2000)  # an older finished run still counts

    keys = {("A", 1): ["a0", "a1", "a2"], ("B", 1): ["b0", "b1", "never-ran"], ("AS n=1", 1): ["a0"]}
    scores, curves = report.collect(uri, "htd3_grid", keys)
    assert scores[("A", 1)] == pytest.approx([40.0, 20.0])
    assert scores[("B", 1)] == pytest.approx([100 * (0.6 + 0.9) / 2, 100 * (0.3 + 0.5) / 2])
    assert scores[("AS n=1", 1)] == pytest.approx([40.0])  # cells that share runs
    assert curves[("A", 1)][0] == [(0, 0.0), (100, pytest.approx(0.4)), (200, pytest.approx(0.8))]
    assert curves[("B", 1)][0] == [(0, pytest.approx(0.6)), (100, pytest.approx(0.9))]
    final, _ = report.collect(uri, "htd3_grid", keys, metric="eval/success_final")
    assert final[("A", 1)] == [100.0, 100.0]
    with pytest.raises(ValueError, match="no MLflow experiment"):
        report.collect(uri, "nope", keys)


# -- rliable's statistics against hand computations ----------------------------------------------------


def test_interquartile_mean_by_hand():
    estimates = report.interval_estimates([0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0])
    assert estimates["iqm"][0] == pytest.approx(35.0)  # the middle half: (20 + 30 + 40 + 50) / 4
    assert estimates["mean"][0] == pytest.approx(35.0)
    assert report.interval_estimates([0.0, 10.0, 50.0, 100.0])["iqm"][0] == pytest.approx(30.0)  # (10 + 50) / 2
    skewed = report.cell_statistics([0.0, 0.0, 0.0, 90.0])  # one lucky seed moves the mean, not the IQM
    assert skewed["mean"] == pytest.approx(22.5) and skewed["iqm"] == pytest.approx(0.0)
    assert skewed["iqm_ci_low"] <= skewed["iqm"] <= skewed["iqm_ci_high"]
    assert report.interval_estimates([7.0, 7.0, 7.0])["iqm"] == (7.0, 7.0, 7.0)


def test_bootstrap_distribution_by_hand():
    """Two runs scoring 0 and 100: a resample's mean is 0, 50 or 100 with probabilities 1/4, 1/2, 1/4, so the
    95 % percentile CI is [0, 100] and the 40 % one (30 % tails) is [50, 50]."""
    assert report.bootstrap_ci([0.0, 100.0]) == pytest.approx((0.0, 100.0))
    assert report.bootstrap_ci([0.0, 100.0], confidence=0.4) == pytest.approx((50.0, 50.0))
    # a - b with b constant at 50: -50, 0, 50 with the same probabilities
    assert report.difference_ci([0.0, 100.0], [50.0, 50.0]) == pytest.approx((-50.0, 50.0))
    assert report.difference_ci([0.0, 100.0], [50.0, 50.0], confidence=0.4) == pytest.approx((0.0, 0.0))


def test_probability_of_improvement_ci_and_performance_profile_by_hand():
    apart = pair("greater", [80.0, 81.0, 82.0], [10.0, 11.0, 12.0])
    assert (apart["p_improvement"], apart["p_improvement_ci_low"], apart["p_improvement_ci_high"]) == (1.0, 1.0, 1.0)
    mixed = pair("greater", [2.0, 3.0], [1.0, 2.0])
    assert mixed["p_improvement"] == pytest.approx(0.875)  # (1 + 0.5 + 1 + 1) / 4 pairs
    assert 0.0 <= mixed["p_improvement_ci_low"] <= 0.875 <= mixed["p_improvement_ci_high"] <= 1.0
    profile, ci = report.performance_profile([5.0, 40.0, 60.0])
    taus = list(report.PROFILE_TAUS)
    assert [profile[taus.index(t)] for t in (0.0, 10.0, 50.0, 60.0)] == pytest.approx(
        [1.0, 2 / 3, 1 / 3, 0.0]
    )  # runs > tau
    assert ci.shape == (2, len(taus)) and (ci[0] <= profile + 1e-12).all() and (profile <= ci[1] + 1e-12).all()


def test_performance_profile_figure_per_finding(tmp_path):
    sweep = {
        "findings": [
            {
                "id": "F1",
                "claim": "a beats b",
                "kind": "greater",
                "a": {"row": "A", "value": 1},
                "b": {"row": "B", "value": 1},
            },
            {
                "id": "F2",
                "claim": "nothing ran",
                "kind": "greater",
                "a": {"row": "C", "value": 1},
                "b": {"row": "D", "value": 1},
            },
        ]
    }
    paths = report.performance_profile_figures(sweep, {("A", 1): [50.0, 70.0], ("B", 1): [0.0, 20.0]}, tmp_path)
    assert [p.name for p in paths] == ["profile_F1.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and paths[0].stat().st_size > 5000


def test_the_table_says_not_learned_and_shows_the_iqm():
    sweep = {"rows": [{"label": "default (ada-step TD)", "param": "exploration.p_explore", "values": [0.1]}]}
    table = report.build_table(
        sweep, {("default (ada-step TD)", 0.1): [0.0, 5.0, 40.0, 60.0]}, THESIS_CSV, "eval/success"
    )
    row = next(line for line in report.to_markdown(table).splitlines() if line.startswith("| default (ada-step TD) |"))
    assert "(n=4, not learned 2)" in row and "failed" not in row
    assert f"| {table[0]['iqm']:.1f} [" in row and table[0]["iqm"] == pytest.approx(22.5)  # (5 + 40) / 2


def test_saturation_table_counts_seeds_over_half_dead_at_each_episode_count():
    from platform.report.tables.saturation import summary

    def run(fractions, final_return):
        return [{"episodes": e, "dead_tanh_fraction": f, "return": final_return} for e, f in zip((40, 80), fractions)]

    s = summary([run([0.5, 0.49], -5.0), run([0.2, 0.9], -1.0), run([0.0, 0.0], 12.0)], [40, 80], ["return"])
    assert s["saturated"] == {40: "1/3", 80: "1/3"}  # half is saturated, 0.49 is not
    assert s["final"] == "2.00" and s["seeds"] == 3 and s["metric"] == "dead_tanh_fraction"


def test_a_damaged_run_record_is_one_line_naming_it(tmp_path):
    from platform.build import ConfigError
    from platform.report.runs import read_records

    (tmp_path / "0123456789abcdef.json").write_text('{"run_key": "0123456789abcdef", "finished": true}')
    with pytest.raises(ConfigError, match=r"0123456789abcdef.json: damaged run record: 'evaluations'$"):
        read_records([str(tmp_path)])


def test_finished_runs_become_run_records_that_read_back_as_their_evaluations(tmp_path):
    from platform.records import write_records
    from platform.report.runs import read_records, run_record

    for key, finished in (("k0", True), ("k1", False)):
        run_dir = tmp_path / "runs" / key
        run_dir.mkdir(parents=True)
        rows = [{"step": 40, "metrics": {"eval/success": 0.25, "train/success": 0.5}, "time": 1.0}]
        rows.append({"step": 80, "metrics": {"eval/success": 0.5, "eval/return": -2.0}, "time": 2.0})
        (run_dir / "metrics.jsonl").write_text("".join(json.dumps(row) + "\n" for row in rows))
        if finished:
            (run_dir / "finished.json").write_text("{}")
    runs = [SimpleNamespace(key=key, run_dir=tmp_path / "runs" / key) for key in ("k0", "k1")]
    assert write_records(runs, str(tmp_path / "records"), run_record) == 1  # k1 has not finished
    assert sorted(path.name for path in (tmp_path / "records").iterdir()) == ["k0.json"]  # no temporary file left
    assert read_records([str(tmp_path / "records")]) == {
        "k0": [{"episodes": 40, "success": 0.25}, {"episodes": 80, "success": 0.5, "return": -2.0}]
    }
    # a committed run directory is not a folder of them
    assert write_records(runs, str(tmp_path / "runs" / "k0"), run_record) == 0


def test_a_peer_row_sits_after_the_row_it_names_with_the_same_columns(tmp_path):
    from platform.report.tables.saturation import peers_table

    curve = [{"episodes": 40, "dead_tanh_fraction": 0.0, "return": 3.0}]
    (tmp_path / "seed0.json").write_text(json.dumps({"finished": True, "curve": curve}))
    (tmp_path / "seed1.json").write_text(json.dumps({"finished": False, "curve": curve}))
    sweep = {"rows": [{"label": "w: a"}, {"label": "w: b", "note": "why"}, {"label": "other"}]}
    spec = {"rows": ["w: "], "episodes": [40], "final": ["return"]}
    spec["peers"] = [{"label": "peer", "after": "w: a", "curves": str(tmp_path)}]
    runs = {("w: a", ""): [[{"episodes": 40, "dead_tanh_fraction": 1.0, "return": -1.0}]], ("w: b", ""): []}
    runs[("other", "")] = []
    lines = peers_table(sweep, spec, runs, {("w: a", ""): 1, ("w: b", ""): 2, ("other", ""): 1})
    assert lines[2:] == [
        "| a | 1 | 1/1 | -1.00 | dead_tanh_fraction |  |",
        "| peer | 1 of 2 | 0/1 | 3.00 | dead_tanh_fraction |  |",  # seed1 has not finished
        "| b | 0 of 2 | - | - | - | why |",
    ]


def test_a_studys_tables_read_mlflow_first_then_its_committed_records(tmp_path):
    """A real MLflow store holds one finished run (k0) and a failed one (k1); k1's and k2's committed records
    fill in: k1's record says finished, k2's that it did not."""
    uri = default_tracking_uri(tmp_path)
    client = MlflowClient(uri)
    run = client.create_run(client.create_experiment("study"), tags={"run_key": "k0"})
    for step, dead in ((40, 1.0), (80, 0.0)):
        client.log_metric(run.info.run_id, "eval/dead_tanh_fraction", dead, step=step)
        client.log_metric(run.info.run_id, "eval/return", 2.0, step=step)
    client.set_terminated(run.info.run_id, "FINISHED")
    failed = client.create_run(client.get_experiment_by_name("study").experiment_id, tags={"run_key": "k1"})
    client.set_terminated(failed.info.run_id, "FAILED")
    for key, finished in (("k1", True), ("k2", False)):
        evaluations = [{"episodes": 40, "dead_tanh_fraction": 0.0, "return": 4.0}, {"episodes": 80, "return": 6.0}]
        record = {"run_key": key, "finished": finished, "evaluations": evaluations}
        (tmp_path / f"{key}.json").write_text(json.dumps(record))
    sweep = {"name": "study", "metric": "eval/success", "rows": [{"label": "r", "overrides": []}]}
    sweep["tables"] = [{"kind": "saturation", "title": "T", "episodes": [40, 80], "final": ["return"]}]
    text = report.extra_tables(sweep, uri, {("r", ""): ["k0", "k1", "k2"]}, report.read_records([str(tmp_path)]))
    assert "| r | 2 of 3 | 1/2 | 0/1 | 4.00 | dead_tanh_fraction |  |" in text.splitlines()


def test_failure_rates_have_exact_binomial_intervals():
    from platform.report.stats import binomial_interval
    from platform.report.tables.failure_rate import failure_rate_table

    # k = n: the lower bound solves p^n = 0.025; k = 0: the upper bound solves (1 - p)^n = 0.025
    assert binomial_interval(8, 8) == pytest.approx((0.025 ** (1 / 8), 1.0))
    assert binomial_interval(0, 8) == pytest.approx((0.0, 1 - 0.025 ** (1 / 8)))
    low, high = binomial_interval(8, 16)
    assert low == pytest.approx(0.2465, abs=1e-4) and high == pytest.approx(0.7535, abs=1e-4)
    with pytest.raises(ValueError):
        binomial_interval(3, 2)

    def run(success: float, dead: list[float]) -> list[dict]:
        return [{"episodes": 80 * (i + 1), "success": success, "dead_tanh_fraction": d} for i, d in enumerate(dead)]

    runs = [run(0.05, [0.0, 1.0, 1.0]), run(0.10, [1.0, 0.2, 0.0]), run(0.60, [0.0, 0.0, 0.0])]
    sweep = {"rows": [{"label": "default"}]}
    spec = {"rows": ["default"], "thesis": {"default": "45-50 %"}}
    lines = failure_rate_table(sweep, spec, {("default", 0.1): runs}, {("default", 0.1): 4})
    # failed: success <= 10 % (2 of 3); stuck: saturated from some evaluation to the last (the first run only)
    assert lines[2] == "| default | 3 of 4 | 2/3 = 67 % [9, 99] | 1/3 = 33 % [1, 91] | 45-50 % |"
