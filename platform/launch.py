"""Launchers for a sweep's runs: in-process, local worker processes, or submitit jobs (local or SLURM).

Every launcher but the in-process one runs each run in a process of its own, from the run's resolved config
written to a file, so that the process trains exactly what the sweep expanded, and logs to the sweep's MLflow
server: open on loopback, behind the sweep's credentials anywhere else. A detached SLURM sweep's server runs
in a session of its own and stops when the sweep's jobs have ended.
"""

from __future__ import annotations

import contextlib
import fcntl
import ipaddress
import json
import os
import secrets
import shlex
import shutil
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from platform import tracking
from platform.build import ConfigError
from platform.paths import ROOT

from omegaconf import DictConfig, OmegaConf, open_dict

LAUNCHERS = ("local", "submitit_local", "slurm")  # conf/launcher/<name>.yaml
SUBMITIT_CLUSTERS = {"submitit_local": "local", "slurm": "slurm"}
# squeue states of a job that may still run (a requeued job is pending again). A job in any other state, or
# one that squeue no longer lists, has ended.
SLURM_LIVE_STATES = {
    "PENDING",
    "CONFIGURING",
    "RUNNING",
    "COMPLETING",
    "REQUEUED",
    "REQUEUE_FED",
    "REQUEUE_HOLD",
    "RESIZING",
    "SIGNALING",
    "STAGE_OUT",
    "SUSPENDED",
    "STOPPED",
    "RESV_DEL_HOLD",
    "PREEMPTED",
}


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as probe:
        probe.bind((host, 0))
        return probe.getsockname()[1]


def is_loopback(host: str) -> bool:
    """Whether `host` names this machine's loopback interface (only processes on this machine reach it)."""
    try:
        return ipaddress.ip_address(socket.gethostbyname(host)).is_loopback
    except (OSError, ValueError):
        return False


CREDENTIALS_FILE = "credentials.json"  # in the server's directory; 0600, read by the sweep and its server only
TRACKING_USER = "sweep"


def sweep_credentials(server_dir: Path) -> dict[str, str]:
    """The tracking server's username and password for one sweep, generated at its first launch.

    The file is created with mode 0600 (its owner alone reads it) and reused by later launches of the same
    sweep, whose server's user store already holds the password. The password reaches the server and the
    jobs through their environment (`credentials_env`), never a command line."""
    path = server_dir / CREDENTIALS_FILE
    server_dir.mkdir(parents=True, exist_ok=True)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        if path.stat().st_mode & 0o077:
            raise ConfigError(f"launcher.tracking_auth: {path} is readable by others; chmod 600 it") from None
        return json.loads(path.read_text())
    # The secret key signs the web UI's CSRF tokens; it is the server's alone.
    credentials = {
        "username": TRACKING_USER,
        "password": secrets.token_urlsafe(32),
        "server_secret": secrets.token_urlsafe(32),
    }
    with os.fdopen(fd, "w") as out:
        json.dump(credentials, out)
    return credentials


def credentials_env(credentials: dict[str, str] | None) -> dict[str, str]:
    """The environment variables MLflow's client reads its basic-auth credentials from."""
    if credentials is None:
        return {}
    return {"MLFLOW_TRACKING_USERNAME": credentials["username"], "MLFLOW_TRACKING_PASSWORD": credentials["password"]}


