"""Launchers for a sweep's runs: in-process, local worker processes, or submitit jobs (local or SLURM).

Every launcher but the in-process one runs each run in a process of its own, from the run's resolved config
written to a file, so that the process trains exactly what the sweep expanded.
"""
from __future__ import annotations

import contextlib
import json
import shlex
import shutil
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from omegaconf import DictConfig, OmegaConf, open_dict

from platform.build import ConfigError

ROOT = Path(__file__).resolve().parents[1]
LAUNCHERS = ("local", "submitit_local", "slurm")  # conf/launcher/<name>.yaml
SUBMITIT_CLUSTERS = {"submitit_local": "local", "slurm": "slurm"}
# squeue states of a job that may still run (a requeued job is pending again). A job in any other state, or
# one that squeue no longer lists, has ended.
SLURM_LIVE_STATES = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD",
                     "RESIZING", "SIGNALING", "STAGE_OUT", "SUSPENDED", "STOPPED", "RESV_DEL_HOLD", "PREEMPTED"}


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as probe:
        probe.bind((host, 0))
        return probe.getsockname()[1]


@contextlib.contextmanager
def local_tracking_server(backend_uri: str, artifacts_dir: Path, host: str = "127.0.0.1", startup_timeout_s: float = 120):
    """An MLflow server on `host` over `backend_uri` for as long as the block runs; yields its URI.

    The runs get `http://<host>:<port>`, so `host` must be an address of this machine that they reach:
    127.0.0.1 for processes on this machine, its hostname on the cluster network for SLURM nodes."""
    port = free_port(host)
    artifacts_dir.mkdir(parents=True, exist_ok=True)
    log = open(artifacts_dir.parent / f"mlflow-server-{port}.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "mlflow", "server", "--host", host, "--port", str(port),
         "--backend-store-uri", backend_uri, "--default-artifact-root", artifacts_dir.as_uri(), "--workers", "1"],
        stdout=log, stderr=subprocess.STDOUT,
    )
    uri = f"http://{host}:{port}"
    try:
        deadline = time.time() + startup_timeout_s
        while True:
            try:
                urllib.request.urlopen(f"{uri}/health", timeout=2)
                break
            except OSError:
                if server.poll() is not None or time.time() > deadline:
                    raise RuntimeError(f"MLflow server did not start; see {log.name}") from None
                time.sleep(0.5)
        yield uri
    finally:
        server.terminate()
        server.wait(timeout=30)
        log.close()


def _positive(launcher: DictConfig, key: str, kind: type | tuple[type, ...] = int) -> None:
    value = launcher.get(key)
    if not isinstance(value, kind) or isinstance(value, bool) or value <= 0:
        raise ConfigError(f"launcher.{key}: expected a positive {'int' if kind is int else 'number'}, got {value!r}")


def validate_launcher(launcher: DictConfig) -> None:
    """Check the launcher config before anything starts: a bad value is one ConfigError line naming its key."""
    name = launcher.get("name")
    if name not in LAUNCHERS:
        raise ConfigError(f"launcher: unknown launcher {name!r} (available: {', '.join(LAUNCHERS)})")
    _positive(launcher, "workers")
    if name == "local":
        return
    for key in ("timeout_min", "cpus_per_task"):
        _positive(launcher, key)
    _positive(launcher, "mem_gb", (int, float))
    if not isinstance(launcher.get("submitit_folder"), str) or not launcher.submitit_folder:
        raise ConfigError(f"launcher.submitit_folder: expected a directory, got {launcher.get('submitit_folder')!r}")
    if name == "slurm":
        _validate_slurm(launcher)


def _validate_slurm(launcher: DictConfig) -> None:
    _positive(launcher, "array_parallelism")
    partition, host, setup = launcher.get("partition"), launcher.get("tracking_host"), launcher.get("setup")
    if partition is not None and (not isinstance(partition, str) or not partition):
        raise ConfigError(f"launcher.partition: expected a partition name or null, got {partition!r}")
    if not OmegaConf.is_list(setup) or not all(isinstance(line, str) for line in setup):
        raise ConfigError(f"launcher.setup: expected a list of shell lines, got {setup!r}")
    if not OmegaConf.is_dict(launcher.get("additional_parameters")):
        raise ConfigError(f"launcher.additional_parameters: expected a mapping of sbatch options, got {launcher.get('additional_parameters')!r}")
    if not isinstance(host, str) or not host or host == "0.0.0.0":
        raise ConfigError(f"launcher.tracking_host: expected an address of this machine that the nodes reach, got {host!r}")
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


