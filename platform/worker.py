"""`python -m platform.worker RUN.yaml TAGS.json [RUN.yaml TAGS.json ...]`, or a submitit job: one run of a sweep
in its own process, or the K runs of a cell's seeds trained together (`seeds_per_process=K`).

The launcher writes each run's resolved config, so a worker trains exactly what the sweep expanded, without
composing it again. It runs from the repository root, where `platform` is this package.
"""

import json
import sys
from pathlib import Path
from platform.run import RunClaimed
from platform.train import run_lockstep

import submitit
from omegaconf import OmegaConf


def run_files(*files: str) -> list[dict]:
    """The runs of config files written by the launcher (config, tags, config, tags, ...), tagged with the sweep's
    tags, trained together; their summaries, none if another process trains them now (said in one line)."""
    configs, tags = files[0::2], files[1::2]
    try:
        return run_lockstep(
            [OmegaConf.load(config) for config in configs], [json.loads(Path(t).read_text()) for t in tags]
        )
    except RunClaimed as claimed:  # another launch of the sweep trains them: this job has nothing to do
        print(claimed, flush=True)
        return []


class SweepJob(submitit.helpers.Checkpointable):
    """One sweep job as a submitit job (launchers submitit_local and slurm): `run_files` in the job process.

    Checkpointable, so a job is requeued instead of lost: when SLURM's time limit nears or a preemption
    sends submitit's USR2 signal, submitit calls `checkpoint` (the default: this same call again), requeues
    the job and exits through SystemExit, which run() reports to MLflow as KILLED. The requeued job calls
    run() again, and run() resumes the run from its last checkpoint (saved at every evaluation) in the same
    MLflow run. run() installs its own SIGTERM handler over submitit's (which only logs the signal): SIGTERM
    from `scancel`, `scontrol requeue` or a preemption without the user signal also stops the run as KILLED,
    and if SLURM requeues the job it resumes the same way."""

    def __call__(self, *files: str) -> list[dict]:
        return run_files(*files)


if __name__ == "__main__":
    run_files(*sys.argv[1:])
