"""Launchers for a sweep's runs: in-process, local worker processes, or submitit jobs (local or SLURM): the
tracking server (server.py), what a job is (jobs.py), this machine (local.py), submitit and SLURM (slurm.py), and
each launcher's config checks (validate.py).

Every launcher but the in-process one runs each run in a process of its own, from the run's resolved config
written to a file, so that the process trains exactly what the sweep expanded, and logs to the sweep's MLflow
server: open on loopback, behind the sweep's credentials anywhere else. A detached SLURM sweep's server runs
in a session of its own and stops when the sweep's jobs have ended.
"""

from __future__ import annotations

from platform.launch.jobs import group_jobs
from platform.launch.local import launch_local
from platform.launch.server import (
    CREDENTIALS_FILE,
    detached_tracking_server,
    free_port,
    is_loopback,
    local_tracking_server,
    stop_server,
)
from platform.launch.slurm import in_flight, launch_submitit, submitit_executor, wait_for_slurm
from platform.launch.validate import LAUNCHERS, validate_launcher

from omegaconf import DictConfig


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


__all__ = [
    "CREDENTIALS_FILE",
    "LAUNCHERS",
    "detached_tracking_server",
    "free_port",
    "group_jobs",
    "in_flight",
    "is_loopback",
    "launch",
    "local_tracking_server",
    "stop_server",
    "submitit_executor",
    "validate_launcher",
    "wait_for_slurm",
]