def run_in_worker(key: str, cfg, tags: dict[str, str], tracking_uri: str) -> int:
    """One run in a fresh `python -m platform.worker` process; returns its exit code."""
    config_file, tags_file = write_job_files(key, cfg, tags, tracking_uri)
    with open(config_file.with_suffix(".log"), "w") as log:
        return subprocess.run([sys.executable, "-m", "platform.worker", str(config_file), str(tags_file)],
                              cwd=ROOT, stdout=log, stderr=subprocess.STDOUT).returncode


def launch_local(jobs: list[tuple], workers: int, tracking_uri: str) -> list[int]:
    """`jobs` are (run key, cfg, tags). Exit codes in job order (0 for in-process runs, which raise instead)."""
    if workers <= 1:
        from platform.run import run

        for _, cfg, tags in jobs:
            run(cfg, extra_tags=tags)
        return [0] * len(jobs)
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda job: run_in_worker(*job, tracking_uri), jobs))


def launch(jobs: list[tuple], launcher: DictConfig, tracking_uri: str) -> list[int]:
    """Run `jobs` ((run key, cfg, tags)) with the launcher the config names; exit codes in job order."""
    if launcher.name == "local":
        return launch_local(jobs, launcher.workers, tracking_uri)
    return launch_submitit(jobs, launcher, tracking_uri)


def submitit_executor(launcher: DictConfig, job_name: str):
    """submitit's executor for a submitit_local or slurm launcher config.

    Jobs start in the repository root (`sbatch --chdir`, a `cd` before a local job): their `python -m
    submitit.core._submit` then imports this repository's `platform`, which keeps the stdlib's API."""
    import submitit

    executor = submitit.AutoExecutor(folder=Path(launcher.submitit_folder).resolve(), cluster=SUBMITIT_CLUSTERS[launcher.name])
    parameters = {"name": job_name, "timeout_min": launcher.timeout_min, "cpus_per_task": launcher.cpus_per_task,
                  "mem_gb": launcher.mem_gb}
    if launcher.name == "slurm":
        parameters.update(slurm_partition=launcher.partition, slurm_array_parallelism=launcher.array_parallelism,
                          slurm_setup=list(launcher.setup),
                          slurm_additional_parameters={"chdir": str(ROOT), **OmegaConf.to_container(launcher.additional_parameters)})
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
    out = subprocess.run(["squeue", "--noheader", "--array", "--states=all", "--format=%i %T", f"--jobs={','.join(sorted(array_ids))}"],
                         capture_output=True, text=True)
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
                    errors[index] = f"left the SLURM queue ({states.get(job.job_id, 'no longer listed')}) without a result"
            else:
                ended_at.pop(index, None)
        if len(errors) == len(jobs):
            return [errors[index] for index in range(len(jobs))]
        time.sleep(poll_s)


def launch_submitit(jobs: list[tuple], launcher: DictConfig, tracking_uri: str) -> list[int]:
    """Each run as a submitit job calling `platform.worker.SweepJob` on its resolved config; exit codes.

    SLURM gets the runs as one job array, at most `array_parallelism` running at once. submitit's local
    executor starts every job it is given at once, so there `workers` threads each submit a job and wait."""
    if not jobs:
        return []
    from platform.worker import SweepJob

    executor = submitit_executor(launcher, jobs[0][1].tracking.experiment)
    files = [write_job_files(key, cfg, tags, tracking_uri) for key, cfg, tags in jobs]
    if launcher.name == "slurm":
        with executor.batch():
            submitted = [executor.submit(SweepJob(), str(config), str(tags)) for config, tags in files]
        job_ids = sorted({job.job_id.split("_")[0] for job in submitted})
        print(f"submitted {len(submitted)} SLURM job(s) as job {', '.join(job_ids)} (sbatch script and logs in {executor.folder})")
        try:
            errors = wait_for_slurm(submitted)
        except KeyboardInterrupt:  # the jobs would go on without the sweep's tracking server
            subprocess.run(["scancel", *job_ids])
            raise
    else:
        lock = threading.Lock()

        def submit_and_wait(config_and_tags: tuple[Path, Path]):
            with lock:  # submitit does not promise a thread-safe executor
                job = executor.submit(SweepJob(), *map(str, config_and_tags))
            return job, job_error(job)

        with ThreadPoolExecutor(launcher.workers) as pool:
            submitted, errors = zip(*pool.map(submit_and_wait, files))
    for (key, _, _), job, error in zip(jobs, submitted, errors):
        if error is not None:
            print(f"run {key}: job {job.job_id} failed: {error} (logs: {job.paths.stdout}, {job.paths.stderr})")
    return [0 if error is None else 1 for error in errors]
