"""Sweeps as data: expansion of Table 6.1's grid, duplicates run once, re-running skips finished runs."""

import csv
import dataclasses
import os
import re
import subprocess
from pathlib import Path
from platform.build import ConfigError
from platform.sweep import expand, keys_by_cell, load_sweep, report

import numpy as np
import pytest
from mlflow import MlflowClient

from conftest import ROOT, child_runs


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


def test_a_row_of_overrides_is_one_cell_with_the_runs_of_the_same_varied_row():
    """The two row forms compose the same runs: `base` + `param=value`, or the same overrides given whole."""
    varied = {"name": "forms", "budget": "smoke", "seeds": 2, "metric": "eval/success"}
    varied["rows"] = [{"label": "AS", "base": ["agent=as"], "param": "agent.n", "values": [5, 3]}]
    given = {**varied, "rows": [{"label": "AS n=5", "overrides": ["agent=as", "agent.n=5"], "seeds": 1}]}
    by_value = keys_by_cell(expand(varied, []))
    assert keys_by_cell(expand(given, [])) == {("AS n=5", ""): by_value[("AS", 5)][:1]}


def test_a_row_has_one_form_or_the_other(tmp_path):
    from platform.sweep_schema import check_sweep

    sweep = {"name": "forms", "budget": "smoke", "seeds": 2, "metric": "eval/success"}
    both = {"label": "AS", "base": [], "param": "agent.n", "values": [5], "overrides": ["agent=as"]}
    with pytest.raises(ConfigError, match=r"^f.yaml: rows\[0\]: has overrides and base, param, values: give"):
        check_sweep({**sweep, "rows": [both]}, Path("f.yaml"))
    with pytest.raises(ConfigError, match=r"^f.yaml: rows\[1\]: values missing \(or give the row `overrides`"):
        check_sweep(
            {**sweep, "rows": [{"label": "a", "overrides": []}, {"label": "b", "base": [], "param": "x"}]},
            Path("f.yaml"),
        )


def test_studies_are_sweeps_and_the_bridge_keeps_the_run_keys_of_its_committed_records():
    runs = expand(load_sweep("studies/td3_bridge"), [])
    records = {path.stem for path in (ROOT / "bench/results/td3_bridge/runs").glob("*.json")}
    assert len(runs) == 384 and {run.key for run in runs} == records


@pytest.mark.slow
@pytest.mark.e2e
def test_smoke_grid_runs_once_and_rerun_skips_finished(tmp_path, cli):
    command = cli(
        "sweep=smoke_grid", "seeds=1", "budget.episodes=4", "progress=false", "threads=1", "tracking.video_episodes=0"
    )
    first = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr[-3000:]
    assert "3 runs, 0 finished, 3 to run" in first.stdout
    second = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert second.returncode == 0, second.stderr[-3000:]
    assert "3 runs, 3 finished, 0 to run" in second.stdout

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment = client.get_experiment_by_name("smoke_grid")
    children = child_runs(client, "smoke_grid")
    assert len(children) == 3 and len({r.data.tags["run_key"] for r in children}) == 3
    parent = [r for r in client.search_runs([experiment.experiment_id]) if r.data.tags.get("kind") == "sweep"]
    assert len(parent) == 1
    for child in children:
        assert child.data.tags["mlflow.parentRunId"] == parent[0].info.run_id
        assert {"row", "param", "value", "seed", "run_key"} <= set(child.data.tags)

    status = subprocess.run(
        cli("status", "sweep=smoke_grid", "seeds=1", "budget.episodes=4"), cwd=ROOT, capture_output=True, text=True
    )
    assert status.returncode == 0, status.stderr[-3000:]
    assert "0 of 3 runs left" in status.stdout


# -- the report: both presets, the numbers, determinism ----------------------------------------------

F1_ROW = "| F1 | ada-step beats 1-step for default at p_explore = 0.1 | greater |"


def log_finished_runs(client: MlflowClient, experiment_id: str, runs, levels: dict[str, list[float]]) -> None:
    """A FINISHED MLflow run for each planned run whose first cell's row is in `levels`: seed i evaluates
    levels[row][i] at steps 0 and 4, so its score is 100 * that level."""
    for planned in runs:
        row = planned.cells[0].row
        if row in levels:
            run = client.create_run(experiment_id, tags={"run_key": planned.key, "row": row})
            for step in (0, 4):
                client.log_metric(run.info.run_id, "eval/success", levels[row][planned.seed], step=step)
            client.set_terminated(run.info.run_id, "FINISHED")


def table_means(path: Path) -> dict[tuple[str, str], float | None]:
    return {
        (r["row"], r["value"]): None if r["missing"] == "True" else float(r["mean"])
        for r in csv.DictReader(path.open())
    }


