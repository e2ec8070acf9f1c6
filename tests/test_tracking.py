"""platform.tracking against real MLflow on a real sqlite file (no mocks)."""

import json
import socket
import subprocess
import sys
from pathlib import Path
from platform.tracking import (
    RunTracker,
    default_tracking_uri,
    flatten_config,
    git_info,
    run_key,
)

import pytest
from mlflow import MlflowClient
from mlflow.exceptions import MlflowException
from omegaconf import OmegaConf

CFG = {"agent": {"name": "td3", "lr": 0.001, "hidden": [256, 256]}, "env": {"id": "arm"}, "seed": 3}


def make_tracker(uri, run_dir, key="k0", experiment="exp", params=None, **kwargs):
    return RunTracker(
        uri, experiment, run_dir, key, f"run-{key}", {"algo": "td3"}, params or {"agent.lr": "0.001"}, **kwargs
    )


def test_flatten_config_nested_dicts_and_lists():
    cfg = {**CFG, "empty": {}, "notes": "x" * 7000, "flag": None}
    flat = flatten_config(OmegaConf.create(cfg))
    assert flat["agent.name"] == "td3"
    assert flat["agent.lr"] == "0.001"
    assert json.loads(flat["agent.hidden"]) == [256, 256]
    assert flat["env.id"] == "arm" and flat["seed"] == "3"
    assert flat["empty"] == "{}" and flat["flag"] == "None"
    assert len(flat["notes"]) == 6000
    assert flatten_config(cfg) == flat


def test_run_key_stable_and_sensitive():
    key = run_key(CFG, seed=0)
    assert len(key) == 16 and int(key, 16) >= 0
    reordered = {"env": CFG["env"], "seed": 3, "agent": dict(reversed(list(CFG["agent"].items())))}
    assert run_key(reordered, seed=0) == key
    assert run_key(OmegaConf.create(CFG), seed=0) == key
    assert run_key(CFG, seed=1) != key
    assert run_key({**CFG, "agent": {**CFG["agent"], "lr": 0.002}}, seed=0) != key
    noise = {"tracking": {"uri": "x"}, "resume": True, "progress": False, "launcher": {"n": 2}, "hydra": {}}
    assert run_key({**CFG, **noise}, seed=0) == key


def test_git_info(tmp_path):
    assert git_info(tmp_path) == {"git_commit": "unknown", "git_dirty": "unknown"}
    git = ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], check=True)
    (tmp_path / "f").write_text("1")
    subprocess.run([*git, "add", "f"], check=True)
    subprocess.run([*git, "commit", "-qm", "c"], check=True)
    info = git_info(tmp_path)
    assert len(info["git_commit"]) == 40 and info["git_dirty"] == "false"
    (tmp_path / "f").write_text("2")
    assert git_info(tmp_path)["git_dirty"] == "true"