@contextlib.contextmanager
def environment(variables: dict[str, str]):
    """`variables` in os.environ for the block (inherited by workers, submitit jobs and sbatch's jobs)."""
    saved = {name: os.environ.get(name) for name in variables}
    os.environ.update(variables)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def start_tracking_server(
    backend_uri: str,
    server_dir: Path,
    host: str,
    port: int | None = None,
    credentials: dict[str, str] | None = None,
    startup_timeout_s: float = 120,
) -> tuple[subprocess.Popen, str]:
    """An MLflow server on host:port (a free port if None) over `backend_uri`, artifacts in `server_dir`;
    returns the process and its URI once it answers.

    With `credentials` it is MLflow's basic-auth app: every request needs the sweep's username and password,
    its user store is a SQLite file in `server_dir`, and the admin password reaches it in its environment."""
    port = port or free_port(host)
    artifacts_dir = server_dir / "artifacts"
    artifacts_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    command = [
        sys.executable,
        "-m",
        "mlflow",
        "server",
        "--host",
        host,
        "--port",
        str(port),
        "--backend-store-uri",
        backend_uri,
        "--default-artifact-root",
        artifacts_dir.as_uri(),
        "--workers",
        "1",
        # MLflow answers only Host headers of loopback and private addresses unless told the name jobs use.
        "--allowed-hosts",
        f"{host},{host}:{port},localhost:{port},127.0.0.1:{port}",
    ]
    if credentials is not None:
        auth_config = server_dir / "basic_auth.ini"
        auth_config.write_text(
            "[mlflow]\ndefault_permission = NO_PERMISSIONS\n"
            f"database_uri = sqlite:///{(server_dir / 'basic_auth.db').resolve()}\n"
            f"admin_username = {credentials['username']}\n"
            # One password check per hour instead of per request (PBKDF2 takes a CPU-second).
            "auth_cache_ttl_seconds = 3600\n"
        )
        env.update(
            MLFLOW_AUTH_CONFIG_PATH=str(auth_config),
            MLFLOW_AUTH_ADMIN_PASSWORD=credentials["password"],
            MLFLOW_FLASK_SERVER_SECRET_KEY=credentials["server_secret"],
        )
        command[4:4] = ["--app-name", "basic-auth"]
    uri = f"http://{host}:{port}"
    with open(server_dir / f"mlflow-server-{port}.log", "w") as log:
        server = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    deadline = time.time() + startup_timeout_s
    while not server_answers(uri):
        if server.poll() is not None or time.time() > deadline:
            server.terminate()
            raise RuntimeError(f"MLflow server did not start; see {server_dir / f'mlflow-server-{port}.log'}")
        time.sleep(0.5)
    if credentials is not None:  # its user store holds the password's hash: the owner's alone, like the password
        (server_dir / "basic_auth.db").chmod(0o600)
    return server, uri


def server_answers(uri: str) -> bool:
    try:
        urllib.request.urlopen(f"{uri}/health", timeout=2)
        return True
    except urllib.error.HTTPError:  # it answers, if only to refuse
        return True
    except OSError:
        return False


def stop_server(server: subprocess.Popen) -> None:
    server.terminate()
    try:
        server.wait(timeout=30)
    except subprocess.TimeoutExpired:
        server.kill()
        server.wait()


@contextlib.contextmanager
def local_tracking_server(
    backend_uri: str, server_dir: Path, host: str = "127.0.0.1", port: int | None = None, auth: bool = False
):
    """An MLflow server on `host` over `backend_uri` for as long as the block runs; yields its URI, with the
    sweep's credentials in os.environ where it requires them (`auth`, or any host but loopback).

    The runs get `http://<host>:<port>`, so `host` must be an address of this machine that they reach:
    127.0.0.1 for processes on this machine, its hostname on the cluster network for SLURM nodes."""
    credentials = sweep_credentials(server_dir) if auth or not is_loopback(host) else None
    server, uri = start_tracking_server(backend_uri, server_dir, host, port, credentials)
    try:
        with environment(credentials_env(credentials)):
            yield uri
    finally:
        stop_server(server)


# A detached sweep's server and jobs, in its server directory (`<output_dir>/<sweep>/_server/`).
DETACHED_SERVER = "server.json"  # the running detached server: its URI, process id and host
DETACHED_JOBS = "jobs.json"  # {run key: SLURM job id} of every detached submission
DETACHED_POLL_S = 10  # how often the detached server asks squeue whether the sweep's jobs still run
DETACHED_NO_JOBS_S = 600  # a detached server that was never given a job stops after this long


