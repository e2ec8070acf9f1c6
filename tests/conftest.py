"""Fixtures shared by the test files: composed configs, the platform's command line with its run directories and
MLflow store under the test's tmp_path, and a module-wide MLflow store.

Tests marked `e2e` run the real thing end to end (subprocess CLI runs, sweeps, launchers, SLURM, MLflow servers,
docker); `pytest -m "not e2e"` runs the fast unit tests only.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

ROOT = Path(__file__).resolve().parents[1]
CONFIG_DIR = ROOT / "conf"
# 4 worlds, 6 rounds, evaluation (and checkpoint) every 2 rounds. One torch thread: the suite runs one pytest worker
# per core, and a second intra-op thread per run only waits for a core that another run holds (on 2 busy cores a
# small matmul took 40 times as long at threads=2).
SMOKE = ["budget=smoke", "budget.episodes=24", "progress=false", "threads=1"]


def compose_config(*overrides: str) -> DictConfig:
    """conf/config.yaml composed with Hydra overrides, as a run composes it."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def platform_command(*args: str, store: Path | None = None) -> list[str]:
    """`python -m platform ARGS`, with its run directories (`<store>/runs`) and its MLflow store
    (`<store>/mlflow.db`) under `store` when given."""
    command = [sys.executable, "-m", "platform", *args]
    if store is not None:
        command += [f"output_dir={store}/runs", f"tracking.uri=sqlite:///{store}/mlflow.db"]
    return command


@pytest.fixture
def float64():
    """torch's default dtype float64 for one test, then back to what it was: equivalence tests compare two ways of
    computing the same update, whose float32 rounding can grow past any tolerance that still tests something."""
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(previous)


@pytest.fixture
def composed():
    """`composed(*overrides)`: the composed config."""
    return compose_config


@pytest.fixture
def cli(tmp_path):
    """`cli(*args, store=tmp_path)`: the command line of `python -m platform ARGS` storing under `store`."""

    def command(*args: str, store: Path = tmp_path) -> list[str]:
        return platform_command(*args, store=store)

    return command


@pytest.fixture
def run_cli(cli):
    """`run_cli(*args, store=tmp_path)`: run `python -m platform ARGS` from the repository root; it must succeed."""

    def run(*args: str, **kwargs) -> subprocess.CompletedProcess:
        out = subprocess.run(cli(*args, **kwargs), cwd=ROOT, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr[-3000:]
        return out

    return run


@pytest.fixture
def run_dirs(tmp_path):
    """`run_dirs(experiment, store=tmp_path)`: the run directories of an experiment, sorted."""

    def directories(experiment: str, store: Path = tmp_path) -> list[Path]:
        return sorted((store / "runs" / experiment).iterdir())

    return directories


@pytest.fixture
def tracking_uri(tmp_path) -> str:
    """The MLflow store that `cli` and `run_cli` write to by default."""
    return f"sqlite:///{tmp_path}/mlflow.db"


@pytest.fixture(scope="module")
def tracking_store(tmp_path_factory) -> str:
    """One sqlite MLflow store for a whole test module: creating one runs MLflow's migrations (seconds)."""
    from platform.tracking import default_tracking_uri

    return default_tracking_uri(tmp_path_factory.mktemp("store"))


@pytest.fixture
def one_thread():
    """One torch intra-op thread for a test, as the platform's runs use (threads=1): on 2 shared cores, small
    batches run faster on one thread than on two that wait for each other. A module opts in with
    `pytestmark = pytest.mark.usefixtures("one_thread")`."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture
def smoke_sweep(run_cli, tracking_uri):
    """`smoke_sweep(name, runs)`: `python -m platform sweep=NAME`, whose status says all its `runs` are left before
    and none after; the MLflow client of its store and the sweep's child runs, every one of them FINISHED."""

    def sweep(name: str, runs: int) -> tuple:
        from mlflow import MlflowClient  # seconds to import: only the tests that read MLflow

        assert f"{runs} of {runs} runs left" in run_cli("status", f"sweep={name}").stdout
        run_cli(f"sweep={name}")
        assert f"0 of {runs} runs left" in run_cli("status", f"sweep={name}").stdout
        client = MlflowClient(tracking_uri)
        children = child_runs(client, name)
        assert len(children) == runs and {r.info.status for r in children} == {"FINISHED"}
        return client, children

    return sweep


def child_runs(client, experiment: str) -> list:
    """A sweep's child runs in an MLflow store (every run of `experiment` but the sweep's parent)."""
    found = client.get_experiment_by_name(experiment)
    return [
        r for r in client.search_runs([found.experiment_id], max_results=1000) if r.data.tags.get("kind") != "sweep"
    ]


def metrics_of(run_dir: Path) -> list[dict]:
    """A run directory's metrics.jsonl: each step's metrics."""
    return [record["metrics"] for record in map(json.loads, (run_dir / "metrics.jsonl").read_text().splitlines())]


def killed_run(args: list[str], tmp_path: Path, experiment: str) -> tuple[Path, Path]:
    """`python -m platform ARGS` run to its end under tmp_path/whole, then again under tmp_path/cut, SIGKILLed once
    its first checkpoint exists and before it finishes: the whole run's directory and the killed one's (the same
    run key)."""
    whole = subprocess.run(platform_command(*args, store=tmp_path / "whole"), cwd=ROOT, capture_output=True, text=True)
    assert whole.returncode == 0, whole.stderr[-2000:]
    (whole_dir,) = [p.parent for p in (tmp_path / "whole" / "runs").rglob("finished.json")]

    killed = subprocess.Popen(platform_command(*args, store=tmp_path / "cut"), cwd=ROOT, stdout=subprocess.DEVNULL)
    run_dir = tmp_path / "cut" / "runs" / experiment / whole_dir.name
    deadline = time.monotonic() + 300
    while not (run_dir / "checkpoint.pt").exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    killed.send_signal(signal.SIGKILL)
    killed.wait()
    assert not (run_dir / "finished.json").exists(), "the run finished before it was killed"
    return whole_dir, run_dir


def resume_killed_run(args: list[str], tmp_path: Path) -> None:
    """`python -m platform ARGS` again on the run `killed_run` killed: it must resume from its checkpoint."""
    resumed = subprocess.run(platform_command(*args, store=tmp_path / "cut"), cwd=ROOT, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "resumed from" in resumed.stdout
