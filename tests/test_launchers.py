"""The submitit launchers: a sweep's runs as submitit jobs on this machine, and as SLURM jobs on a real
one-node cluster on loopback that the test setup starts (tests/slurm_cluster.py)."""

import importlib.util
import json
import os
import re
import signal
import subprocess
import sys
import sysconfig
import threading
import time
from pathlib import Path
from platform.build import ConfigError
from platform.launch import (
    free_port,
    launch,
    local_tracking_server,
    submitit_executor,
    validate_launcher,
    wait_for_slurm,
)
from platform.run import run_identity
from platform.sweep import compose_run, load_sweep, run_sweep

import cloudpickle
import pytest
import slurm_cluster
from mlflow import MlflowClient

from conftest import ROOT, platform_command

pytestmark = pytest.mark.e2e  # sweeps through the submitit launchers and a real SLURM cluster
SLURM_RESOURCES = [
    "launcher=slurm",
    f"launcher.partition={slurm_cluster.PARTITION}",
    "launcher.cpus_per_task=1",
    "launcher.mem_gb=1",
    "launcher.timeout_min=30",
]


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    """The loopback cluster's client environment (SLURM_CONF); a clear failure, not a skip, without SLURM."""
    missing = slurm_cluster.missing_programs()
    if missing:
        pytest.fail(
            f"SLURM is not installed (missing {', '.join(missing)}); .ci/run installs it: "
            "apt-get install slurmctld slurmd slurm-client munge",
            pytrace=False,
        )
    with slurm_cluster.loopback_cluster(tmp_path_factory.mktemp("slurm")) as env:
        yield env


def sweep_command(tmp_path: Path, *overrides: str) -> list[str]:
    """The smoke grid at 4 episodes a run, one thread each, no closing video, storing under tmp_path."""
    smoke = [
        "seeds=1",
        "budget.episodes=4",
        "progress=false",
        "threads=1",
        "env.num_threads=1",
        "tracking.video_episodes=0",
    ]
    return platform_command("sweep=smoke_grid", *smoke, *overrides, store=tmp_path)


def assert_sweep_runs_once(tmp_path: Path, command: list[str], env: dict | None = None) -> str:
    """All 3 runs of the smoke grid finish once, tagged as the sweep's children; a rerun skips them all."""
    first = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    assert "3 runs, 0 finished, 3 to run" in first.stdout
    assert "run(s) failed" not in first.stdout, first.stdout[-3000:]
    second = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
    assert second.returncode == 0, second.stderr[-3000:]
    assert "3 runs, 3 finished, 0 to run" in second.stdout

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment = client.get_experiment_by_name("smoke_grid")
    runs = client.search_runs([experiment.experiment_id])
    children = [r for r in runs if r.data.tags.get("kind") != "sweep"]
    parents = [r for r in runs if r.data.tags.get("kind") == "sweep"]
    assert len(parents) == 1
    assert len(children) == 3 and len({r.data.tags["run_key"] for r in children}) == 3
    for child in children:
        assert child.info.status == "FINISHED"
        assert child.data.tags["mlflow.parentRunId"] == parents[0].info.run_id
        assert {"row", "param", "value", "seed", "run_key"} <= set(child.data.tags)
    return first.stdout


