"""A run key means one computation: what changes the numbers without being in the key (torch's thread count) is
recorded in the checkpoint and in finished.json, and a resume or a finished run under another value is refused in
one line unless `resume=force`. And every resume names the file it loaded and the episode it went on from."""

import json
import os
import signal
import subprocess
import time

import pytest
import torch
from mlflow import MlflowClient

from conftest import ROOT, SMOKE

pytestmark = pytest.mark.e2e  # the real CLI, killed and resumed

RUN = [*SMOKE, "tracking.experiment=identity", "tracking.video_episodes=0", "threads=2"]  # the default threads


def killed_after_two_checkpoints(cli, run_dir) -> int:
    """Start the run at threads=2 and SIGKILL it once its round-2 checkpoint exists (checkpoint.previous.pt then
    holds round 0's); the episodes of that checkpoint."""
    process = subprocess.Popen(
        cli(*RUN), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 300
    while time.time() < deadline and process.poll() is None:
        checkpoint = run_dir() / "checkpoint.pt" if run_dir() else None
        if checkpoint and checkpoint.exists():
            try:
                if torch.load(checkpoint, weights_only=False)["counters"]["round"] >= 2:
                    break
            except (EOFError, RuntimeError):  # caught mid-replace
                pass
        time.sleep(0.05)
    assert process.poll() is None, "the run ended before it could be killed"
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    return torch.load(run_dir() / "checkpoint.pt", weights_only=False)["counters"]["episodes"]


def test_threads_are_recorded_and_another_value_is_refused_unless_forced(tmp_path, cli):
    experiment_dir = tmp_path / "runs" / "identity"

    def run_dir():
        found = sorted(experiment_dir.iterdir()) if experiment_dir.exists() else []
        return found[0] if found else None

    def platform(*overrides):
        return subprocess.run(cli(*RUN, *overrides), cwd=ROOT, capture_output=True, text=True)

    killed_at = killed_after_two_checkpoints(cli, run_dir)
    directory = run_dir()
    assert torch.load(directory / "checkpoint.pt", weights_only=False)["computation"] == {
        "threads": 2,
        "env.num_threads": None,
    }
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    (killed,) = client.search_runs([client.get_experiment_by_name("identity").experiment_id])

    # Resumed at another thread count: one line naming the checkpoint and both values, exit 2, nothing started.
    refused = platform("threads=1")
    assert refused.returncode == 2, refused.stderr[-2000:]
    (line,) = refused.stderr.strip().splitlines()
    assert f"{directory / 'checkpoint.pt'} was computed with threads=2, and this command has threads=1" in line
    assert "resume=force" in line
    assert len(client.search_runs([killed.info.experiment_id])) == 1

    # A truncated latest checkpoint: the resume says it loaded the previous one, and at which episode.
    previous = torch.load(directory / "checkpoint.previous.pt", weights_only=False)["counters"]
    assert previous["episodes"] < killed_at
    latest = (directory / "checkpoint.pt").read_bytes()
    (directory / "checkpoint.pt").write_bytes(latest[: len(latest) // 2])
    forced = platform("threads=1", "resume=force")
    assert forced.returncode == 0, forced.stderr[-2000:]
    resumed = f"resumed from {directory / 'checkpoint.previous.pt'} at {previous['episodes']} episodes"
    assert f"{resumed} (round {previous['round']})" in forced.stdout
    assert f"resume: {directory / 'checkpoint.previous.pt'} was computed with threads=2" in forced.stdout
    assert "resumed from " + str(directory / "checkpoint.pt") not in forced.stdout
    finished = json.loads((directory / "finished.json").read_text())
    assert finished["computation"] == {"threads": 1, "env.num_threads": None}
    assert "threads=2" in finished["computation_forced"]
    assert finished["mlflow_run_id"] == killed.info.run_id  # the same MLflow run, resumed

    # The finished run, asked for at another thread count: refused in one line; at its own, skipped.
    again = platform()  # threads=2
    assert again.returncode == 2
    (line,) = again.stderr.strip().splitlines()
    assert "finished with threads=1, and this command has threads=2" in line and "resume=force" in line
    same = platform("threads=1")
    assert same.returncode == 0 and "already finished" in same.stdout
    taken = platform("resume=force")
    assert taken.returncode == 0 and "resume=force: taking the finished run as it is" in taken.stdout
    assert len(client.search_runs([killed.info.experiment_id])) == 1
