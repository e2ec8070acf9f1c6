"""A sweep survives a real SIGKILL of one of its worker processes: re-running the command resumes the killed run from
its checkpoint, in the same MLflow run. A file apart from tests/test_sweep.py: the suite gives each pytest worker
whole files (--dist loadfile), so these minutes run beside that file's sweeps instead of after them."""

import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path
from platform.sweep import expand, load_sweep

import pytest
import torch
from mlflow import MlflowClient

from conftest import ROOT, child_runs


def our_workers(tmp_path: Path) -> dict[int, str]:
    """pid -> run key of each live `platform.worker` process training a run under tmp_path (its config file
    is <tmp_path>/.../_launch/<key>.yaml): other processes on the machine are never candidates."""
    found = {}
    for proc in Path("/proc").iterdir():
        try:
            args = (
                [a.decode() for a in (proc / "cmdline").read_bytes().split(b"\0") if a] if proc.name.isdigit() else []
            )
        except OSError:  # it ended while we looked
            continue
        configs = [a for a in args if a.endswith(".yaml") and a.startswith(str(tmp_path))]
        if "platform.worker" in args and configs:
            found[int(proc.name)] = Path(configs[0]).stem
    return found


def kill_a_worker_after_its_first_trained_checkpoint(
    tmp_path: Path, run_root: Path, timeout_s: float
) -> tuple[str, int]:
    """SIGKILL one worker whose checkpoint is past round 0 and before the last round (so resuming and
    restarting differ, and the run is not done); returns its run key and the checkpoint's episodes."""
    deadline, seen = time.time() + timeout_s, {}
    while time.time() < deadline:
        for pid, key in our_workers(tmp_path).items():
            checkpoint = run_root / key / "checkpoint.pt"
            if not checkpoint.exists() or seen.get(key) == checkpoint.stat().st_mtime:
                continue
            seen[key] = checkpoint.stat().st_mtime
            counters = torch.load(checkpoint, weights_only=False)["counters"]
            if 1 <= counters["round"] < 4:
                os.kill(pid, signal.SIGKILL)
                return key, torch.load(checkpoint, weights_only=False)["counters"]["episodes"]
        time.sleep(0.1)
    raise AssertionError(f"no worker reached a checkpoint past round 0 within {timeout_s:.0f} s")


def eval_steps_in_metrics_file(run_dir: Path) -> list[int]:
    return [
        r["step"]
        for r in map(json.loads, (run_dir / "metrics.jsonl").read_text().splitlines())
        if "eval/success" in r["metrics"]
    ]


@pytest.mark.slow
@pytest.mark.e2e
def test_sweep_resumes_a_sigkilled_worker_run_from_its_checkpoint(tmp_path, cli):
    """Two workers behind the sweep's MLflow server; one is SIGKILLed after a checkpoint (its MLflow run stays
    RUNNING, the sweep reports it failed). Re-running the command resumes that run from its checkpoint, in the
    same MLflow run: every run key once, all FINISHED, each evaluation step logged once."""
    overrides = [
        "seeds=1",
        "launcher.workers=2",
        "budget.episodes=16",
        "budget.eval_every_rounds=1",
        "threads=1",
        "env.num_threads=1",
        "tracking.video_episodes=0",
        "progress=false",
    ]
    command = cli("sweep=smoke_grid", *overrides)
    run_root = tmp_path / "runs" / "smoke_grid"
    with open(tmp_path / "first.log", "w") as log:
        sweep = subprocess.Popen(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        killed, killed_at = kill_a_worker_after_its_first_trained_checkpoint(tmp_path, run_root, timeout_s=300)
        sweep.wait(timeout=600)
    finally:
        if sweep.poll() is None:
            os.killpg(sweep.pid, signal.SIGKILL)  # only on failure: the sweep we started, and its workers
    first = (tmp_path / "first.log").read_text()
    assert not (run_root / killed / "finished.json").exists(), f"run {killed} finished before the kill took effect"
    assert f"1 run(s) failed: {killed}" in first, first[-3000:]

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    (broken,) = [r for r in child_runs(client, "smoke_grid") if r.data.tags["run_key"] == killed]
    assert broken.info.status == "RUNNING"  # SIGKILL: nothing could mark it

    second = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr[-3000:]
    assert "3 runs, 2 finished, 1 to run" in second.stdout and "run(s) failed" not in second.stdout, second.stdout[
        -3000:
    ]

    children = child_runs(client, "smoke_grid")
    keys = sorted(r.data.tags["run_key"] for r in children)
    planned = sorted(p.key for p in expand(load_sweep("smoke_grid"), overrides))
    assert keys == planned, "every run key exactly once among the MLflow child runs"
    assert {r.info.status for r in children} == {"FINISHED"}
    resumed = next(r for r in children if r.data.tags["run_key"] == killed)
    assert resumed.info.run_id == broken.info.run_id  # the same MLflow run, not a second one
    assert resumed.data.tags.get("resumed_from_episodes") == str(killed_at)
    assert [r.data.tags.get("resumed_from_episodes") for r in children if r.data.tags["run_key"] != killed] == [
        None,
        None,
    ]
    assert re.search(
        rf"resumed from \S+checkpoint\.pt at {killed_at} episodes", (run_root / "_launch" / f"{killed}.log").read_text()
    )
    for child in children:
        key = child.data.tags["run_key"]
        assert eval_steps_in_metrics_file(run_root / key) == [0, 4, 8, 12, 16], key
        assert sorted(m.step for m in client.get_metric_history(child.info.run_id, "eval/success")) == [
            0,
            4,
            8,
            12,
            16,
        ], key