def test_default_tracking_uri_is_absolute(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert default_tracking_uri("db") == f"sqlite:///{tmp_path / 'db' / 'mlflow.db'}"


def test_log_and_read_back(tracking_store, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # artifacts must not follow the cwd
    tracker = make_tracker(tracking_store, tmp_path / "run", key="readback")
    run_id = tracker.start()
    logged = {step: {"loss": 1.0 / (step + 1), "episodes": float(step * 10)} for step in range(5)}
    for step, metrics in logged.items():
        tracker.log_metrics(metrics, step)
    tracker.finish()

    client = MlflowClient(tracking_store)
    run = client.get_run(run_id)
    assert run.info.status == "FINISHED"
    assert run.data.params == {"agent.lr": "0.001"}
    assert run.data.tags["run_key"] == "readback" and run.data.tags["algo"] == "td3"
    assert run.data.tags["host"] == socket.gethostname()
    assert {"git_commit", "git_dirty"} <= run.data.tags.keys()
    artifacts_root = Path(tracking_store.removeprefix("sqlite:///")).parent / "mlartifacts" / "exp"
    assert run.info.artifact_uri.startswith(artifacts_root.as_uri())
    for key in ("loss", "episodes"):
        history = client.get_metric_history(run_id, key)
        assert sorted((m.step, m.value) for m in history) == [(s, m[key]) for s, m in logged.items()]
    assert [r["metrics"] for r in tracker.metrics_history()] == list(logged.values())


def test_resume_by_run_key(tracking_store, tmp_path):
    first = make_tracker(tracking_store, tmp_path / "run", key="resume")
    run_id = first.start()
    for step in range(3):
        first.log_metrics({"loss": float(step)}, step)
    first.finish("KILLED")

    # A changed param value must not raise on resume: params are skipped there.
    second = make_tracker(tracking_store, tmp_path / "run", key="resume", params={"agent.lr": "0.5"})
    assert second.start() == run_id and second.resumed
    client = MlflowClient(tracking_store)
    assert client.get_run(run_id).info.status == "RUNNING"
    for step in range(3, 5):
        second.log_metrics({"loss": float(step)}, step)
    second.finish()

    assert [m.step for m in client.get_metric_history(run_id, "loss")] == [0, 1, 2, 3, 4]
    assert client.get_run(run_id).data.params == {"agent.lr": "0.001"}
    assert [r["step"] for r in second.metrics_history()] == [0, 1, 2, 3, 4]


def test_truncate_history_and_torn_tail(tracking_store, tmp_path):
    tracker = make_tracker(tracking_store, tmp_path / "run", key="truncate")
    tracker.start()
    for step in range(5):
        tracker.log_metrics({"loss": float(step)}, step)
    tracker.truncate_history(2)
    assert [r["step"] for r in tracker.metrics_history()] == [0, 1, 2]

    with open(tracker.metrics_path, "a") as f:
        f.write('{"step": 3, "metr')  # killed mid-write
    assert [r["step"] for r in tracker.metrics_history()] == [0, 1, 2]
    tracker.start()  # resume repairs the file before appending
    tracker.log_metrics({"loss": 3.0}, 3)
    assert [r["step"] for r in tracker.metrics_history()] == [0, 1, 2, 3]
    tracker.finish()


def test_unreachable_store_never_raises_and_replays(tmp_path, monkeypatch, capsys):
    # A fresh connection per session, so moving the db away really cuts the store off.
    monkeypatch.setenv("MLFLOW_SQLALCHEMYSTORE_POOLCLASS", "NullPool")
    db_dir = tmp_path / "db"
    tracker = make_tracker(default_tracking_uri(db_dir), tmp_path / "run", retries=1, backoff_s=0.01)
    run_id = tracker.start()
    tracker.log_metrics({"loss": 0.0}, 0)

    db_dir.rename(tmp_path / "db_away")
    for step in range(1, 4):
        tracker.log_metrics({"loss": float(step)}, step)
    warnings = [line for line in capsys.readouterr().err.splitlines() if line]
    assert len(warnings) == 1 and warnings[0].startswith("[tracking] warning:")
    assert [r["step"] for r in tracker.metrics_history()] == [0, 1, 2, 3]

    (tmp_path / "db_away").rename(db_dir)
    tracker.log_metrics({"loss": 4.0}, 4)
    tracker.finish()
    history = MlflowClient(default_tracking_uri(db_dir)).get_metric_history(run_id, "loss")
    assert sorted((m.step, m.value) for m in history) == [(s, float(s)) for s in range(5)]


def test_start_fails_fast_on_closed_port(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    tracker = make_tracker(f"http://127.0.0.1:{port}", tmp_path / "run", retries=1, backoff_s=0.01)
    with pytest.raises(MlflowException):
        tracker.start()
    tracker.finish()  # no run: nothing to do, no error


@pytest.mark.parametrize(("error", "status"), [(RuntimeError, "FAILED"), (KeyboardInterrupt, "KILLED")])
def test_context_manager_status(tracking_store, tmp_path, error, status):
    tracker = make_tracker(tracking_store, tmp_path / "run", key=f"ctx-{status}")
    with pytest.raises(error):
        with tracker:
            tracker.log_metrics({"loss": 1.0}, 0)
            raise error()
    assert MlflowClient(tracking_store).get_run(tracker.run_id).info.status == status


def test_learning_curve_artifact(tracking_store, tmp_path):
    tracker = make_tracker(tracking_store, tmp_path / "run", key="curve")
    with tracker:
        for step in range(10):
            tracker.log_metrics({"episodes": float(step), "return": float(step**2)}, step)
        png = tracker.log_figure_learning_curve("episodes", ["return"], tmp_path / "run" / "curve.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "curve.png" in [a.path for a in MlflowClient(tracking_store).list_artifacts(tracker.run_id)]


def test_learning_curve_stacks_one_panel_per_entry(tracking_store, tmp_path):
    """Success and return live on different scales: each entry of `panels` gets its own axes, stacked."""
    tracker = make_tracker(tracking_store, tmp_path / "run", key="panels")
    with tracker:
        for step in range(5):
            tracker.log_metrics(
                {"eval/success": 0.1 * step, "eval/success_final": 0.05 * step, "eval/return": 100.0 * step}, step
            )
        one = tracker.log_figure_learning_curve("step", [["eval/success", "eval/success_final"]], tmp_path / "one.png")
        two = tracker.log_figure_learning_curve(
            "step", [["eval/success", "eval/success_final"], "eval/return"], tmp_path / "two.png"
        )

    def height(png):
        return int.from_bytes(png.read_bytes()[20:24], "big")  # PNG IHDR: width, then height

    assert (height(one), height(two)) == (400, 650)  # 100 dpi x (1.5 + 2.5 per panel) inches


STARTER = r"""
import sys
sys.path.insert(0, sys.argv[1])
from pathlib import Path
from platform.tracking import RunTracker
tracker = RunTracker(sys.argv[2], "race", Path(sys.argv[3]), sys.argv[4], sys.argv[4], {}, {"a": "1"})
tracker.start()
tracker.log_metrics({"x": 1.0}, step=0)
tracker.finish()
"""


@pytest.mark.e2e
def test_processes_creating_one_new_sqlite_store_at_once_all_succeed(tmp_path):
    """Without the creation lock, MLflow's schema migration races ("Online migration expected...")."""
    uri = f"sqlite:///{tmp_path}/fresh.db"
    root = str(Path(__file__).resolve().parents[1])
    processes = [
        subprocess.Popen(
            [sys.executable, "-c", STARTER, root, uri, str(tmp_path / f"run{i}"), f"key{i}"],
            stderr=subprocess.PIPE,
            text=True,
        )
        for i in range(3)
    ]
    errors = [p.communicate()[1] for p in processes]
    assert [p.returncode for p in processes] == [0, 0, 0], errors
    client = MlflowClient(uri)
    runs = client.search_runs([client.get_experiment_by_name("race").experiment_id])
    assert sorted(r.data.tags["run_key"] for r in runs) == ["key0", "key1", "key2"]


def test_running_scores_by_hand():
    from platform.tracking import running_scores

    history = [
        {"step": 0, "metrics": {"eval/success": 0.0, "eval/success_final": 0.0}},
        {"step": 4, "metrics": {"train/critic_loss": 1.0}},
        {"step": 8, "metrics": {"eval/success": 0.5, "eval/success_final": 0.25}},
        {
            "step": 8,
            "metrics": {"eval/success": 0.6, "eval/success_final": 0.5},
        },  # re-logged after a resume: the last counts
        {"step": 16, "metrics": {"eval/success": 0.9, "eval/success_final": 0.9}},
    ]
    assert running_scores(history, 8) == pytest.approx({"score/success_mean": 30.0, "score/success_final_mean": 25.0})
    assert running_scores(history, 16) == pytest.approx(
        {"score/success_mean": 50.0, "score/success_final_mean": 46.666666}
    )
    assert running_scores(history[1:2], 4) == {}


def test_experiments_open_in_the_model_training_view_and_runs_record_what_results_depend_on(tracking_store, tmp_path):
    """MLflow 3's UI shows an experiment in its GenAI view unless the tag mlflow.experimentKind says otherwise; an
    experiment made before the platform set it gets it at the next run."""
    from platform.tracking import EXPERIMENT_KIND_TAG

    client = MlflowClient(tracking_store)
    old = client.create_experiment("made-elsewhere")
    for experiment in ("fresh", "made-elsewhere"):
        tracker = make_tracker(tracking_store, tmp_path / experiment, key=f"kind-{experiment}", experiment=experiment)
        with tracker:
            tracker.log_metrics({"eval/success": 0.5, "eval/success_final": 0.0}, 0)
            tracker.log_running_score(0)
        assert client.get_experiment_by_name(experiment).tags[EXPERIMENT_KIND_TAG[0]] == "custom_model_development"
    assert client.get_experiment(old).tags[EXPERIMENT_KIND_TAG[0]] == "custom_model_development"
    run = client.get_run(tracker.run_id)
    import torch

    assert (
        run.data.tags["torch_version"] == torch.__version__.split("+")[0]
        or run.data.tags["torch_version"] == torch.__version__
    )
    assert run.data.tags["mujoco_version"] == "4.0.1" and run.data.tags["dm_control_version"] == "1.0.52"
    assert run.data.tags["cpu_model"] and run.data.tags["cpu_model"] != "unknown"
    assert run.data.metrics["score/success_mean"] == 50.0 and run.data.metrics["score/success_final_mean"] == 0.0


CHROMIUM = next((path for path in ("/usr/bin/chromium", "/usr/bin/chromium-browser") if Path(path).exists()), None)


@pytest.mark.slow
@pytest.mark.e2e
@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (apt-get install chromium)")
def test_the_printed_address_opens_the_runs_table_in_a_real_browser(tmp_path):
    """MLflow 3.18's UI in headless Chromium: the address runs and sweeps print shows the runs table; the bare
    experiment address shows the GenAI onboarding page instead (why the address carries workflowType)."""
    from platform.launch import local_tracking_server
    from platform.tracking import ui_address

    with local_tracking_server(default_tracking_uri(tmp_path), tmp_path / "artifacts") as uri:
        tracker = make_tracker(uri, tmp_path / "run", key="browser", experiment="browser")
        with tracker:
            tracker.log_metrics({"eval/success": 0.5}, 0)

        def page(address: str) -> str:
            return subprocess.run(
                [
                    CHROMIUM,
                    "--headless",
                    "--no-sandbox",
                    "--disable-gpu",
                    "--disable-background-networking",
                    "--no-first-run",
                    f"--user-data-dir={tmp_path / 'profile'}",
                    "--virtual-time-budget=20000",
                    "--dump-dom",
                    address,
                ],
                capture_output=True,
                text=True,
                timeout=180,
            ).stdout

        runs_page = page(ui_address(tracker.experiment_id, uri))
        assert "matching run" in runs_page and "run-browser" in runs_page and "Send your first trace" not in runs_page
        assert "Send your first trace" in page(f"{uri}/#/experiments/{tracker.experiment_id}")
