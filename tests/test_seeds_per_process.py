"""`seeds_per_process=K` through the real CLI: K runs in one process against the same runs made alone, and a kill."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import torch

from conftest import ROOT, SMOKE, child_runs

pytestmark = pytest.mark.e2e

# 4 worlds, the actor trains from round 0 so that its steps are compared too
RUN = [*SMOKE, "tracking.video_episodes=0", "agent.actor_first_round=0", "tracking.experiment=k"]
# Two rounds, evaluated after each: one round of updates.
SHORT = ["budget.episodes=8", "budget.eval_every_rounds=1"]
# the kill and go-back tests resume the stacked path (write_back before each checkpoint, a new stack after a resume)
TOGETHER = ["seed=0", "seeds_per_process=2", "seed_updates=stacked"]
# Stacked matmuls may round differently from single ones (about 1e-7 per update, tests/test_stacked.py); Adam moves
# parameters with near-zero gradients by up to lr whatever the gradient's size, so after one round of updates the
# stacked runs were within 5.3e-4 of the runs made alone on an Intel CPU with AVX-512 (seed 1's evaluation return,
# the largest gap) and within 2.4e-3 on an AMD EPYC (seed 1's eval/median_abs_pre_tanh): the gap depends on the
# CPU's kernels. The arm world's contacts amplify it: after the second round the gap was 3e-2 (a round's mean
# critic loss) on the first, 9e-2 on the second (its mean Q). Seeds 0 and 1 differ far more (their first-round
# critic losses 0.019 and 0.110), so a stack that mixed up its learners still fails the bound.
STACKED_RELATIVE = 1e-2


def records(run_dir: Path) -> list[tuple[int, dict]]:
    lines = (run_dir / "metrics.jsonl").read_text().splitlines()
    return [
        (r["step"], {k: v for k, v in r["metrics"].items() if not k.startswith("speed/")})
        for r in map(json.loads, lines)
    ]


def close(ours: dict, theirs: dict, relative: float) -> bool:
    return ours.keys() == theirs.keys() and all(
        ours[k] == pytest.approx(theirs[k], rel=relative, abs=1e-6) for k in theirs
    )


def agent_tensors(path: Path) -> dict[str, torch.Tensor]:
    state = torch.load(path, weights_only=False)
    return {
        f"{module}/{name}": tensor
        for module in ("policy", "critic", "policy_target", "critic_target")
        for name, tensor in state[module].items()
    }


def identical(ours, theirs) -> bool:
    """Nested checkpoint states, tensor for tensor."""
    if isinstance(theirs, torch.Tensor):
        return isinstance(ours, torch.Tensor) and torch.equal(ours, theirs)
    if isinstance(theirs, dict):
        return ours.keys() == theirs.keys() and all(identical(ours[k], theirs[k]) for k in theirs)
    if isinstance(theirs, (list, tuple)):
        return len(ours) == len(theirs) and all(identical(a, b) for a, b in zip(ours, theirs))
    return ours == theirs


def cli_run(store: Path, *overrides: str) -> subprocess.CompletedProcess:
    out = subprocess.run([*command(store), *overrides], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    return out


@pytest.fixture(scope="module")
def alone_and_together(tmp_path_factory) -> dict[str, Path]:
    """Seeds 0 and 1 as two ordinary runs, and as one `seeds_per_process=2` process, one by one and stacked."""
    store = tmp_path_factory.mktemp("k")
    for seed in (0, 1):
        cli_run(store / "alone", *SHORT, f"seed={seed}")
    for updates in ("one_by_one", "stacked"):
        out = cli_run(store / updates, *SHORT, "seed=0", "seeds_per_process=2", f"seed_updates={updates}")
        assert out.stdout.count("score:") == 2  # each run ends with its own closing lines
    return {name: store / name for name in ("alone", "one_by_one", "stacked")}


@pytest.fixture(scope="module")
def together_whole(tmp_path_factory) -> list[Path]:
    """Seeds 0 and 1 in one process at the smoke budget (6 rounds, checkpoints at rounds 0, 2, 4 and 6)."""
    store = tmp_path_factory.mktemp("whole")
    out = subprocess.run([*command(store), *TOGETHER], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    return run_dirs(store)


def command(store: Path) -> list[str]:
    from conftest import platform_command

    return platform_command(*RUN, store=store)


def run_dirs(store: Path) -> list[Path]:
    return sorted((store / "runs" / "k").iterdir())


def test_k_runs_in_one_process_one_by_one_are_bitwise_the_runs_made_alone(alone_and_together):
    alone, together = run_dirs(alone_and_together["alone"]), run_dirs(alone_and_together["one_by_one"])
    assert [d.name for d in together] == [d.name for d in alone]  # the same run keys: K is how, not what
    for mine, theirs in zip(together, alone):
        assert records(mine) == records(theirs), mine.name
        final, expected = agent_tensors(mine / "final_agent.pt"), agent_tensors(theirs / "final_agent.pt")
        assert all(torch.equal(final[name], tensor) for name, tensor in expected.items())
        ours, reference = (torch.load(d / "checkpoint.pt", weights_only=False) for d in (mine, theirs))
        # every counter but the training time, which is measured, not computed
        assert {**ours["counters"], "train_seconds": 0} == {**reference["counters"], "train_seconds": 0}
        assert identical(ours["agent"], reference["agent"])
        filled = ours["counters"]["items"]  # the storage's slots past it were never written (torch.empty)
        mine_items, their_items = (state["buffer"].pop("_storage")["_storage"] for state in (ours, reference))
        assert identical(
            {k: v[:filled] for k, v in mine_items.items()}, {k: v[:filled] for k, v in their_items.items()}
        )
        assert identical(ours["buffer"], reference["buffer"])


def test_k_stacked_runs_agree_with_the_runs_made_alone_to_float_tolerance(alone_and_together):
    alone, stacked = run_dirs(alone_and_together["alone"]), run_dirs(alone_and_together["stacked"])
    assert [d.name for d in stacked] == [d.name for d in alone]
    for mine, theirs in zip(stacked, alone):
        ours, reference = records(mine), records(theirs)
        assert [step for step, _ in ours] == [step for step, _ in reference]
        assert ours[0] == reference[0]  # the first evaluation, before any update: bitwise
        first_round = [(a, b) for (step, a), (_, b) in zip(ours, reference) if step <= 4]
        assert all(close(a, b, STACKED_RELATIVE) for a, b in first_round), mine.name
        assert all(a.keys() == b.keys() for (_, a), (_, b) in zip(ours, reference))
        # each run's checkpoint holds its own numbers only, not the whole stack its tensors were views of
        size, expected = ((d / "checkpoint.pt").stat().st_size for d in (mine, theirs))
        assert size == pytest.approx(expected, rel=0.01)


def test_each_of_the_k_runs_is_an_mlflow_run_of_its_own(alone_and_together):
    from mlflow import MlflowClient

    store = alone_and_together["stacked"]
    client = MlflowClient(f"sqlite:///{store}/mlflow.db")
    experiment = client.get_experiment_by_name("k")
    runs = client.search_runs([experiment.experiment_id])
    assert sorted(r.data.tags["seed"] for r in runs) == ["0", "1"]
    assert all(r.info.status == "FINISHED" for r in runs)
    assert {r.data.tags["run_key"] for r in runs} == {d.name for d in run_dirs(store)}
    assert all(r.data.tags["seeds_per_process"] == "2" and r.data.tags["seed_updates"] == "stacked" for r in runs)
    assert all("eval/return" in r.data.metrics and "train/critic_loss" in r.data.metrics for r in runs)


def test_a_killed_process_of_k_runs_resumes_them_to_the_uninterrupted_result(together_whole, tmp_path):
    uninterrupted = together_whole
    broken = tmp_path / "broken"
    process = subprocess.Popen(
        [*command(broken), *TOGETHER],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    checkpoints = [broken / "runs" / "k" / d.name / "checkpoint.pt" for d in uninterrupted]
    deadline = time.time() + 240
    while time.time() < deadline and process.poll() is None:
        if checkpoints[-1].exists() and torch.load(checkpoints[-1], weights_only=False)["counters"]["round"] >= 2:
            break
        time.sleep(0.05)
    assert process.poll() is None, "the process ended before it could be killed"
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    again = subprocess.run([*command(broken), *TOGETHER], cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "resumed from" in again.stdout
    for resumed, whole in zip(run_dirs(broken), uninterrupted):
        assert records(resumed) == records(whole)  # the same stacked arithmetic, so bitwise


def test_one_of_the_k_runs_one_checkpoint_ahead_goes_back_to_the_others(together_whole, tmp_path):
    """A kill between the K checkpoints of one evaluation: the run ahead resumes from its previous checkpoint."""
    uninterrupted = together_whole
    ahead, behind = [tmp_path / "runs" / "k" / d.name for d in uninterrupted]
    for whole, copy in zip(uninterrupted, (ahead, behind)):
        copy.mkdir(parents=True)
        for name in ("checkpoint.pt", "checkpoint.previous.pt", "metrics.jsonl"):
            (copy / name).write_bytes((whole / name).read_bytes())
    # the second run loses its last checkpoint (round 6, the end): it is at round 4, the first one round ahead
    os.replace(behind / "checkpoint.previous.pt", behind / "checkpoint.pt")
    again = subprocess.run([*command(tmp_path), *TOGETHER], cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "went back to" in again.stdout
    for resumed, whole in zip((ahead, behind), uninterrupted):
        assert records(resumed) == records(whole)


def test_seed_updates_auto_is_one_by_one_on_a_cpu_and_stacked_on_a_gpu():
    from platform.build import resolve_seed_updates

    from conftest import compose_config

    assert resolve_seed_updates(compose_config("device=cpu")) == "one_by_one"
    assert resolve_seed_updates(compose_config("device=cpu", "seed_updates=stacked")) == "stacked"
    if torch.cuda.is_available():
        assert resolve_seed_updates(compose_config("device=cuda")) == "stacked"


def test_seeds_per_process_must_be_a_positive_int(cli):
    out = subprocess.run(cli(*RUN, "seeds_per_process=0"), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == ["config error: seeds_per_process: expected a positive int, got 0"]


def test_a_sweep_groups_each_cells_seeds_into_one_job():
    from platform.launch import group_jobs
    from platform.sweep import expand, load_sweep

    runs = expand(load_sweep("smoke_grid"), ["seeds=3", "seeds_per_process=2"])
    jobs = [(r.key, r.cfg, {}) for r in runs]
    groups = group_jobs(jobs, 2)
    assert sorted(len(g) for g in groups) == [1, 1, 1, 2, 2, 2]  # 3 cells of 3 seeds: a pair and one left
    for group in groups:
        assert len({r.cfg.exploration.p_explore for r in runs if r.key in {key for key, _, _ in group}}) == 1
        assert len({(cfg.agent.name, cfg.agent.n, cfg.target.name) for _, cfg, _ in group}) == 1
    assert sorted(key for g in groups for key, _, _ in g) == sorted(r.key for r in runs)
    assert all(len(g) == 1 for g in group_jobs(jobs, 1))


def test_a_grouped_sweep_finishes_every_run_once_and_a_rerun_skips_them(tmp_path, cli):
    from mlflow import MlflowClient

    # in-process (the launchers' worker processes pass a job's K config files to platform.worker as they are)
    command = cli(
        "sweep=smoke_grid",
        "seeds=2",
        "seeds_per_process=2",
        "budget.episodes=4",
        "threads=1",
        "tracking.video_episodes=0",
    )
    first = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr[-3000:]
    assert "6 runs, 0 finished, 6 to run" in first.stdout
    assert first.stdout.count("MLflow run") == 6  # each run started once, two by two
    again = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "6 runs, 6 finished, 0 to run" in again.stdout
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    children = child_runs(client, "smoke_grid")
    assert len(children) == 6 and len({r.data.tags["run_key"] for r in children}) == 6
    assert all(r.info.status == "FINISHED" and r.data.tags["seeds_per_process"] == "2" for r in children)
    by_cell: dict[str, list] = {}
    for run in children:
        by_cell.setdefault(run.data.tags["cells"], []).append(run)
    assert sorted(len(runs) for runs in by_cell.values()) == [2, 2, 2]
    for first_seed, second_seed in by_cell.values():  # trained together: each started before the other ended
        assert first_seed.info.start_time < second_seed.info.end_time
        assert second_seed.info.start_time < first_seed.info.end_time