def test_bad_launcher_config_is_one_line_naming_the_key(tmp_path):
    where = [f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/mlflow.db"]
    bad = {
        "launcher=submitit_local launcher.workers=0": "launcher.workers: expected a positive int",
        "launcher=slurm launcher.mem_gb=-2": "launcher.mem_gb: expected a positive number",
        "launcher=slurm launcher.timeout_min=1.5": "launcher.timeout_min: expected a positive int",
        "launcher=slurm launcher.partition=''": "launcher.partition: expected a partition name",
        "launcher=slurm launcher.tracking_host=0.0.0.0": "launcher.tracking_host: expected an address",
        "launcher.name=pbs": "launcher: unknown launcher 'pbs'",
        "launcher=slurm +launcher.acount=myproject": "launcher.acount: not a key of launcher slurm",
        "launcher=slurm launcher.exclusive=yes": "launcher.exclusive: expected true or false",
        "launcher=slurm launcher.gpus_per_node=-1": "launcher.gpus_per_node: expected a non-negative int",
        "launcher=slurm launcher.qos=''": "launcher.qos: expected a qos name or null",
        "launcher=slurm +launcher.additional_parameters.account=p": (
            "launcher.additional_parameters.account: set it through its own launcher key"
        ),
        "launcher=slurm launcher.tracking_port=80": "launcher.tracking_port: expected a port in 1024-65535",
        "launcher=slurm launcher.detach=1": "launcher.detach: expected true or false",
        "launcher=submitit_local launcher.python=''": "launcher.python: expected the command",
    }
    for overrides, message in bad.items():
        with pytest.raises(ConfigError, match=f"^{message}"):
            validate_launcher(compose_run(overrides.split()).launcher)
    with pytest.raises(ConfigError, match="^launcher.workers: expected a positive int"):
        run_sweep(load_sweep("smoke_grid"), ["launcher=slurm", "launcher.workers=-1", *where])
    assert not (tmp_path / "mlflow.db").exists()  # the sweep checked before it started anything
    out = subprocess.run(
        platform_command("sweep=smoke_grid", "launcher=pbs", store=tmp_path),
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "config error: launcher: no 'pbs' in conf/launcher/ (available: local, slurm, submitit_local)"
    ]
    mistyped = subprocess.run(
        platform_command("sweep=smoke_grid", "launcher=slurm", "launcher.acount=p", store=tmp_path),
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert mistyped.returncode == 2
    assert mistyped.stderr.strip().splitlines() == [
        "config error: launcher.acount: not a key of launcher (did you mean account?)"
    ]


def test_sbatch_keys_reach_the_job_script(tmp_path):
    launcher = compose_run(
        [
            "launcher=slurm",
            "launcher.account=thesis",
            "launcher.qos=long",
            "launcher.gpus_per_node=1",
            "launcher.constraint=avx512",
            "launcher.exclusive=true",
            "launcher.python=/opt/wrapped/python",
            f"output_dir={tmp_path}",
        ]
    ).launcher
    validate_launcher(launcher)
    executor = submitit_executor(launcher, "keys")._executor
    script = executor._make_submission_file_text("COMMAND", "0").splitlines()
    for line in (
        "#SBATCH --account=thesis",
        "#SBATCH --qos=long",
        "#SBATCH --gpus-per-node=1",
        "#SBATCH --constraint=avx512",
        "#SBATCH --exclusive",
        f"#SBATCH --chdir={ROOT}",
    ):
        assert line in script
    assert executor._submitit_command_str.startswith("/opt/wrapped/python -u -m submitit.core._submit")
    defaults = submitit_executor(compose_run(["launcher=slurm", f"output_dir={tmp_path}"]).launcher, "keys")._executor
    default_script = defaults._make_submission_file_text("COMMAND", "0")
    assert not any(
        option in default_script for option in ("--account", "--qos", "--gpus", "--constraint", "--exclusive")
    )
    assert defaults._submitit_command_str.startswith(f"{sys.executable} -u -m submitit.core._submit")


def test_launcher_on_a_single_run_is_one_line_and_help_lists_the_commands(tmp_path):
    for override in ("launcher=slurm", "launcher.workers=4"):
        for mode in ([], ["-m"]):
            out = subprocess.run(
                [sys.executable, "-m", "platform", *mode, "budget=smoke", override, f"output_dir={tmp_path}/runs"],
                cwd=ROOT,
                capture_output=True,
                text=True,
            )
            assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr
            assert out.stderr.startswith(f"config error: launcher: '{override}' applies to sweeps only")
    assert not (tmp_path / "runs").exists()
    usage = subprocess.run(
        [sys.executable, "-m", "platform", "help"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout
    for command in ("sweep=NAME", "status sweep=NAME", "report sweep=NAME", "list", "render run=", "help"):
        assert f"python -m platform {command}" in usage


@pytest.mark.slow
def test_submitit_local_runs_the_sweep_once_and_rerun_skips(tmp_path):
    assert_sweep_runs_once(tmp_path, sweep_command(tmp_path, "launcher=submitit_local"))
    folder = tmp_path / "runs" / "smoke_grid" / "_submitit"
    assert len(list(folder.glob("*_result.pkl"))) == 3  # each run was a submitit job


@pytest.mark.slow
def test_slurm_runs_the_sweep_once_and_rerun_skips(tmp_path, slurm):
    stdout = assert_sweep_runs_once(
        tmp_path, sweep_command(tmp_path, *SLURM_RESOURCES, "launcher.workers=2"), env=slurm
    )
    array_id = stdout.split("submitted 3 SLURM job(s) as job ")[1].split(" ")[0]
    script = (tmp_path / "runs" / "smoke_grid" / "_submitit" / f"{array_id}_submission.sh").read_text()
    assert "#SBATCH --array=0-2%2" in script and f"#SBATCH --partition={slurm_cluster.PARTITION}" in script
    assert f"#SBATCH --chdir={ROOT}" in script
    listed = subprocess.run(
        ["squeue", "--noheader", "--array", "--states=all", "--format=%i %T", f"--jobs={array_id}"],
        env=slurm,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split("\n")
    assert sorted(line for line in listed if line) == [f"{array_id}_{i} COMPLETED" for i in range(3)]


def job_platform_probe() -> dict:
    """Runs inside a SLURM job: the stdlib platform API through whichever `platform` the job imported."""
    import os
    import platform

    import mlflow
    import numpy
    import torch

    return {
        "file": platform.__file__,
        "is_package": hasattr(platform, "__path__"),
        "cwd": os.getcwd(),
        "job_id": os.environ.get("SLURM_JOB_ID"),
        "system": platform.system(),
        "python_version": platform.python_version(),
        "uname": list(platform.uname()),
        "machine": platform.machine(),
        "versions": [torch.__version__, mlflow.__version__, numpy.__version__],
    }


@pytest.mark.slow
def test_stdlib_platform_api_inside_a_slurm_job(tmp_path, slurm, monkeypatch):
    monkeypatch.setenv("SLURM_CONF", slurm["SLURM_CONF"])
    launcher = compose_run([*SLURM_RESOURCES, f"output_dir={tmp_path}"]).launcher
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the job cannot import this test module
    try:
        job = submitit_executor(launcher, "platform-probe").submit(job_platform_probe)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert wait_for_slurm([job], poll_s=1) == [None]
    result = job.result()

    spec = importlib.util.spec_from_file_location(
        "stdlib_platform", Path(sysconfig.get_paths()["stdlib"]) / "platform.py"
    )
    stdlib = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stdlib)
    import mlflow
    import numpy
    import torch

    assert (
        result["is_package"] and result["file"] == str(ROOT / "platform" / "__init__.py") and result["cwd"] == str(ROOT)
    )
    assert result["job_id"] == job.job_id
    assert (result["system"], result["python_version"], result["machine"]) == (
        stdlib.system(),
        stdlib.python_version(),
        stdlib.machine(),
    )
    assert result["uname"] == list(stdlib.uname())
    assert result["versions"] == [torch.__version__, mlflow.__version__, numpy.__version__]


def wait_for_checkpoint_after_eval(run_dir: Path, step: int, timeout_s: float = 600) -> None:
    """Until the checkpoint saved right after the evaluation at `step` is on disk (it is replaced atomically)."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        metrics, checkpoint = run_dir / "metrics.jsonl", run_dir / "checkpoint.pt"
        lines = metrics.read_text().split("\n")[:-1] if metrics.exists() else []  # not a line being written
        records = [json.loads(line) for line in lines]
        evaluated = [r["time"] for r in records if r["step"] == step and "eval/success" in r["metrics"]]
        if evaluated and checkpoint.exists() and checkpoint.stat().st_mtime > evaluated[0]:
            return
        time.sleep(0.5)
    raise AssertionError(f"no checkpoint after the evaluation at step {step} in {run_dir}")


@pytest.mark.slow
def test_preempted_slurm_job_is_requeued_and_resumes_from_its_checkpoint(tmp_path, slurm, monkeypatch):
    """submitit's preemption signal (USR2) mid-run: the job requeues itself, the run resumes from its last
    checkpoint in the same MLflow run and finishes once, with every evaluation logged once."""
    monkeypatch.setenv("SLURM_CONF", slurm["SLURM_CONF"])
    cfg = compose_run(
        [
            *SLURM_RESOURCES,
            "budget=smoke",
            "budget.episodes=24",  # 5 rounds still to train when the signal comes, so it comes mid-run
            "budget.eval_every_rounds=1",
            "progress=false",
            "threads=1",
            "env.num_threads=1",
            "tracking.video_episodes=0",
            f"output_dir={tmp_path}/runs",
            "tracking.experiment=preemption",
        ]
    )
    key, run_dir = run_identity(cfg)
    codes = []
    with local_tracking_server(f"sqlite:///{tmp_path}/mlflow.db", tmp_path / "_server") as uri:
        sweep = threading.Thread(
            target=lambda: codes.extend(launch([(key, cfg, {"row": "preempted"})], cfg.launcher, uri)), daemon=True
        )
        sweep.start()
        wait_for_checkpoint_after_eval(run_dir, step=4)  # then rounds 2 to 6 of 6 are still to train
        job_id = next((tmp_path / "runs" / "preemption" / "_submitit").glob("*_submission.sh")).name.split("_")[0]
        subprocess.run(["scancel", "--signal=USR2", job_id], env=slurm, check=True)
        sweep.join(timeout=600)
    assert codes == [0]
    log = (tmp_path / "runs" / "preemption" / "_submitit" / f"{job_id}_0_log.out").read_text()  # both attempts
    # submitit's own "Requeued job" line races the SIGTERM of the requeue it asked for, and can be lost; SLURM's
    # restart count and the job's second start in the same log are the record
    assert "this job is preempted" in log and "Calling checkpoint method" in log
    assert log.count("Starting with JobEnvironment") == 2 and log.count("Job completed successfully") == 1
    job = subprocess.run(["scontrol", "show", "job", job_id], env=slurm, capture_output=True, text=True, check=True)
    assert "Restarts=1 " in job.stdout, job.stdout

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("preemption").experiment_id])
    assert len(runs) == 1 and runs[0].info.status == "FINISHED" and runs[0].data.tags["run_key"] == key
    records = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    evaluations = list(range(0, 25, 4))
    assert [r["step"] for r in records if "eval/success" in r["metrics"]] == evaluations  # resumed, not restarted
    assert sorted(m.step for m in client.get_metric_history(runs[0].info.run_id, "eval/success")) == evaluations


def wait_until(condition, what: str, timeout_s: float, poll_s: float = 2):
    deadline = time.time() + timeout_s
    while not (value := condition()):
        if time.time() > deadline:
            raise AssertionError(f"{what} within {timeout_s:.0f} s")
        time.sleep(poll_s)
    return value


@pytest.mark.slow
def test_detached_slurm_sweep_outlives_its_shell_behind_credentials(tmp_path, slurm):
    """launcher.detach=true: the sweep submits and returns; its whole session is killed right after the
    submission, yet every run finishes, logs every metric through the credentialed tracking server and is
    reported from another shell; a second invocation meanwhile submits nothing. The jobs' python is a
    wrapper in launcher.python's place (as `apptainer exec ... python` would be), which records its use."""
    used = tmp_path / "wrapper-used.log"
    wrapper = tmp_path / "python-wrapper"
    wrapper.write_text(f'#!/bin/sh\necho "$SLURM_JOB_ID $*" >> {used}\nexec {sys.executable} "$@"\n')
    wrapper.chmod(0o755)
    port = free_port()
    command = sweep_command(
        tmp_path,
        *SLURM_RESOURCES,
        "launcher.detach=true",
        "launcher.tracking_auth=true",
        f"launcher.python={wrapper}",
        f"launcher.tracking_port={port}",
    )
    env = {**slurm, "PYTHONUNBUFFERED": "1"}
    submitter = subprocess.Popen(
        command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True
    )
    printed = []
    for line in submitter.stdout:
        printed.append(line)
        if "submitted 3 SLURM job(s)" in line:
            break
    os.killpg(submitter.pid, signal.SIGKILL)  # the login shell and everything in its session go away
    submitter.wait()
    assert "3 runs, 0 finished, 3 to run" in "".join(printed), "".join(printed)[-3000:]
    array_id = "".join(printed).split("submitted 3 SLURM job(s) as job ")[1].split(" ")[0]
    server_dir = tmp_path / "runs" / "smoke_grid" / "_server"
    server = json.loads((server_dir / "server.json").read_text())
    assert server["uri"] == f"http://127.0.0.1:{port}"
    password = json.loads((server_dir / "credentials.json").read_text())["password"]
    assert password not in Path(f"/proc/{server['pid']}/cmdline").read_text()

    again = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
    assert again.returncode == 0, again.stdout[-3000:] + again.stderr[-3000:]
    assert re.search(r"3 runs, \d finished, 0 to run", again.stdout) and "submitted" not in again.stdout, again.stdout

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")

    def children():
        experiment = client.get_experiment_by_name("smoke_grid")
        runs = client.search_runs([experiment.experiment_id]) if experiment else []
        return [r for r in runs if r.data.tags.get("kind") != "sweep"]

    wait_until(
        lambda: len(children()) == 3 and all(r.info.status == "FINISHED" for r in children()), "3 FINISHED runs", 900
    )
    for child in children():  # every metric of metrics.jsonl reached MLflow through the authenticated server
        records = (
            (tmp_path / "runs" / "smoke_grid" / child.data.tags["run_key"] / "metrics.jsonl").read_text().splitlines()
        )
        for key in json.loads(records[-1])["metrics"]:
            steps = [json.loads(r)["step"] for r in records if key in json.loads(r)["metrics"]]
            assert sorted(m.step for m in client.get_metric_history(child.info.run_id, key)) == sorted(steps), key
        assert child.data.tags["mlflow.parentRunId"]

    def array_states():
        return subprocess.run(
            ["squeue", "--noheader", "--array", "--states=all", "--format=%i %T", f"--jobs={array_id}"],
            env=slurm,
            capture_output=True,
            text=True,
        ).stdout.split()

    wait_until(lambda: array_states()[1::2] == ["COMPLETED"] * 3, "the array's 3 jobs completing", 120)  # each run once
    jobs_of_wrapper = {line.split()[0] for line in used.read_text().splitlines() if "submitit.core._submit" in line}
    assert len(jobs_of_wrapper) == 3

    shell = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM", "MLFLOW"))}  # any other shell
    run_overrides = command[command.index("sweep=smoke_grid") + 1 :]
    for subcommand in ("status", "report"):
        out = subprocess.run(
            [sys.executable, "-m", "platform", subcommand, "sweep=smoke_grid", *run_overrides],
            cwd=ROOT,
            env=shell,
            capture_output=True,
            text=True,
        )
        assert out.returncode == 0, out.stderr[-3000:]
    assert (tmp_path / "runs" / "smoke_grid" / "_report").is_dir()

    wait_until(lambda: not (server_dir / "server.json").exists(), "the detached server stopping after the jobs", 120)
    assert (server_dir / "credentials.json").stat().st_mode & 0o777 == 0o600
    logs = [
        *(tmp_path / "runs" / "smoke_grid" / "_submitit").rglob("*"),
        *server_dir.glob("*.log"),
        *(tmp_path / "runs" / "smoke_grid" / "_launch").rglob("*"),
    ]
    assert any(path.name.endswith("_submission.sh") for path in logs)
    for path in logs:
        if path.is_file():
            assert password.encode() not in path.read_bytes(), path
    assert password not in "".join(printed) + again.stdout + again.stderr
