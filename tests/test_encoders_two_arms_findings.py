"""The two-arm findings' rules (platform/families/encoders_two_arms_report.py) on hand-made results."""

from platform.config import ConfigError
from platform.families.encoders_two_arms_report import evaluate, per_panel

import pytest

# (arch, panel) -> (seed, d_z) -> result: two repetitions at d_z 2 and 8
RESULTS = {
    ("A", "p"): {
        (0, 2): {"r_vel_l": 0.95, "r_pos_r": 0.9, "r_pos_l": 1.0},
        (1, 2): {"r_vel_l": 0.99, "r_pos_r": 0.8, "r_pos_l": 1.0},
        (0, 8): {"r_vel_l": 0.92, "r_pos_r": 0.3, "r_pos_l": 0.2},  # r_pos_l below r_pos_r in seed 0 ...
        (1, 8): {"r_vel_l": 0.85, "r_pos_r": 0.3, "r_pos_l": 0.5},  # ... not in seed 1; r_vel_l mean 0.885
    },
}


def finding(**keys) -> dict:
    return {"id": "F", "claim": "c", **keys}


def test_a_bound_holds_where_the_mean_meets_it_at_every_judged_d_z():
    judged = evaluate(finding(kind="readout_bound", architectures=["A"], metric="r_vel_l", above=0.88), RESULTS)
    assert judged["verdict"] == "holds"  # means 0.97 and 0.885, both above 0.88
    assert "met at 2/2 d_z" in judged["reason"] and "8: +0.005" in judged["reason"]


def test_a_bound_broken_by_every_repetition_is_contradicted_and_by_the_mean_only_inconclusive():
    broken = finding(kind="readout_bound", architectures=["A"], metric="r_pos_r", below=0.5)
    assert evaluate(broken, RESULTS)["verdict"] == "contradicted"  # d_z = 2: 0.9 and 0.8, both above 0.5
    assert evaluate({**broken, "d_z_min": 8}, RESULTS)["verdict"] == "holds"  # d_z = 2 is not judged
    # mean 0.885 is not above 0.9, but seed 0's 0.92 is
    edge = finding(kind="readout_bound", architectures=["A"], metric="r_vel_l", above=0.9, d_z_min=8)
    assert evaluate(edge, RESULTS)["verdict"] == "inconclusive"


def test_an_order_is_judged_on_the_difference_of_the_means():
    order = finding(kind="readout_order", architectures=["A"], lower="r_pos_r", higher="r_pos_l")
    # d_z = 2: 0.85 < 1.0; d_z = 8: 0.3 against 0.35 in the mean, though seed 0 reverses it
    assert evaluate(order, RESULTS)["verdict"] == "holds"
    reversed_order = finding(kind="readout_order", architectures=["A"], lower="r_pos_l", higher="r_pos_r")
    assert evaluate(reversed_order, RESULTS)["verdict"] == "contradicted"  # d_z = 2: 1.0 > 0.85 in both seeds


def test_no_run_of_the_finding_unknown_kinds_and_one_verdict_per_panel():
    assert evaluate(finding(kind="readout_order", architectures=["C"], lower="a", higher="b"), RESULTS)["verdict"] == (
        "no runs"
    )
    with pytest.raises(ConfigError, match=r"^findings\.F\.kind: unknown 'readout_max'"):
        evaluate(finding(kind="readout_max", architectures=["A"]), RESULTS)
    results = {**RESULTS, ("A", "q"): RESULTS[("A", "p")]}
    rows = per_panel(
        finding(kind="readout_bound", architectures=["A"], metric="r_vel_l", above=0.88), ["p", "q"], results
    )
    assert [row["id"] for row in rows] == ["F (p)", "F (q)"] and {row["verdict"] for row in rows} == {"holds"}
