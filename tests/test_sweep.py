"""Sweeps as data: expansion of Table 6.1's grid, duplicates run once, re-running skips finished runs."""
import subprocess
import sys
from pathlib import Path

import pytest

from platform.build import ConfigError
from platform.sweep import expand, keys_by_cell, load_sweep

ROOT = Path(__file__).resolve().parents[1]


def test_htd3_grid_expands_to_every_cell_with_duplicates_merged():
    sweep = load_sweep("htd3_grid")
    runs = expand(sweep, ["seeds=2"])
    cells = keys_by_cell(runs)
    assert len(cells) == 33  # every (row, value) of Table 6.1, the two * row groups included
    assert sum(len(row["values"]) for row in sweep["rows"]) == 33
    # AS n = 1 is default, BN |z| = 200 is AS n = 5, BN |z| = 5 without z-noise is BN exploration p = 0:
    # 4 of the 33 cells reuse another cell's runs.
    assert len(runs) == (33 - 4) * 2
    assert cells[("AS (1-step TD)", 1)] == cells[("default (1-step TD)", 0.1)]
    assert cells[("AS (ada-step TD)", 1)] == cells[("default (ada-step TD)", 0.1)]
    assert cells[("BN (bottleneck size)", 200)] == cells[("AS (ada-step TD)", 5)]
    assert all(run.cfg.budget.name == "thesis" for run in runs)
    assert sorted({run.seed for run in runs}) == [0, 1]


def test_command_line_overrides_apply_to_the_whole_sweep():
    runs = expand(load_sweep("smoke_grid"), ["budget=local", "seeds=3", "exploration.action_std=0.3"])
    assert {run.cfg.budget.name for run in runs} == {"local"}
    assert {run.cfg.exploration.action_std for run in runs} == {0.3}
    assert len(runs) == 3 * 3  # 4 cells, AS n = 1 shared with default (ada-step TD)


def test_bad_sweep_input_is_one_line_naming_the_key():
    with pytest.raises(ConfigError, match="^sweep: no sweep named 'nope'"):
        load_sweep("nope")
    with pytest.raises(ConfigError, match=r"^exploration.p_explore: .*\(sweep row"):
        expand(load_sweep("smoke_grid"), ["exploration.p_explore=1.5"])
    with pytest.raises(ConfigError, match="^seeds: expected a positive int"):
        expand(load_sweep("smoke_grid"), ["seeds=two"])


@pytest.mark.slow
def test_smoke_grid_runs_once_and_rerun_skips_finished(tmp_path):
    command = [sys.executable, "-m", "platform", "sweep=smoke_grid", "seeds=1", "budget.episodes=4", "progress=false",
               f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/mlflow.db"]
    first = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr[-3000:]
    assert "3 runs, 0 finished, 3 to run" in first.stdout
    second = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert second.returncode == 0, second.stderr[-3000:]
    assert "3 runs, 3 finished, 0 to run" in second.stdout

    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment = client.get_experiment_by_name("smoke_grid")
    children = [r for r in client.search_runs([experiment.experiment_id]) if r.data.tags.get("kind") != "sweep"]
    assert len(children) == 3 and len({r.data.tags["run_key"] for r in children}) == 3
    parent = [r for r in client.search_runs([experiment.experiment_id]) if r.data.tags.get("kind") == "sweep"]
    assert len(parent) == 1
    for child in children:
        assert child.data.tags["mlflow.parentRunId"] == parent[0].info.run_id
        assert {"row", "param", "value", "seed", "run_key"} <= set(child.data.tags)

    status = subprocess.run([sys.executable, "-m", "platform", "status", "sweep=smoke_grid", "seeds=1", "budget.episodes=4",
                             f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/mlflow.db"],
                            cwd=ROOT, capture_output=True, text=True)
    assert status.returncode == 0, status.stderr[-3000:]
    assert "0 of 3 runs left" in status.stdout
