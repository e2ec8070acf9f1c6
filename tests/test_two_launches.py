"""A sweep started twice by mistake, both at once, into one new directory: the store is created once, each run is
trained by one of the two launches (it claims the run directory first), and each evaluation is recorded once."""

import json
import re
import subprocess
from collections import Counter

import pytest
from mlflow import MlflowClient

from conftest import ROOT, child_runs

pytestmark = pytest.mark.e2e  # two real sweep processes on one store

# 3 distinct runs (smoke_grid's AS n=1 is its default ada-step row), 2 rounds each, no video
TINY = ["seeds=1", "budget.episodes=8", "tracking.video_episodes=0", "threads=1", "env.num_threads=1"]


def test_two_launches_of_one_sweep_train_each_run_once(tmp_path, cli):
    command = cli("sweep=smoke_grid", *TINY)
    launches = [
        subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)
    ]
    outs = [launch.communicate(timeout=900) for launch in launches]
    for launch, (_, stderr) in zip(launches, outs):
        assert launch.returncode == 0, stderr[-3000:]
        assert "Traceback" not in stderr, stderr[-3000:]
    runs_dir = tmp_path / "runs" / "smoke_grid"
    keys = sorted(d.name for d in runs_dir.iterdir() if not d.name.startswith("_"))
    assert len(keys) == 3
    # Each run started training in exactly one of the two processes; the other said in one line why it did not.
    started = Counter(re.findall(r"^run ([0-9a-f]{16}): \S+  \(MLflow run", "".join(o for o, _ in outs), re.M))
    assert started == Counter(dict.fromkeys(keys, 1)), started
    # A launch that found a run claimed by the other says so in one line, and goes on with the sweep's other runs.
    for line in "".join(o for o, _ in outs).splitlines():
        if "trains it now" in line:
            assert re.fullmatch(r"run [0-9a-f]{16}: process \d+ on \S+ trains it now \(it holds \S+\), .+", line), line
    for key in keys:
        records = [json.loads(line) for line in (runs_dir / key / "metrics.jsonl").read_text().splitlines()]
        evaluations = [r["step"] for r in records if "eval/success" in r["metrics"]]
        assert evaluations == [0, 8], (key, evaluations)
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    children = child_runs(client, "smoke_grid")
    assert sorted(r.data.tags["run_key"] for r in children) == keys
    assert all(r.info.status == "FINISHED" for r in children)
    for child in children:
        assert [m.step for m in client.get_metric_history(child.info.run_id, "eval/success")] == [0, 8]