@contextlib.contextmanager
def detached_lock(server_dir: Path):
    """Serialises a submission against the detached server's decision to stop (fcntl works on NFS)."""
    server_dir.mkdir(parents=True, exist_ok=True)
    with open(server_dir / "detached.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def detached_jobs(server_dir: Path) -> dict[str, str]:
    path = server_dir / DETACHED_JOBS
    return json.loads(path.read_text()) if path.exists() else {}


def in_flight(server_dir: Path) -> dict[str, str]:
    """Run keys whose detached SLURM job may still run, with its job id; all recorded ones if squeue does
    not answer (better to submit nothing than to run a run twice)."""
    jobs = detached_jobs(server_dir)
    if not jobs or shutil.which("squeue") is None:
        return {}
    states = squeue_states({job_id.split("_")[0] for job_id in jobs.values()})
    return {key: job_id for key, job_id in jobs.items() if states is None or states.get(job_id) in SLURM_LIVE_STATES}


def record_detached_jobs(server_dir: Path, submitted: dict[str, str]) -> None:
    server_dir.mkdir(parents=True, exist_ok=True)  # no server of its own when tracking.uri is a server already
    path = server_dir / DETACHED_JOBS
    partial = path.with_suffix(".tmp")
    partial.write_text(json.dumps({**detached_jobs(server_dir), **submitted}, indent=1))
    partial.replace(path)


@contextlib.contextmanager
def detached_tracking_server(
    backend_uri: str,
    server_dir: Path,
    host: str,
    port: int | None = None,
    auth: bool = False,
    startup_timeout_s: float = 180,
):
    """The sweep's tracking server for detached jobs: the one already serving this sweep, or a new one in a
    session of its own (`serve`), which outlives this process and its login shell and stops once the
    sweep's jobs have all left SLURM's queue. Yields its URI, with the credentials in os.environ; holds the
    lock, so the server cannot stop while jobs are being submitted to it."""
    credentials = sweep_credentials(server_dir) if auth or not is_loopback(host) else None
    with detached_lock(server_dir):
        state_file = server_dir / DETACHED_SERVER
        uri = json.loads(state_file.read_text())["uri"] if state_file.exists() else None
        if uri is None or not server_answers(uri):
            state_file.unlink(missing_ok=True)
            with open(server_dir / "server.log", "a") as log:
                serve = subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "platform.launch",
                        "serve",
                        str(server_dir),
                        backend_uri,
                        host,
                        str(port or 0),
                        "auth" if credentials else "open",
                    ],
                    cwd=ROOT,
                    start_new_session=True,
                    stdin=subprocess.DEVNULL,
                    stdout=log,
                    stderr=subprocess.STDOUT,
                )
            deadline = time.time() + startup_timeout_s
            while not state_file.exists():
                if serve.poll() is not None or time.time() > deadline:
                    raise RuntimeError(f"the detached tracking server did not start; see {server_dir / 'server.log'}")
                time.sleep(0.5)
            uri = json.loads(state_file.read_text())["uri"]
        with environment(credentials_env(credentials)):
            yield uri


def serve(server_dir: Path, backend_uri: str, host: str, port: int, auth: bool) -> None:
    """`python -m platform.launch serve ...`: a detached sweep's MLflow server (see `detached_tracking_server`),
    until no job of the sweep is left in SLURM's queue for two polls in a row."""
    credentials = sweep_credentials(server_dir) if auth else None
    server, uri = start_tracking_server(backend_uri, server_dir, host, port or None, credentials)
    state_file = server_dir / DETACHED_SERVER
    state_file.write_text(json.dumps({"uri": uri, "pid": os.getpid(), "host": socket.gethostname()}))
    print(f"serving {backend_uri} at {uri} (process {os.getpid()})", flush=True)
    started, idle_polls = time.time(), 0
    try:
        while idle_polls < 2:
            time.sleep(DETACHED_POLL_S)
            with detached_lock(server_dir):
                needed = (
                    bool(in_flight(server_dir))
                    if detached_jobs(server_dir)
                    else time.time() - started < DETACHED_NO_JOBS_S
                )
                idle_polls = 0 if needed else idle_polls + 1
                if idle_polls >= 2:
                    state_file.unlink(missing_ok=True)
    finally:
        stop_server(server)
    print("the sweep's jobs have ended; server stopped", flush=True)


