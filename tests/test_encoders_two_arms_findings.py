"""The two-arm findings' rules (platform/families/encoders_two_arms_report.py) on hand-made results."""

from platform.config import ConfigError
from platform.families.encoders_two_arms_report import READOUT_STYLE, evaluate, per_panel, size_curve

import pytest
from PIL import Image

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


def test_the_size_curve_has_a_row_per_scene_so_z_scored_frames_are_not_drawn_as_more_frames(tmp_path):
    """Two panels of 2000 frames, one z-scored: the same size in two scenes, so two rows of one point each."""
    cell = {(0, 8): {f"r_{name}": 0.5 for name in READOUT_STYLE}}
    results = {("A", "500"): cell, ("A", "2000"): cell, ("A", "2000 z"): cell}
    sizes = {"500": 500, "2000": 2000, "2000 z": 2000}
    camera = (1.7, 0.95, 45.0)
    one_scene = size_curve(results, sizes, dict.fromkeys(sizes, (*camera, False)), ["A"], tmp_path / "one.png")
    scenes = {"500": (*camera, False), "2000": (*camera, False), "2000 z": (*camera, True)}
    two_scenes = size_curve(results, sizes, scenes, ["A"], tmp_path / "two.png")
    one_height, two_height = Image.open(one_scene).size[1], Image.open(two_scenes).size[1]
    assert two_height == 2 * one_height  # 3.2 inches a row
