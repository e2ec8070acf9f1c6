"""Chapter 3's encoders: the data generator's statistics, the loss reductions, the readout measure, grouped
training equal to one-at-a-time training, learning with teeth, config errors, and the smoke sweeps."""

import subprocess
from platform import families
from platform.build import ConfigError
from platform.families.encoders import components, compose_job, expand, report, run_job
from platform.sweep import load_sweep

import pytest
import torch
from mlflow import MlflowClient

from components.encoders.architectures import cross_modality, joint_encoding
from components.encoders.synthetic import synthetic
from components.encoders.training import adam, batch_loss, readout_error, train_and_read_out
from conftest import ROOT

pytestmark = pytest.mark.usefixtures("one_thread")


def test_views_have_zero_mean_unit_variance_and_share_x_m():
    spec = synthetic(n=3, d_m=2, d_e=3, k=10, train_size=20000, test_size=2000, stats_size=100000)
    data = spec.sample(0)
    y = data.train.y
    assert y.shape == (20000, 3 * 50)
    assert y.mean(dim=0).abs().max() < 0.05  # each component, on a sample other than the one mu was estimated on
    assert (y.var(dim=0) - 1).abs().max() < 0.06
    # eq. 3.3 by hand for modality 1: x_1 = x_{e,1} ⊕ x_m through C_1's three layers
    w, b = data.construction.weights, data.construction.biases
    x_1 = torch.cat([data.test.x_e[:, 1], data.test.x_m], dim=1)
    h = torch.relu(torch.relu(x_1 @ w[0][1] + b[0][1]) @ w[1][1] + b[1][1]) @ w[2][1] + b[2][1]
    torch.testing.assert_close(data.test.y[:, 50:100], (h - data.mu[1]) / data.sigma[1], rtol=1e-4, atol=1e-4)
    # x_m is the same in every modality's x_i (B's target x = x_0 ⊕ x_1 ⊕ x_2, each x_i = x_{e,i} ⊕ x_m)
    x = data.test.x.reshape(-1, 3, 5)
    for i in range(3):
        torch.testing.assert_close(x[:, i, 3:], data.test.x_m)
        torch.testing.assert_close(x[:, i, :3], data.test.x_e[:, i])
    # fixed by the seed; train and test are different samples
    torch.testing.assert_close(synthetic(n=3, d_m=2, d_e=3, train_size=20000, test_size=2000).sample(0).train.y, y)
    assert not torch.equal(spec.sample(1).train.y[:10], y[:10])
    assert not torch.equal(data.test.x_m[:10], data.train.x_m[:10])


def test_losses_are_averaged_over_components_and_summed_over_the_batch():
    prediction = torch.zeros(2, 2, 2)
    target = torch.tensor([[[1.0, 2.0], [3.0, 4.0]], [[1.0, 1.0], [0.0, 2.0]]])
    # member 0: (1 + 4)/2 + (9 + 16)/2 = 15; member 1: (1 + 1)/2 + (0 + 4)/2 = 3
    assert batch_loss(prediction, target).item() == pytest.approx(18.0)
    # member 0 has one true output: 1 + 9; member 1 both: 3
    assert batch_loss(prediction, target, sizes=[1, 2]).item() == pytest.approx(13.0)


def test_readout_error_of_a_perfect_and_of_a_constant_predictor():
    x = torch.randn(20000, 4, generator=torch.Generator().manual_seed(0))
    assert readout_error(x, x).item() == 0.0
    assert readout_error(torch.zeros_like(x), x).item() == pytest.approx(1.0, abs=0.03)  # a constant guess scores 1
    assert readout_error(torch.zeros(1, 2, 1), torch.tensor([[[1.0], [3.0]]])).tolist() == [5.0]


TINY = dict(n=2, d_m=4, d_e=4, train_size=500, test_size=200, stats_size=2000)


@pytest.mark.parametrize("architecture", [joint_encoding, cross_modality])  # B differs from A only in its target
def test_a_member_trained_in_a_group_equals_the_member_trained_alone(architecture):
    spec, schedule = synthetic(**TINY), adam(batches=8, batch_size=16)
    alone = train_and_read_out(spec, architecture(), [], [], schedule, members=[(1, 5)])[(1, 5)]
    grouped = train_and_read_out(spec, architecture(), [], [], schedule, members=[(0, 9), (1, 5), (1, 2)])[(1, 5)]
    assert grouped == pytest.approx(alone, rel=1e-4, abs=1e-5)


def test_above_d_min_a_recovers_x_m_and_c_strips_the_exclusive_data():
    """d_z = 16 >= d_min = 12. A keeps x_m (a broken encoder, a code that ignores y, would score ~1); C, whose
    input holds only what each modality predicts of the others, keeps x_m and loses x_e."""
    spec, schedule = synthetic(n=2, d_m=4, d_e=4, train_size=3000, test_size=1000, stats_size=20000), adam(batches=60)
    a = train_and_read_out(spec, joint_encoding(), [0], [16], schedule)[(0, 16)]
    assert a["r_m"] < 0.3 and a["r_m"] < a["r_e"]
    c = train_and_read_out(spec, cross_modality(), [0], [16], schedule)[(0, 16)]
    assert c["r_m"] < 0.4 and c["r_e"] > 0.8


