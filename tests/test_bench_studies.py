"""The study scripts' own logic: the gymnasium view of the platform's world that SB3 trains on, the IQM, the
saturation bookkeeping read from metrics.jsonl, and how the bridge composes its rows."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from tensordict import TensorDict

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import first_actor_steps  # noqa: E402
import saturation_study  # noqa: E402
import study  # noqa: E402
import td3_bridge  # noqa: E402


def test_platform_world_is_the_platform_env():
    """SB3's env (PlatformWorld) steps exactly like DMCBatchEnv with one world: same observations and rewards
    for the same actions, truncated (not terminated) after episode_steps, and a valid gymnasium.Env."""
    pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env
    from peer_td3 import dmc_world

    from components.envs.dmc import DMCBatchEnv

    world = dmc_world("cartpole-balance", seed=3, action_repeat=4)
    check_env(world, skip_render_check=True)
    world = dmc_world("cartpole-balance", seed=3, action_repeat=4)
    direct = DMCBatchEnv("cartpole-balance", num_envs=1, seed=3, action_repeat=4)
    actions = np.random.default_rng(0).uniform(-1, 1, (world.episode_steps, 1)).astype(np.float32)
    observation, _ = world.reset()
    td = direct.reset()
    assert np.array_equal(observation, td["observation"][0].numpy())
    for t, action in enumerate(actions):
        observation, reward, terminated, truncated, _ = world.step(action)
        td = direct.step(TensorDict(action=torch.from_numpy(action)[None], batch_size=[1]))["next"]
        assert np.array_equal(observation, td["observation"][0].numpy())
        assert reward == pytest.approx(float(td["reward"][0, 0]))
        assert not terminated and truncated == (t == world.episode_steps - 1)
    assert world.episode_steps == 250


def test_iqm_and_ci():
    pytest.importorskip("gymnasium")
    from peer_td3 import final_score, iqm_ci

    assert iqm_ci([1, 2, 3, 4, 100])[0] == pytest.approx(3.0)  # drops 1 and 100, mean of 2, 3, 4
    assert iqm_ci([4, 1, 3, 2])[0] == pytest.approx(2.5)  # middle two
    point, low, high = iqm_ci([10, 12, 11, 13, 12])
    assert iqm_ci([10, 12, 11, 13, 12]) == (point, low, high)  # seeded: a rebuilt table is the same
    assert low <= point <= high and 10 <= low and high <= 13
    curve = [{"episodes": e, "return": r} for e, r in [(0, 0.0), (80, 5.0), (90, 7.0), (100, 9.0)]]
    assert final_score(curve, 100) == pytest.approx(8.0)  # evaluations at >= 90 episodes


def test_saturation_bookkeeping(tmp_path):
    lines = [
        {"step": 0, "metrics": {"eval/success": 0.0, "eval/saturated_actions": 0.1}},
        {"step": 40, "metrics": {"train/critic_loss": 1.0}},
        {"step": 40, "metrics": {"eval/success": 0.0, "eval/saturated_actions": 0.9}},
        {"step": 80, "metrics": {"eval/success": 0.2, "eval/saturated_actions": 0.3}},
        {"step": 120, "metrics": {"eval/success": 0.0, "eval/saturated_actions": 0.8}},
        {"step": 160, "metrics": {"eval/success": 0.0, "eval/saturated_actions": 1.0}},
    ]
    # as RunTracker writes it: one line per record, each ending in a newline (a last line without one is torn)
    (tmp_path / "metrics.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    evals = study.evaluations(tmp_path)
    assert [e["episodes"] for e in evals] == [0, 40, 80, 120, 160]
    assert study.saturation_metric(evals) == "saturated_actions"  # no dead_tanh_fraction in these runs
    assert study.value_at(evals, 80, "saturated_actions") == 0.3 and study.value_at(evals, 100, "success") is None
    assert study.saturated_since(evals, "saturated_actions") == 120  # left saturation at 80, back from 120 on
    assert study.fraction([True, False, None, True]) == "2/3"
    assert study.seeds_from("0-2,5") == [0, 1, 2, 5]


def test_a_run_record_outlives_its_run_directory(tmp_path, monkeypatch):
    """A table reads a run's record once its run directory is gone (a fresh clone), and run_rows does not run a
    run whose record says it finished."""
    from platform.run import FINISHED

    run_dir, records = tmp_path / "runs" / "k1", tmp_path / "records"
    run_dir.mkdir(parents=True)
    (run_dir / "metrics.jsonl").write_text(
        json.dumps({"step": 0, "metrics": {"eval/success": 0.25, "eval/dead_tanh_fraction": 1.0}}) + "\n"
    )
    assert study.run_record(records, "k1", run_dir) == (
        [{"episodes": 0, "success": 0.25, "dead_tanh_fraction": 1.0}],
        False,
    )
    (run_dir / FINISHED).write_text("{}")
    evals, finished = study.run_record(records, "k1", run_dir)
    assert finished and json.loads((records / "k1.json").read_text())["finished"] is True
    for path in sorted(run_dir.iterdir()):
        path.unlink()
    run_dir.rmdir()
    assert study.run_record(records, "k1", run_dir) == (evals, True)
    assert study.run_record(records, "k2", tmp_path / "runs" / "k2") == ([], False)  # neither: not started

    (records / "k2.json").write_text((records / "k1.json").read_text())  # a record filed under another key
    with pytest.raises(SystemExit, match=r"damaged run record .*k2.json: holds run key k1"):
        study.run_record(records, "k2", tmp_path / "runs" / "k2")
    (records / "k2.json").write_text('{"run_key": "k2", "finished"')
    with pytest.raises(SystemExit, match=r"damaged run record .*k2.json"):
        study.run_record(records, "k2", tmp_path / "runs" / "k2")

    # run_rows skips a run finished by its record alone, and runs it when its record is not there
    common = [*saturation_study.common_overrides(saturation_study.SATURATION, 40), "seed=0"]
    key, planned_dir = study.planned(common)
    assert not planned_dir.exists()
    started = []
    monkeypatch.setattr(study, "run_cli", lambda overrides, log: started.append(overrides) or 0.0)
    row = study.Row("r", "r", [], seeds=1)
    study.run_rows([row], [0], common[:-1], tmp_path / "log", records)
    assert started == [common]
    (records / f"{key}.json").write_text(json.dumps({"run_key": key, "finished": True, "evaluations": evals}))
    study.run_rows([row], [0], common[:-1], tmp_path / "log", records)
    assert started == [common]


@pytest.mark.parametrize(
    "records",
    [
        td3_bridge.RESULTS / "runs",
        saturation_study.RESULTS / saturation_study.SATURATION["records"],
        saturation_study.RESULTS / saturation_study.CURVES["records"],
    ],
    ids=["bridge", "saturation", "curves"],
)
def test_run_records_can_be_committed(records):
    """The records exist to be committed: git must not ignore them (a `runs/` pattern meant for the run
    directories once did). The run directories themselves stay ignored."""
    if not (study.ROOT / ".git").exists():
        pytest.skip("not a git checkout")

    def ignored(path: Path) -> bool:
        return subprocess.run(["git", "-C", str(study.ROOT), "check-ignore", "-q", str(path)]).returncode == 0

    assert not ignored(records / "0123456789abcdef.json")
    assert ignored(study.ROOT / "runs" / "td3-bridge" / "0123456789abcdef" / "metrics.jsonl")


def test_bridge_rows_compose_as_intended():
    # network=mlp defaults to glorot-uniform, so alone it is pinned to the reference's init; with the glorot row it
    # is not
    assert td3_bridge.compose(["thesis_networks"]) == ["network=mlp", "network.init=torch_default"]
    assert td3_bridge.compose(["glorot", "thesis_networks"]) == ["network.init=glorot_uniform", "network=mlp"]
    rows = td3_bridge.configurations("both", None)
    chain = [r for r in rows if r.id.startswith("cumulative:")]
    assert len(chain) == len(td3_bridge.ROWS) - len(td3_bridge.NOT_IN_CHAIN) + 1  # + the chain with policy LR 1e-4
    assert "network.policy_lr=0.0001" not in chain[-2].overrides and "network.policy_lr=0.0001" in chain[-1].overrides
    assert [r.id for r in td3_bridge.configurations("alone", ["glorot"])] == ["alone:glorot"]


def test_the_bridge_table_keeps_both_worlds_and_a_dry_run_writes_none(tmp_path):
    def bridge(*args):
        command = [sys.executable, str(study.ROOT / "bench" / "td3_bridge.py"), "--out", str(tmp_path), *args]
        subprocess.run(command, cwd=study.ROOT, check=True, capture_output=True)

    bridge("--world", "arm", "--rows", "glorot", "--dry-run")
    assert not (tmp_path / "table.md").exists()
    bridge("--world", "arm", "--seeds", "0", "--table-only")
    table = (tmp_path / "table.md").read_text()
    assert "## cartpole:" in table and "## arm:" in table
    assert (tmp_path / td3_bridge.PLOT).stat().st_size > 0


def test_the_bridge_summary_puts_the_arm_return_beside_its_success():
    """Arm success counts episodes that start at the goal (chance, about 1 in 16), so the arm rows show the return
    too; saturated = more than half the action components dead at that evaluation."""
    import td3_bridge

    def run(final_return, final_success, dead_at_160):
        return [
            {"episodes": e, "return": final_return, "success": final_success, "dead_tanh_fraction": d}
            for e, d in ((40, 0.0), (160, dead_at_160), (400, 0.0))
        ]

    summary = td3_bridge.summarize([run(-5.0, 0.0, 0.9), run(-1.0, 0.25, 0.5)], ("return", "success"))
    assert summary["final"] == "-3.00 / 12.5%" and summary["seeds"] == 2
    assert summary["saturated"] == {40: "0/2", 160: "1/2", 400: "0/2"}
    assert summary["saturated_share"] == {40: 0.0, 160: 0.5, 400: 0.0}  # what the plot draws
    assert summary["final_means"] == {"return": -3.0, "success": 0.125}
    assert td3_bridge.summarize([run(480.0, 0.0, 0.0)], ("return",))["final"] == "480.0"


def test_saturation_study_rows():
    rows = saturation_study.saturation_rows("from_new")
    assert [r.seeds for r in rows[:2]] == [16, 16] and rows[2].overrides == ["agent.actor_first_round=0"]
    # a row that sets a key to the value its base already has would only repeat the base
    assert saturation_study.differs([], "agent.actor_first_round", "0")  # the thesis preset's is 1
    assert not saturation_study.differs([], "agent.actor_first_round", "1")
    assert not saturation_study.differs(["experiment=previous_defaults"], "agent.actor_first_round", "0")
    both = saturation_study.saturation_rows("both")
    assert len(both) <= 2 + 2 * len(saturation_study.DIFFERENCES) + 3
    assert [(r.overrides, r.seeds) for r in both[-3:]] == [
        (["exploration.p_explore=1.0"], 8),
        (["precision=bf16"], 4),
        (["network=low_lr"], 4),
    ]


@pytest.mark.parametrize(
    "name, rows, config",
    [
        ("saturation", lambda: saturation_study.saturation_rows("both"), saturation_study.SATURATION),
        ("curves", saturation_study.curve_rows, saturation_study.CURVES),
    ],
)
def test_a_study_sweep_is_the_study(name, rows, config):
    """sweeps/saturation_study.yaml and sweeps/curves_20k_original.yaml are what the bench writes, and each expands
    to its study's runs: the same run keys, so a cluster's sweep fills the directories that `--table-only` reads."""
    from platform.sweep import expand, load_sweep

    path = saturation_study.SWEEPS[name]
    assert path.read_text() == saturation_study.sweep_file(name)
    common = saturation_study.common_overrides(config, config["episodes"])
    expected = {study.planned([*common, *row.overrides, f"seed={seed}"])[0] for row in rows() for seed in (0, 1)}
    assert {run.key for run in expand(load_sweep(path.stem), ["seeds=2"])} == expected  # 2 seeds: seconds


def test_the_bridge_sweep_is_the_bridge():
    """sweeps/td3_bridge.yaml is what the bench writes, and it expands to the bench's platform runs in both worlds
    (every row but SB3's): the same run keys, so a cluster's sweep fills what `--table-only` reads."""
    from platform.sweep import expand, load_sweep

    assert td3_bridge.SWEEP.read_text() == td3_bridge.sweep_file(list(td3_bridge.WORLDS), 8)
    expected = {
        study.planned([*td3_bridge.world_overrides(world), *row.overrides, "seed=0"])[0]
        for world in td3_bridge.WORLDS
        for row in td3_bridge.configurations("both", None)
        if row.id != "alone:sb3_rounds"
    }
    assert {run.key for run in expand(load_sweep("td3_bridge"), ["seeds=1"])} == expected


def test_first_actor_steps_sees_the_actor_start_in_round_1(one_thread):
    """The diagnostic runs the real training step: with the original code's schedule round 0 trains the critic
    only, round 1 trains the actor on every update; each actor step's view is a share, a norm and a move."""
    steps, rounds = first_actor_steps.run_seed(0, 2, ["env.num_envs=4", "buffer.capacity=2000"])
    assert [r["actor_steps"] for r in rounds][0] == 0 and rounds[1]["actor_steps"] > 0
    assert len(steps) == rounds[1]["actor_steps"] and {s["round"] for s in steps} == {1}
    for step in steps:
        assert 0.0 <= step["sign_agreement"] <= 1.0 and 0.0 <= step["dead_share_after"] <= 1.0
        assert step["grad_norm"] > 0 and step["median_abs_pre_after"] > 0
    # the step itself is the agent's: the pre-activations move, and mostly the way the critic pushes them
    assert steps[-1]["median_abs_pre_after"] != steps[0]["median_abs_pre_before"]
    assert sum(s["pre_move_along_push"] for s in steps) > 0
