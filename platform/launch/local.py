"""Runs on this machine: in this process one after another, or each job in a worker process of its own."""

from __future__ import annotations

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from platform.launch.jobs import job_files
from platform.paths import ROOT


def run_in_worker(group: list[tuple], tracking_uri: str) -> int:
    """One job (a run, or K runs trained together) in a fresh `python -m platform.worker` process; its exit code."""
    files = job_files(group, tracking_uri)
    with open(Path(files[0]).with_suffix(".log"), "w") as log:
        return subprocess.run(
            [sys.executable, "-m", "platform.worker", *files], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT
        ).returncode


def launch_local(groups: list[list[tuple]], workers: int, tracking_uri: str) -> list[int]:
    """`groups` are jobs of runs (run key, cfg, tags). Exit codes in job order (0 for in-process runs, which raise
    instead)."""
    if workers <= 1:
        # torch and the components load only for in-process runs (the detached server imports this package too)
        from platform.run import RunClaimed
        from platform.train import run_lockstep

        for group in groups:
            try:
                run_lockstep([cfg for _, cfg, _ in group], [tags for _, _, tags in group])
            except RunClaimed as claimed:  # another launch of the sweep trains it: not a failure of this one
                print(claimed, flush=True)
        return [0] * len(groups)
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda group: run_in_worker(group, tracking_uri), groups))
