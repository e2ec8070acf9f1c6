"""Chapter 5's offline experiment (section 5.3, Fig. 5.2): Algorithm 5.1's error statistics, Algorithm 5.2's grid,
the V measures and verdicts on hand-made curves, and the Fig. 5.2 smoke sweep through the CLI (status, report)."""

import json
from platform.families.binocular_offline_report import curve_measures, finding, sharpness
from platform.families.binocular_offline_train import (
    ControlledSet,
    error_grid,
    evaluation_set,
    training_parameters,
    v_curves,
)
from platform.verdict import share_verdict

import numpy as np
import pytest
import torch

from components.envs.binocular.homography import HomographyRenderer
from components.envs.binocular.world import BinocularSpec
from conftest import killed_run, metrics_of, resume_killed_run

pytestmark = pytest.mark.usefixtures("one_thread")
TINY_RUN = [
    "samples=32",
    "batch_size=8",
    "env.procedural_textures=2",
    "test_errors.low=-4",
    "test_errors.high=4",
    "test_errors.step=2",
]


def test_training_errors_are_drawn_from_a_zero_mean_gaussian_of_std_sigma():
    n = 40_000
    errors, distances, textures = training_parameters(n, 2.0, (0.5, 5.0), 7, torch.Generator().manual_seed(0))
    # mean within 4 standard errors (2 / sqrt(n) = 0.01), std within 2 %
    assert abs(errors.mean().item()) < 0.04 and errors.std().item() == pytest.approx(2.0, rel=0.02)
    assert (
        0.5 <= distances.min() and distances.max() <= 5.0 and distances.mean().item() == pytest.approx(2.75, abs=0.03)
    )
    assert set(textures.tolist()) == set(range(7))
    zero, _, _ = training_parameters(100, 0.0, (0.5, 5.0), 7, torch.Generator().manual_seed(0))
    assert torch.equal(zero.abs(), torch.zeros(100, dtype=torch.float64))  # sigma = 0: every error exactly 0


def test_the_error_grid_runs_from_e_min_to_e_max_by_e_step():
    assert error_grid(-16.0, 16.0, 1.0).tolist() == [float(e) for e in range(-16, 17)]
    assert error_grid(-1.0, 1.0, 0.5).tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0]


def test_the_test_set_holds_every_grid_error_with_every_texture():
    spec = BinocularSpec(texture_size=64, procedural_textures=0)
    bank = torch.randint(0, 256, (3, 3, 64, 64), dtype=torch.uint8, generator=torch.Generator().manual_seed(0))
    renderer = HomographyRenderer(spec, bank)
    grid = error_grid(-2.0, 2.0, 2.0)
    test = evaluation_set(renderer, spec, "pan", grid, 2.5, 3, magno=True)
    assert test.errors.tolist() == [-2.0] * 3 + [0.0] * 3 + [2.0] * 3  # error-major, one view per texture
    assert test.images.dtype == torch.uint8 and test.images.shape == (9, 2, 2, 3, 32, 32)
    moved = (test.images.int() - test.previous.int()).abs().flatten(1).amax(1)
    assert moved[3:6].tolist() == [0, 0, 0] and bool((moved[:3] > 0).all() and (moved[6:] > 0).all())
    parvo = evaluation_set(renderer, spec, "vergence", grid, 2.5, 3, magno=False)
    assert parvo.previous is None and len(parvo.inputs(torch.arange(2), torch.device("cpu"))) == 1
    assert isinstance(parvo, ControlledSet)


def test_v_curves_average_over_textures_per_error():
    # 2 errors x 2 textures, (l_fine, l_coarse) per view, error-major
    losses = torch.tensor([[1.0, 3.0], [3.0, 5.0], [2.0, 2.0], [4.0, 4.0]])
    curves = v_curves(losses, errors=2, textures=2)
    assert curves["l_fine"] == [2.0, 3.0] and curves["l_coarse"] == [4.0, 3.0] and curves["l"] == [3.0, 3.0]
    assert curves["l_fine_per_texture"] == [[1.0, 3.0], [2.0, 4.0]]


def test_v_measures_on_hand_made_curves():
    errors = [float(e) for e in range(-4, 5)]
    v = [1 + 0.1 * abs(e) for e in errors]
    # ends 1.4: depth 0.4; halfway level 1.2, crossed at -2 and +2; sharpness at 2: (1.2 - 1) / 1
    assert curve_measures(errors, v) == pytest.approx({"argmin": 0, "minimum": 1, "end_depth": 0.4, "half_width": 2})
    assert sharpness(errors, v, 2.0) == pytest.approx(0.2)
    shifted = [1 + 0.1 * abs(e - 1) for e in errors]  # ends 1.5 and 1.3: level 1.2 at -1 and 3
    assert curve_measures(errors, shifted) == pytest.approx(
        {"argmin": 1, "minimum": 1, "end_depth": 0.3, "half_width": 2}
    )
    saturating = [min(1 + 0.2 * abs(e), 1.4) for e in errors]  # level 1.2 at +-1
    assert curve_measures(errors, saturating)["half_width"] == pytest.approx(1.0)