def _positive(launcher: DictConfig, key: str, kind: type | tuple[type, ...] = int) -> None:
    value = launcher.get(key)
    if not isinstance(value, kind) or isinstance(value, bool) or value <= 0:
        raise ConfigError(f"launcher.{key}: expected a positive {'int' if kind is int else 'number'}, got {value!r}")


# Keys of each launcher's config (conf/launcher/<name>.yaml): anything else is a mistyped key.
LAUNCHER_KEYS = {
    "local": {"name", "workers"},
    "submitit_local": {
        "name",
        "workers",
        "timeout_min",
        "cpus_per_task",
        "mem_gb",
        "submitit_folder",
        "python",
        "tracking_port",
        "tracking_auth",
    },
}
LAUNCHER_KEYS["slurm"] = LAUNCHER_KEYS["submitit_local"] | {
    "array_parallelism",
    "partition",
    "account",
    "qos",
    "gpus_per_node",
    "constraint",
    "exclusive",
    "additional_parameters",
    "setup",
    "tracking_host",
    "detach",
}
SBATCH_KEYS = ("partition", "account", "qos", "constraint")  # first-class sbatch options that name something


def validate_launcher(launcher: DictConfig) -> None:
    """Check the launcher config before anything starts: a bad value is one ConfigError line naming its key."""
    name = launcher.get("name")
    if name not in LAUNCHERS:
        raise ConfigError(f"launcher: unknown launcher {name!r} (available: {', '.join(LAUNCHERS)})")
    unknown = sorted(set(launcher) - LAUNCHER_KEYS[name])
    if unknown:
        raise ConfigError(
            f"launcher.{unknown[0]}: not a key of launcher {name} (keys: {', '.join(sorted(LAUNCHER_KEYS[name]))})"
        )
    _positive(launcher, "workers")
    if name == "local":
        return
    for key in ("timeout_min", "cpus_per_task"):
        _positive(launcher, key)
    _positive(launcher, "mem_gb", (int, float))
    if not isinstance(launcher.get("submitit_folder"), str) or not launcher.submitit_folder:
        raise ConfigError(f"launcher.submitit_folder: expected a directory, got {launcher.get('submitit_folder')!r}")
    python, port = launcher.get("python"), launcher.get("tracking_port")
    if python is not None and (not isinstance(python, str) or not python.split()):
        raise ConfigError(
            f"launcher.python: expected the command that starts the jobs' python, or null, got {python!r}"
        )
    if port is not None and (not isinstance(port, int) or isinstance(port, bool) or not 1024 <= port <= 65535):
        raise ConfigError(
            f"launcher.tracking_port: expected a port in 1024-65535, or null for a free one, got {port!r}"
        )
    if not isinstance(launcher.get("tracking_auth"), bool):
        raise ConfigError(f"launcher.tracking_auth: expected true or false, got {launcher.get('tracking_auth')!r}")
    if name == "slurm":
        _validate_slurm(launcher)


