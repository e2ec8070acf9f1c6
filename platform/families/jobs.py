"""What every family's sweep does alike: check the sweep file's keys, and read which of its runs MLflow holds as
finished (by run key, the latest run of each)."""

from __future__ import annotations

from collections.abc import Sequence
from platform import tracking
from platform.config import ConfigError, store_exists, tracking_uri

from omegaconf import DictConfig


def require_keys(sweep: dict, keys: Sequence[str]) -> None:
    for key in keys:
        if key not in sweep:
            raise ConfigError(f"sweep.{key}: missing in sweep {sweep.get('name')!r}")


def finished_runs(cfg: DictConfig) -> dict[str, object]:
    """The finished MLflow runs of `cfg`'s experiment by run key; none where its store does not exist (a read-only
    command must not create one)."""
    uri = tracking_uri(cfg)
    if not store_exists(uri):
        return {}
    runs = tracking.latest_runs_by_key(uri, cfg.tracking.experiment)
    return {key: run for key, run in runs.items() if run.info.status == "FINISHED"}
