"""Runs as submitit jobs: SLURM job arrays (`launcher=slurm`), or submitit's executor on this machine
(`launcher=submitit_local`); SLURM's queue, read with squeue; the detached submissions of a sweep.
"""

from __future__ import annotations

import json
import shlex
import shutil
import subprocess
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from platform.launch.jobs import write_job_files
from platform.paths import ROOT

from omegaconf import DictConfig, OmegaConf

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

DETACHED_JOBS = "jobs.json"  # {run key: SLURM job id} of every detached submission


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


def submitit_executor(launcher: DictConfig, job_name: str):
    """submitit's executor for a submitit_local or slurm launcher config.

    Jobs start in the repository root (`sbatch --chdir`, a `cd` before a local job): their `python -m
    submitit.core._submit` then imports this repository's `platform`, which keeps the stdlib's API."""
    import submitit  # only for the submitit launchers: the local ones and the server do without it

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
    # torch and the components load only once jobs are submitted (the detached server imports this package too)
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