def _validate_slurm(launcher: DictConfig) -> None:
    _positive(launcher, "array_parallelism")
    host, setup, extra = launcher.get("tracking_host"), launcher.get("setup"), launcher.get("additional_parameters")
    for key in SBATCH_KEYS:
        value = launcher.get(key)
        if value is not None and (not isinstance(value, str) or not value):
            article = "an" if key[0] in "aeiou" else "a"
            raise ConfigError(f"launcher.{key}: expected {article} {key} name or null, got {value!r}")
    gpus = launcher.get("gpus_per_node")
    if gpus is not None and (not isinstance(gpus, int) or isinstance(gpus, bool) or gpus < 0):
        raise ConfigError(f"launcher.gpus_per_node: expected a non-negative int or null, got {gpus!r}")
    for key in ("exclusive", "detach"):
        if not isinstance(launcher.get(key), bool):
            raise ConfigError(f"launcher.{key}: expected true or false, got {launcher.get(key)!r}")
    if not OmegaConf.is_list(setup) or not all(isinstance(line, str) for line in setup):
        raise ConfigError(f"launcher.setup: expected a list of shell lines, got {setup!r}")
    if not OmegaConf.is_dict(extra):
        raise ConfigError(f"launcher.additional_parameters: expected a mapping of sbatch options, got {extra!r}")
    first_class = sorted(set(extra) & (LAUNCHER_KEYS["slurm"] | {"gpus", "time", "mem", "cpus_per_task", "array"}))
    if first_class:
        raise ConfigError(
            f"launcher.additional_parameters.{first_class[0]}: set it through its own launcher key, "
            "not additional_parameters"
        )
    if not isinstance(host, str) or not host or host == "0.0.0.0":
        raise ConfigError(
            f"launcher.tracking_host: expected an address of this machine that the nodes reach, got {host!r}"
        )
    if shutil.which("sbatch") is None or shutil.which("srun") is None:
        raise ConfigError("launcher.name: slurm needs sbatch and srun on PATH (start the sweep on a SLURM login node)")


def write_job_files(key: str, cfg: DictConfig, tags: dict[str, str], tracking_uri: str) -> tuple[Path, Path]:
    """A run's resolved config and tags in `<output_dir>/<experiment>/_launch/`, for its own process to run.

    The config logs to `tracking_uri` (the sweep's server) without a progress bar, and its output_dir is
    absolute, so the run writes where the sweep looks whatever directory its process starts in."""
    cfg = cfg.copy()
    with open_dict(cfg):
        cfg.tracking.uri = tracking_uri
        cfg.progress = False
        cfg.output_dir = str(Path(cfg.output_dir).resolve())
    launch_dir = Path(cfg.output_dir) / cfg.tracking.experiment / "_launch"
    launch_dir.mkdir(parents=True, exist_ok=True)
    config_file, tags_file = launch_dir / f"{key}.yaml", launch_dir / f"{key}.tags.json"
    config_file.write_text(OmegaConf.to_yaml(cfg))
    tags_file.write_text(json.dumps(tags))
    return config_file, tags_file


def job_files(group: list[tuple], tracking_uri: str) -> list[str]:
    """The worker's arguments for a job: each run's config and tags files, in turn."""
    return [str(f) for key, cfg, tags in group for f in write_job_files(key, cfg, tags, tracking_uri)]


def run_in_worker(group: list[tuple], tracking_uri: str) -> int:
    """One job (a run, or K runs trained together) in a fresh `python -m platform.worker` process; its exit code."""
    files = job_files(group, tracking_uri)
    with open(Path(files[0]).with_suffix(".log"), "w") as log:
        return subprocess.run(
            [sys.executable, "-m", "platform.worker", *files], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT
        ).returncode


def group_jobs(jobs: list[tuple], seeds_per_process: int) -> list[list[tuple]]:
    """Runs (run key, cfg, tags) in jobs of up to `seeds_per_process` runs of one config but their seeds (a cell's
    seeds, trained together in one process); the runs' order is kept within a job."""
    by_config: dict[str, list[tuple]] = {}
    for job in jobs:
        unseeded = OmegaConf.to_container(job[1], resolve=True)
        unseeded["seed"] = 0
        by_config.setdefault(tracking.run_key(unseeded, 0), []).append(job)
    return [
        runs[i : i + seeds_per_process] for runs in by_config.values() for i in range(0, len(runs), seeds_per_process)
    ]


