"""The MLflow tracking server of a sweep whose runs run in processes of their own: open on loopback, behind the
sweep's credentials anywhere else. A detached SLURM sweep's server runs in a session of its own
(`python -m platform.launch serve`) and stops when the sweep's jobs have ended.
"""

from __future__ import annotations

import contextlib
import fcntl
import ipaddress
import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from platform.build import ConfigError
from platform.launch.slurm import detached_jobs, in_flight
from platform.paths import ROOT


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