def test_bad_encoder_config_is_one_line_naming_the_key():
    with pytest.raises(ConfigError, match=r"^encoders_data\.d_e: expected an int >= 1, got 0"):
        components(compose_job(["encoders_data.d_e=0"]))
    with pytest.raises(ConfigError, match=r"^encoders_arch\.name: unknown encoder_arch 'D'"):
        components(compose_job(["encoders_arch.name=D"]))
    with pytest.raises(ConfigError, match=r"^encoders_training\.momentum: not a parameter"):
        components(compose_job(["+encoders_training.momentum=0.9"]))
    with pytest.raises(ConfigError, match=r"^d_z: expected a list of ints >= 1"):
        components(compose_job(["d_z=[0,3]"]))
    with pytest.raises(ConfigError, match=r"^sweep\.family: unknown family 'nope'"):
        families.get("nope")


def test_fig_3_4_sweep_expands_to_one_job_per_architecture_and_panel():
    sweep = load_sweep("ch3_fig_3_4")
    jobs = expand(sweep, [])
    assert [(j.arch, j.panel) for j in jobs][:4] == [
        ("A", "d_e=4"),
        ("B", "d_e=4"),
        ("C", "d_e=4"),
        ("A", "d_e=10"),
    ] and len(jobs) == 12
    assert len({j.key for j in jobs}) == 12
    assert {j.cfg.encoders_data.d_e for j in jobs} == {4, 10, 16, 22}
    # d_z reaches past every panel's d_min = d_m + n d_e with room
    assert max(sweep["d_z"]) > max(components(j.cfg)[0].d_min for j in jobs) * 1.2


def test_the_report_from_committed_records_is_the_report_from_the_run_directories(tmp_path, tracking_store):
    """A sweep with `records:` writes each finished job's record when it reports, and a clone that has only those
    records (no run directory) reports the same table and verdicts."""
    sweep = load_sweep("ch3_fig_3_4_smoke") | {"records": [str(tmp_path / "records")]}
    overrides = [f"output_dir={tmp_path / 'runs'}", f"tracking.uri={tracking_store}"]
    for job in expand(sweep, overrides)[:3]:  # the d_e = 4 panel: A, B, C
        run_job(job.cfg)
    from_runs = (report(sweep, overrides)["findings.md"]).read_text()
    assert len(list((tmp_path / "records").glob("*.json"))) == 3
    (tmp_path / "runs" / sweep["name"]).rename(tmp_path / "elsewhere")  # the run directories are not on this clone
    from_records = (report(sweep, overrides)["findings.md"]).read_text()
    assert from_records == from_runs and "| A | d_e=4 | 8 |" in from_records


@pytest.mark.slow
@pytest.mark.e2e
@pytest.mark.parametrize("name", ["ch3_fig_3_4_smoke", "ch3_fig_3_5_smoke"])
def test_smoke_sweep_runs_through_the_cli_and_mlflow(tmp_path, name, cli, run_cli, tracking_uri):
    workers = 2 if name == "ch3_fig_3_5_smoke" else 1  # two at once: each job in a worker process of its own
    first = run_cli(f"sweep={name}", f"launcher.workers={workers}")
    assert f"6 runs, 0 finished, 6 to run, {workers} at once" in first.stdout
    client = MlflowClient(tracking_uri)
    experiment = client.get_experiment_by_name(name)
    runs = client.search_runs([experiment.experiment_id])
    children = [r for r in runs if r.data.tags.get("kind") != "sweep"]
    parent = [r for r in runs if r.data.tags.get("kind") == "sweep"]
    assert len(children) == 6 and len(parent) == 1
    assert all(
        r.data.tags["mlflow.parentRunId"] == parent[0].info.run_id and r.info.status == "FINISHED" for r in children
    )
    history = client.get_metric_history(children[0].info.run_id, "r_m/seed1")
    assert sorted(m.step for m in history) == [1, 8]  # step = d_z
    report_dir = tmp_path / "runs" / name / "_report"
    assert (report_dir / f"{load_sweep(name)['figure']}.png").stat().st_size > 10000
    findings = (report_dir / "findings.md").read_text()
    assert "| F" in findings and all(
        v in ("holds", "contradicted", "inconclusive")
        for v in [line.split("|")[3].strip() for line in findings.splitlines() if line.startswith("| F")]
    )
    again = subprocess.run(cli("status", f"sweep={name}"), cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0 and "0 of 6 runs left" in again.stdout, again.stderr[-2000:]