def launch_local(groups: list[list[tuple]], workers: int, tracking_uri: str) -> list[int]:
    """`groups` are jobs of runs (run key, cfg, tags). Exit codes in job order (0 for in-process runs, which raise
    instead)."""
    if workers <= 1:
        # torch and the trainer: only when runs run in this process
        from platform.run import run_lockstep

        for group in groups:
            run_lockstep([cfg for _, cfg, _ in group], [tags for _, _, tags in group])
        return [0] * len(groups)
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda group: run_in_worker(group, tracking_uri), groups))


def launch(jobs: list[tuple], launcher: DictConfig, tracking_uri: str, seeds_per_process: int = 1) -> list[int]:
    """Run `jobs` ((run key, cfg, tags)) with the launcher the config names, a cell's seeds `seeds_per_process` to a
    job; exit codes in the runs' order (a job's for each of its runs)."""
    groups = group_jobs(jobs, seeds_per_process)
    if launcher.name == "local":
        codes = launch_local(groups, launcher.workers, tracking_uri)
    else:
        codes = launch_submitit(groups, launcher, tracking_uri)
    by_key = {key: code for group, code in zip(groups, codes) for key, _, _ in group}
    return [by_key[key] for key, _, _ in jobs]


def submitit_executor(launcher: DictConfig, job_name: str):
    """submitit's executor for a submitit_local or slurm launcher config.

    Jobs start in the repository root (`sbatch --chdir`, a `cd` before a local job): their `python -m
    submitit.core._submit` then imports this repository's `platform`, which keeps the stdlib's API."""
    # submitit only for the submitit launchers
    import submitit

    cluster = SUBMITIT_CLUSTERS[launcher.name]
    python = (
        {f"{cluster}_python": launcher.python} if launcher.get("python") else {}
    )  # e.g. `apptainer exec ... python`
    executor = submitit.AutoExecutor(folder=Path(launcher.submitit_folder).resolve(), cluster=cluster, **python)
    parameters = {
        "name": job_name,
        "timeout_min": launcher.timeout_min,
        "cpus_per_task": launcher.cpus_per_task,
        "mem_gb": launcher.mem_gb,
    }
    if launcher.name == "slurm":
        parameters.update(
            slurm_partition=launcher.partition,
            slurm_array_parallelism=launcher.array_parallelism,
            slurm_setup=list(launcher.setup),
            slurm_additional_parameters={"chdir": str(ROOT), **OmegaConf.to_container(launcher.additional_parameters)},
            **{
                f"slurm_{key}": launcher[key]
                for key in ("account", "qos", "constraint", "gpus_per_node")
                if launcher[key] is not None
            },
        )
        if launcher.exclusive:
            parameters["slurm_exclusive"] = True
    else:
        parameters.update(local_setup=[f"cd {shlex.quote(str(ROOT))}"])
    executor.update_parameters(**parameters)
    return executor


def job_error(job) -> str | None:
    """None if the job's run finished, else why not, in one line. Waits for the job's end."""
    try:
        job.result()
    except Exception as error:  # the run's own exception (FailedJobError), or a job that ended without a result
        lines = [line for line in str(error).splitlines() if line.strip()]
        framed = [i for i, line in enumerate(lines) if set(line) == {"-"}]  # FailedJobError: ---, traceback, ---
        return f"{type(error).__name__}: {lines[framed[1] - 1] if len(framed) >= 2 else lines[0] if lines else ''}"
    return None


