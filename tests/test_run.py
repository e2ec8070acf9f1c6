"""Whole runs through the real CLI: real MuJoCo, a real MLflow SQLite store, real subprocesses and kills."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import torch

from conftest import ROOT, SMOKE, platform_command

pytestmark = pytest.mark.e2e  # every test here runs the real CLI in subprocesses


def smoke(*overrides, experiment="test"):
    """The arguments of a smoke run in `experiment`, without the closing video (seconds of rendering a run) but
    where a test films it."""
    return [*SMOKE, f"tracking.experiment={experiment}", "tracking.video_episodes=0", *overrides]


def deterministic_records(run_dir: Path):
    """metrics.jsonl without wall-clock quantities (timestamps, steps/s)."""
    records = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    return [(r["step"], r["metrics"]) for r in records if not any(k.startswith("speed/") for k in r["metrics"])]


def mlflow_history(tmp_path, run_id, key):
    from mlflow import MlflowClient

    return [(m.step, m.value) for m in MlflowClient(f"sqlite:///{tmp_path}/mlflow.db").get_metric_history(run_id, key)]


def test_smoke_run_logs_config_curves_and_artifacts(tmp_path, run_cli, run_dirs):
    filmed = smoke("tracking.video_episodes=2")
    out = run_cli(*filmed)
    (run_dir,) = run_dirs("test")
    summary = json.loads((run_dir / "finished.json").read_text())
    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    run = client.get_run(summary["mlflow_run_id"])
    assert run.info.status == "FINISHED"
    assert run.data.params["agent.gamma"] == "0.965" and run.data.params["exploration.p_explore"] == "0.1"
    assert {"run_key", "git_commit", "git_dirty", "host", "preset"} <= set(run.data.tags)
    assert run.data.tags["run_key"] == run_dir.name and run.data.tags["preset"] == "thesis"
    for key in (
        "eval/success",
        "eval/success_final",
        "eval/return",
        "train/critic_loss",
        "train/actor_loss",
        "train/mean_q",
        "train/explore_fraction",
        "speed/env_steps_per_s",
        "speed/updates_per_s",
    ):
        assert key in run.data.metrics, key
    assert [step for step, _ in mlflow_history(tmp_path, run.info.run_id, "eval/success")] == [0, 8, 16, 24]
    artifacts = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert {"config.yaml", "learning_curve.png", "final_agent.pt"} <= artifacts
    # What a user sees: the run's name, the table's number as a running value, the video, the closing lines.
    assert run.info.run_name == "td3 ada_step arm_buttons seed0"
    successes = [value for _, value in mlflow_history(tmp_path, run.info.run_id, "eval/success")]
    running = [100 * sum(successes[: i + 1]) / (i + 1) for i in range(len(successes))]
    assert mlflow_history(tmp_path, run.info.run_id, "score/success_mean") == [
        (s, pytest.approx(v)) for s, v in zip([0, 8, 16, 24], running)
    ]
    assert [s for s, _ in mlflow_history(tmp_path, run.info.run_id, "score/success_final_mean")] == [0, 8, 16, 24]
    assert summary["score/success_mean"] == pytest.approx(running[-1])
    assert {"cpu_model", "torch_version", "mujoco_version", "dm_control_version", "threads"} <= set(run.data.tags)
    assert "evaluation.mp4" in artifacts and (run_dir / "evaluation.mp4").stat().st_size > 10000
    last = out.stdout.strip().splitlines()[-3:]
    assert last[0].startswith(f"score: {running[-1]:.1f} % mean success over all evaluations")
    assert last[1] == f"files: {run_dir}/ (learning_curve.png, evaluation.mp4)"
    assert (
        last[2].startswith("MLflow: ")
        and f"ui --backend-store-uri sqlite:///{tmp_path}/mlflow.db, then http://127.0.0.1:5000/#/experiments/{run.info.experiment_id}/runs?workflowType=machine_learning"
        in last[2]
    )
    assert "final_eval/explore_fraction" not in out.stdout and "final_eval/success=" in out.stdout
    for noise in ("OpenGL_accelerate", "attempting to import specified OpenGL backend", "MuJoCo library version"):
        assert noise not in out.stdout + out.stderr
    # Re-running the same command finds the finished run by its key and does not train again.
    again = run_cli(*filmed)
    assert "already finished" in again.stdout
    assert len(client.search_runs([run.info.experiment_id])) == 1


@pytest.fixture(scope="module")
def whole_store(tmp_path_factory) -> Path:
    """One uninterrupted smoke run (its store holds `runs/` and `mlflow.db`), the reference of the tests below that
    run the same config again: made once for them all."""
    store = tmp_path_factory.mktemp("whole")
    out = subprocess.run(platform_command(*smoke(), store=store), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    return store


def test_same_seed_same_run_bit_for_bit(tmp_path, whole_store, run_cli, run_dirs):
    run_cli(*smoke(), store=tmp_path / "b")
    (a,), (b,) = run_dirs("test", store=whole_store), run_dirs("test", store=tmp_path / "b")
    assert a.name == b.name  # same config and seed -> same run key
    assert deterministic_records(a) == deterministic_records(b)
    wa, wb = torch.load(a / "final_agent.pt"), torch.load(b / "final_agent.pt")
    assert all(torch.equal(wa["critic"][k], wb["critic"][k]) for k in wa["critic"])


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path, whole_store, cli, run_cli, run_dirs):
    (whole,) = run_dirs("test", store=whole_store)

    # Start the same run, SIGKILL it once its round-2 checkpoint exists, then run the same command again.
    broken = tmp_path / "broken"
    process = subprocess.Popen(
        cli(*smoke(), store=broken), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
    )
    checkpoint = broken / "runs" / "test" / whole.name / "checkpoint.pt"
    deadline = time.time() + 240
    while time.time() < deadline and process.poll() is None:
        if checkpoint.exists() and torch.load(checkpoint, weights_only=False)["counters"]["round"] >= 2:
            break
        time.sleep(0.05)
    assert process.poll() is None, "the run ended before it could be killed"
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    killed = torch.load(checkpoint, weights_only=False)["counters"]
    assert 2 <= killed["round"] < 6

    run_cli(*smoke(), store=broken)
    (resumed,) = run_dirs("test", store=broken)
    assert deterministic_records(resumed) == deterministic_records(whole)
    summary_whole = json.loads((whole / "finished.json").read_text())
    summary_resumed = json.loads((resumed / "finished.json").read_text())
    # the training time goes on from the killed sitting's, and is what MLflow's run is priced at
    assert 0 < killed["train_seconds"] < summary_resumed["train_seconds"]
    from mlflow import MlflowClient

    tags = MlflowClient(f"sqlite:///{broken}/mlflow.db").get_run(summary_resumed["mlflow_run_id"]).data.tags
    assert float(tags["train_seconds"]) == pytest.approx(summary_resumed["train_seconds"], abs=0.06)
    for key in ("eval/success", "eval/return", "train/critic_loss"):
        assert mlflow_history(broken, summary_resumed["mlflow_run_id"], key) == mlflow_history(
            whole_store, summary_whole["mlflow_run_id"], key
        ), key


def test_extending_a_shorter_run_gives_the_longer_run(tmp_path, run_cli, run_dirs):
    """extend_from: 16 episodes (4 rounds) started from a finished 8-episode run's checkpoint equal a fresh
    16-episode run, in metrics.jsonl and in MLflow, which gets the copied history too."""
    run_cli(*smoke("budget.episodes=8", experiment="short"))
    (short_dir,) = run_dirs("short")
    run_cli(*smoke("budget.episodes=16", experiment="fresh"))
    (fresh_dir,) = run_dirs("fresh")
    out = run_cli(*smoke("budget.episodes=16", f"extend_from={short_dir}", experiment="extended"))
    (extended_dir,) = run_dirs("extended")
    assert extended_dir.name == fresh_dir.name  # the same run, so the same run key
    assert deterministic_records(extended_dir) == deterministic_records(fresh_dir)
    ids = {d: json.loads((d / "finished.json").read_text())["mlflow_run_id"] for d in (fresh_dir, extended_dir)}
    for key in ("eval/success", "eval/return", "train/critic_loss"):
        assert mlflow_history(tmp_path, ids[extended_dir], key) == mlflow_history(tmp_path, ids[fresh_dir], key)
    from mlflow import MlflowClient

    assert (
        MlflowClient(f"sqlite:///{tmp_path}/mlflow.db").get_run(ids[extended_dir]).data.tags["extended_from"]
        == short_dir.name
    )
    assert "run " in out.stdout


def test_extend_from_refuses_another_config_or_a_run_between_evaluations(cli, run_cli, run_dirs):
    run_cli(*smoke("budget.episodes=12", experiment="short"))  # 3 rounds: round 3 is not an evaluation round
    (short_dir,) = run_dirs("short")
    for overrides, message in (
        (["budget.episodes=24"], "not an evaluation round"),
        (["budget.episodes=24", "seed=1"], "another config"),
    ):
        out = subprocess.run(
            cli(*smoke(*overrides, f"extend_from={short_dir}", experiment="long")),
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        assert out.returncode != 0 and message in out.stderr, out.stderr[-2000:]