@pytest.mark.e2e  # a sweep's whole report over a real MLflow store (tens of seconds)
def test_report_gives_each_finding_a_verdict_per_preset(tmp_path):
    """Runs of preset=thesis and preset=standard share one experiment; the report expands the sweep for each,
    so each finding gets a verdict column per preset ("no runs" until that preset ran), while the main table
    is the preset the command asked for and the other preset's table goes to table_<preset>.csv."""
    overrides = ["seeds=2", f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/mlflow.db"]
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment_id = client.create_experiment("smoke_grid", artifact_location=(tmp_path / "artifacts").as_uri())
    sweep = load_sweep("smoke_grid")
    thesis_runs, standard_runs = (expand(sweep, [*overrides, f"preset={p}"]) for p in ("thesis", "standard"))
    assert not {r.key for r in thesis_runs} & {r.key for r in standard_runs}
    assert {r.key for r in thesis_runs} == {r.key for r in expand(sweep, overrides)}  # thesis is the default

    log_finished_runs(
        client,
        experiment_id,
        thesis_runs,
        {"default (1-step TD)": [0.2, 0.3], "default (ada-step TD)": [0.6, 0.7], "AS (ada-step TD)": [0.5, 0.5]},
    )
    files = report(load_sweep("smoke_grid"), overrides)
    assert f"{F1_ROW} holds | no runs |" in files["findings.md"].read_text()
    assert "table_standard.csv" not in files
    thesis_means = {
        ("default (1-step TD)", "0.1"): pytest.approx(25.0),
        ("default (ada-step TD)", "0.1"): pytest.approx(65.0),
        ("AS (ada-step TD)", "1"): pytest.approx(65.0),
        ("AS (ada-step TD)", "3"): pytest.approx(50.0),
    }
    assert table_means(files["table.csv"]) == thesis_means

    log_finished_runs(
        client, experiment_id, standard_runs, {"default (1-step TD)": [0.6, 0.7], "default (ada-step TD)": [0.2, 0.3]}
    )
    standard_means = {
        ("default (1-step TD)", "0.1"): pytest.approx(65.0),
        ("default (ada-step TD)", "0.1"): pytest.approx(25.0),
        ("AS (ada-step TD)", "1"): pytest.approx(25.0),
        ("AS (ada-step TD)", "3"): None,
    }
    files = report(load_sweep("smoke_grid"), overrides)
    findings = files["findings.md"].read_text()
    assert "| ID | Claim | Kind | Verdict (preset=thesis) | Verdict (preset=standard) |" in findings
    assert f"{F1_ROW} holds | contradicted |" in findings
    assert table_means(files["table.csv"]) == thesis_means and "preset=thesis" in files["table.md"].read_text()
    assert table_means(files["table_standard.csv"]) == standard_means

    files = report(load_sweep("smoke_grid"), [*overrides, "preset=standard"])
    findings = files["findings.md"].read_text()
    assert f"{F1_ROW} contradicted | holds |" in findings  # the preset asked for comes first
    assert table_means(files["table.csv"]) == standard_means and "preset=standard" in files["table.md"].read_text()
    assert table_means(files["table_thesis.csv"]) == thesis_means

    (parent,) = client.search_runs([experiment_id], filter_string="tags.run_key = 'sweep:smoke_grid'")
    logged = client.download_artifacts(parent.info.run_id, "report/findings.md", str(tmp_path / "download"))
    assert Path(logged).read_text() == findings  # MLflow holds the same verdict columns


# One button: an agent that has barely trained succeeds whenever its goal is "off", so scores are neither all 0
# nor equal across cells (with 4 buttons, seconds of training score 0 everywhere, and a mix-up would go unseen).
ONE_BUTTON = "++env.actuators=[{kind:button,position:[0.65,0.0,0.0]}]"


def cells_of(run) -> list[tuple[str, str]]:
    """(row, value) of every cell a run counts for, from its `cells` tag: "ROW PARAM=VALUE; ROW PARAM=VALUE"."""
    cells = []
    for text in run.data.tags["cells"].split("; "):
        row, _, assignment = text.rpartition(" ")
        cells.append((row, assignment.partition("=")[2]))
    return cells


@pytest.mark.slow
@pytest.mark.e2e
def test_report_table_equals_a_hand_recomputation_from_mlflow(tmp_path, cli):
    """A really finished sweep (6 runs of 2 rounds, 3 evaluations each, about a minute), then every number of
    table.csv recomputed by hand from MLflow's eval/success histories; a second report gives the same bytes."""
    # PyTorch's initialisation, with which the cells' means differ at this budget; with glorot-uniform all six runs
    # scored 66.7% in CI (at dc1e408), which would hide a cell mix-up.
    args = [
        "sweep=smoke_grid",
        "seeds=2",
        "budget.episodes=8",
        "budget.eval_every_rounds=1",
        "threads=1",
        "env.num_threads=1",
        "tracking.video_episodes=0",
        ONE_BUTTON,
        "network.init=torch_default",
    ]
    swept = subprocess.run(cli(*args, "progress=false"), cwd=ROOT, capture_output=True, text=True)
    assert swept.returncode == 0, swept.stderr[-3000:]
    assert "6 runs, 0 finished, 6 to run" in swept.stdout and "run(s) failed" not in swept.stdout
    report_dir = tmp_path / "runs" / "smoke_grid" / "_report"
    table_text, findings_text = (report_dir / "table.csv").read_text(), (report_dir / "findings.md").read_text()

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    children = child_runs(client, "smoke_grid")
    assert len(children) == 6 and {r.info.status for r in children} == {"FINISHED"}
    scores: dict[tuple[str, str], list[float]] = {}
    for run in children:
        history = client.get_metric_history(run.info.run_id, "eval/success")
        assert sorted(m.step for m in history) == [0, 4, 8], run.data.tags["run_key"]  # each evaluation once
        score = 100.0 * np.mean([m.value for m in history])
        assert (run.data.tags["row"], run.data.tags["value"]) == cells_of(run)[0]
        for cell in cells_of(run):
            scores.setdefault(cell, []).append(score)
    assert sorted(scores[("AS (ada-step TD)", "1")]) == sorted(scores[("default (ada-step TD)", "0.1")])  # shared runs
    # Run names say row, value and seed; a shared run is found by a filter on each of its cells (README).
    assert sorted(r.info.run_name for r in children) == sorted(
        f"{row} {param}={value} seed{seed}"
        for row, param, value in (
            ("default (1-step TD)", "p_explore", "0.1"),
            ("default (ada-step TD)", "p_explore", "0.1"),
            ("AS (ada-step TD)", "n", "3"),
        )
        for seed in (0, 1)
    )
    experiment_id = client.get_experiment_by_name("smoke_grid").experiment_id
    for cell in ("AS (ada-step TD) agent.n=1", "default (ada-step TD) exploration.p_explore=0.1"):
        found = client.search_runs([experiment_id], filter_string=f"tags.cells LIKE '%{cell}%'")
        assert sorted(r.info.run_name for r in found) == [
            "default (ada-step TD) p_explore=0.1 seed0",
            "default (ada-step TD) p_explore=0.1 seed1",
        ]
    assert "report: " in swept.stdout and "workflowType=machine_learning" in swept.stdout

    table = list(csv.DictReader(table_text.splitlines()))
    assert {(r["row"], r["value"]) for r in table} == set(scores)
    for entry in table:
        mine = np.array(scores[(entry["row"], entry["value"])])
        where = f"{entry['row']} = {entry['value']}"
        assert int(entry["n_finished"]) == mine.size == 2, where
        assert float(entry["mean"]) == pytest.approx(mine.mean()), where
        assert float(entry["std"]) == pytest.approx(mine.std(ddof=1)), where
        assert int(entry["n_not_learned"]) == int((mine <= 10.0).sum()), where
        assert mine.min() <= float(entry["ci_low"]) <= mine.mean() <= float(entry["ci_high"]) <= mine.max(), where
    assert len({entry["mean"] for entry in table}) > 1, "every cell has the same mean: a cell mix-up would go unseen"
    assert re.search(
        re.escape(F1_ROW) + r" (holds|contradicted|inconclusive) \| no runs \|", findings_text
    )  # no standard runs

    again = subprocess.run(cli("report", *args), cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    assert (report_dir / "table.csv").read_text() == table_text  # bootstrap CIs from a fixed seed
    assert (report_dir / "findings.md").read_text() == findings_text


def test_metric_override_picks_the_success_definition_for_the_whole_sweep():
    from platform.config import split_overrides

    assert split_overrides(["metric=eval/success_final", "seeds=3", "budget=quick"]) == (
        {"metric": "eval/success_final", "seeds": 3},
        ["budget=quick"],
    )
    with pytest.raises(ConfigError, match=r"^metric: expected one of eval/success, eval/success_final"):
        split_overrides(["metric=eval/return"])


def test_status_and_report_count_the_sweeps_own_runs_and_name_saturated_policies(tmp_path):
    """A real MLflow store: 3 of 6 runs finished in 1 h each, the parent run took 10 h (it must not count),
    and one run's greedy outputs sat at the tanh limits from episode 4 on (eval/dead_tanh_fraction)."""
    from platform.saturation import saturated_since
    from platform.sweep import status

    overrides = ["seeds=2", f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/mlflow.db"]
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment_id = client.create_experiment("smoke_grid", artifact_location=(tmp_path / "artifacts").as_uri())
    parent = client.create_run(
        experiment_id, run_name="smoke_grid", start_time=1, tags={"run_key": "sweep:smoke_grid", "kind": "sweep"}
    )
    client.set_terminated(parent.info.run_id, "FINISHED", end_time=36_000_001)
    runs = expand(load_sweep("smoke_grid"), overrides)
    dead_tanh = {0: [0.2, 0.95, 0.97], 1: [0.95, 0.3, 0.2], 2: [0.0, 0.0, 0.0]}
    for index, planned in enumerate(runs[:3]):
        run = client.create_run(experiment_id, run_name=f"run{index}", start_time=1, tags={"run_key": planned.key})
        for step, fraction in zip((0, 4, 8), dead_tanh[index]):
            client.log_metric(run.info.run_id, "eval/dead_tanh_fraction", fraction, step=step)
        client.set_terminated(run.info.run_id, "FINISHED", end_time=3_600_001)
    text = status(load_sweep("smoke_grid"), overrides)
    assert "3 of 6 runs left; ETA 3.0 h one at a time (mean duration of 3 finished runs)" in text
    saturated = [line for line in text.splitlines() if "saturated since" in line]
    assert saturated == [
        f"run0 ({runs[0].key}): saturated since episode 4 (eval/dead_tanh_fraction >= 0.5 at every evaluation since)"
    ]
    assert saturated_since([(0, 0.95), (4, 0.45), (8, 0.5), (12, 1.0)]) == 8 and saturated_since([]) is None
    findings = report(load_sweep("smoke_grid"), overrides)["findings.md"].read_text()  # the report names the same run
    assert f"- {saturated[0]}" in findings.split("## Saturated policies")[1]


def test_plan_estimates_the_runs_left_from_the_finished_runs_durations(tmp_path):
    """3 of smoke_grid's 6 runs finished in 1 h each at the default threads=2 (12 episodes each): 600 core-s per
    episode, so the 3 runs left (36 episodes) take 6 core-hours; the local launcher starts that (under a day)."""
    from platform.sweep import plan
    from platform.sweep_kinds import format_plan, too_long

    overrides = ["seeds=2", f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/mlflow.db"]
    sweep = load_sweep("smoke_grid")
    before = plan(sweep, overrides)
    assert (before.runs, before.finished, before.work_left) == (6, 0, 72)
    assert "no MLflow store at" in before.store and not (tmp_path / "mlflow.db").exists()
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment_id = client.create_experiment("smoke_grid", artifact_location=(tmp_path / "artifacts").as_uri())
    for planned in expand(sweep, overrides)[:3]:
        run = client.create_run(experiment_id, start_time=1, tags={"run_key": planned.key, "threads": "2"})
        client.set_terminated(run.info.run_id, "FINISHED", end_time=3_600_001)
    after = plan(sweep, overrides)
    assert (after.finished, after.work_left, after.cost.core_seconds) == (3, 36, 600.0)
    assert after.core_hours == pytest.approx(6.0) and too_long(after, allowed=False) is None
    text = format_plan(after)
    assert "finished: 3 of 6 runs" in text and "= 6.0 core-hours" in text
    assert "mean of this sweep's 3 finished runs" in text
    # a run that trained for half an hour, though it was killed and resumed later (1 h from start to end), costs that
    first = client.search_runs([experiment_id], f"tags.run_key = '{expand(sweep, overrides)[0].key}'")[0]
    client.set_tag(first.info.run_id, "train_seconds", "1800.0")
    assert plan(sweep, overrides).cost.core_seconds == pytest.approx((300 + 600 + 600) / 3)


def test_a_local_sweep_over_a_day_refuses_in_one_line_naming_the_alternatives():
    """htd3_grid at the thesis budget is 290 runs of 100000 episodes: weeks here at the speed benchmark's cost."""
    from platform.sweep_kinds import Cost, Plan, too_long

    def days(core_seconds: float) -> Plan:
        return Plan("t", [], 290, 0, "b", 290 * 100_000, "episode", Cost(core_seconds, "speed"), "local", "")

    line = too_long(days(0.305), allowed=False)
    assert "launcher=slurm" in line and "budget=local" in line and "allow_long=true" in line and "\n" not in line
    assert too_long(days(0.305), allowed=True) is None
    assert too_long(dataclasses.replace(days(0.305), launcher="slurm"), allowed=False) is None
    short = 0.9 * 24 * 3600 * os.cpu_count() / (290 * 100_000)  # 0.9 days of this machine
    assert too_long(days(short), allowed=False) is None