def squeue_states(array_ids: set[str]) -> dict[str, str] | None:
    """SLURM's state of each job (one line per array element) it still lists; None if squeue did not answer."""
    out = subprocess.run(
        ["squeue", "--noheader", "--array", "--states=all", "--format=%i %T", f"--jobs={','.join(sorted(array_ids))}"],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        # Jobs purged from slurmctld's memory (MinJobAge after their end) are "invalid": they have ended.
        return {} if "Invalid job id" in out.stderr else None
    return dict(line.split(maxsplit=1) for line in out.stdout.splitlines() if line.strip())


def wait_for_slurm(jobs: list, poll_s: float = 5.0, grace_s: float = 30.0) -> list[str | None]:
    """Wait until each job has its result or has left SLURM's queue; each one's `job_error`.

    submitit's own wait asks `sacct`, which needs SLURM's accounting database, and without one it never sees
    that a job died before writing its result; squeue answers on every cluster. A requeued job is pending
    again, so waiting goes on through preemptions. `grace_s` covers a shared filesystem's lag between a
    job's end and its result file appearing on this machine."""
    errors: dict[int, str | None] = {}
    ended_at: dict[int, float] = {}
    while True:
        states = squeue_states({job.job_id.split("_")[0] for job in jobs})
        for index, job in enumerate(jobs):
            if index in errors:
                continue
            if job.paths.result_pickle.exists():
                errors[index] = job_error(job)
            elif states is not None and states.get(job.job_id) not in SLURM_LIVE_STATES:
                ended_at.setdefault(index, time.time())
                if time.time() - ended_at[index] > grace_s:
                    errors[index] = (
                        f"left the SLURM queue ({states.get(job.job_id, 'no longer listed')}) without a result"
                    )
            else:
                ended_at.pop(index, None)
        if len(errors) == len(jobs):
            return [errors[index] for index in range(len(jobs))]
        time.sleep(poll_s)


def launch_submitit(groups: list[list[tuple]], launcher: DictConfig, tracking_uri: str) -> list[int]:
    """Each job (a run, or a cell's K seeds) as a submitit job calling `platform.worker.SweepJob` on its resolved
    configs; exit codes in job order.

    SLURM gets the jobs as one job array, at most `array_parallelism` running at once. submitit's local
    executor starts every job it is given at once, so there `workers` threads each submit a job and wait."""
    if not groups:
        return []
    # the job code imports torch and the trainer: only when submitting
    from platform.worker import SweepJob

    first = groups[0][0][1]
    executor = submitit_executor(launcher, first.tracking.experiment)
    files = [
        [str(f) for key, cfg, tags in group for f in write_job_files(key, cfg, tags, tracking_uri)] for group in groups
    ]
    if launcher.name == "slurm":
        with executor.batch():
            submitted = [executor.submit(SweepJob(), *job_files) for job_files in files]
        job_ids = sorted({job.job_id.split("_")[0] for job in submitted})
        if launcher.detach:  # under detached_tracking_server's lock
            record_detached_jobs(
                Path(first.output_dir).resolve() / first.tracking.experiment / "_server",
                {key: job.job_id for group, job in zip(groups, submitted) for key, _, _ in group},
            )
        print(
            f"submitted {len(submitted)} SLURM job(s) as job {', '.join(job_ids)} "
            f"(sbatch script and logs in {executor.folder})"
        )
        if launcher.detach:
            return []
        try:
            errors = wait_for_slurm(submitted)
        except KeyboardInterrupt:  # the jobs would go on without the sweep's tracking server
            subprocess.run(["scancel", *job_ids])
            raise
    else:
        lock = threading.Lock()

        def submit_and_wait(job_files: list[str]):
            with lock:  # submitit does not promise a thread-safe executor
                job = executor.submit(SweepJob(), *job_files)
            return job, job_error(job)

        with ThreadPoolExecutor(launcher.workers) as pool:
            submitted, errors = zip(*pool.map(submit_and_wait, files))
    for group, job, error in zip(groups, submitted, errors):
        if error is not None:
            keys = ", ".join(key for key, _, _ in group)
            print(f"run {keys}: job {job.job_id} failed: {error} (logs: {job.paths.stdout}, {job.paths.stderr})")
    return [0 if error is None else 1 for error in errors]


if __name__ == "__main__":
    if sys.argv[1:2] != ["serve"] or len(sys.argv) != 7:
        sys.exit("usage: python -m platform.launch serve SERVER_DIR BACKEND_URI HOST PORT auth|open")
    serve(Path(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6] == "auth")
