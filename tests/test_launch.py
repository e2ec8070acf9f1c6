"""Parallel runs through the local MLflow server: 4 worker processes at once, and not one metric lost."""

import json
import subprocess

import pytest
from mlflow import MlflowClient

from conftest import ROOT


@pytest.mark.slow
@pytest.mark.e2e
def test_four_parallel_runs_lose_no_metric(tmp_path, cli):
    out = subprocess.run(
        cli(
            "sweep=smoke_grid",
            "seeds=2",
            "launcher.workers=4",
            "budget.episodes=8",
            "budget.eval_every_rounds=1",
            "threads=1",
            "env.num_threads=1",
            "tracking.video_episodes=0",  # metrics are the point here, not the closing videos (seconds each)
        ),
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert "6 runs, 0 finished, 6 to run, 4 worker(s)" in out.stdout
    assert "run(s) failed" not in out.stdout
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment = client.get_experiment_by_name("smoke_grid")
    children = [r for r in client.search_runs([experiment.experiment_id]) if r.data.tags.get("kind") != "sweep"]
    assert len(children) == 6 and all(r.info.status == "FINISHED" for r in children)
    for child in children:
        run_dir = tmp_path / "runs" / "smoke_grid" / child.data.tags["run_key"]
        logged: dict[str, list] = {}
        for record in map(json.loads, (run_dir / "metrics.jsonl").read_text().splitlines()):
            for key, value in record["metrics"].items():
                logged.setdefault(key, []).append((record["step"], pytest.approx(value, rel=1e-6)))
        assert len(logged) >= 15
        for key, points in logged.items():
            stored = sorted((m.step, m.value) for m in client.get_metric_history(child.info.run_id, key))
            assert stored == sorted(points, key=lambda p: p[0]), (child.data.tags["run_key"], key)