def test_share_verdicts():
    assert share_verdict(3, 4, 0.75) == "holds" and share_verdict(2, 4, 0.75) == "inconclusive"
    assert share_verdict(1, 4, 0.75) == "contradicted" and share_verdict(0, 0, 0.75) == "no runs"


def test_findings_on_hand_made_curves():
    errors = [float(e) for e in range(-4, 5)]

    def curves(fine_slope: float, coarse_slope: float, cap: float = 9.0, centre: float = 0.0) -> dict:
        fine = [min(1 + fine_slope * abs(e - centre), cap) for e in errors]
        coarse = [1 + coarse_slope * abs(e - centre) for e in errors]
        return {"errors": errors, "l_fine": fine, "l_coarse": coarse, "l": list((np.array(fine) + coarse) / 2)}

    centred = {"kind": "v_centred", "losses": ["l_fine", "l"], "tolerance": 1.0, "depth": 0.05, "share": 0.75}
    assert finding(centred, {("vergence", 0.0): curves(0.2, 0.1)})["verdict"] == "holds"
    off = {("vergence", 0.0): curves(0.2, 0.1, centre=3.0)}  # the minimum at 3 px
    assert finding(centred, off)["verdict"] == "contradicted"
    flat = {("vergence", 0.0): curves(0.001, 0.001)}  # ends 0.4 % above the minimum: no V
    assert finding(centred, flat)["verdict"] == "contradicted"

    sharper = {"kind": "sharper_as_sigma_falls", "loss": "l", "at": 2.0, "max_correlation": -0.8, "share": 0.75}
    falling = {("pan", s): curves(0.3 - 0.1 * i, 0.1) for i, s in enumerate((0.0, 1.0, 2.0))}
    assert finding(sharper, falling)["verdict"] == "holds"
    rising = {("pan", s): curves(0.1 + 0.1 * i, 0.1) for i, s in enumerate((0.0, 1.0, 2.0))}
    assert finding(sharper, rising)["verdict"] == "contradicted"

    scales = {"kind": "fine_sharper_coarse_wider", "at": 1.0, "share": 0.75}
    assert finding(scales, {("tilt", 0.0): curves(0.2, 0.05, cap=1.4)})["verdict"] == "holds"  # widths 1 and 2
    assert finding(scales, {("tilt", 0.0): curves(0.05, 0.2)})["verdict"] == "contradicted"


@pytest.mark.e2e
def test_a_run_killed_after_a_checkpoint_resumes_to_the_uninterrupted_numbers(tmp_path):
    args = ["binocular_offline", "joint=pan", "batches=60", "log_every=2", "checkpoint_every=2", *TINY_RUN]
    whole_dir, run_dir = killed_run(args, tmp_path, "binocular_offline")
    resume_killed_run(args, tmp_path)
    assert metrics_of(run_dir) == metrics_of(whole_dir)
    curves = [json.loads((d / "finished.json").read_text())["curves"] for d in (run_dir, whole_dir)]
    assert curves[0] == curves[1]


@pytest.mark.e2e
def test_fig_5_2_smoke_sweep_status_and_report(tmp_path, smoke_sweep):
    client, runs = smoke_sweep("ch5_fig_5_2_smoke", 4)
    assert {(r.data.tags["joint"], r.data.tags["sigma"]) for r in runs} == {
        (j, s) for j in ("vergence", "pan") for s in ("0", "4")
    }
    history = client.get_metric_history(runs[0].info.run_id, "train/l")
    assert [m.step for m in history] == [2, 4]  # one point per log_every=2 batches
    assert "test/l_fine_argmin" in runs[0].data.metrics
    finished = json.loads(next((tmp_path / "runs" / "ch5_fig_5_2_smoke").rglob("finished.json")).read_text())
    assert finished["curves"]["errors"] == [-4.0, -2.0, 0.0, 2.0, 4.0]
    assert np.array(finished["curves"]["l_fine_per_texture"]).shape == (5, finished["textures"])
    report = tmp_path / "runs" / "ch5_fig_5_2_smoke" / "report"
    findings = (report / "findings.md").read_text()
    assert "Runs finished: 4 of 4" in findings and all(f"| {f} |" in findings for f in ("F1", "F2", "F3"))
    assert (report / "fig_5_2.png").stat().st_size > 10_000
