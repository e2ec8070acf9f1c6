"""What a launched job is: runs grouped a cell's seeds to a process, and the files its process trains from."""

from __future__ import annotations

import json
from pathlib import Path
from platform import tracking

from omegaconf import DictConfig, OmegaConf, open_dict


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
