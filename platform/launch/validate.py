"""Each launcher's config keys (conf/launcher/<name>.yaml) and their checks, made before anything starts."""

from __future__ import annotations

import shutil
from platform.build import ConfigError

from omegaconf import DictConfig, OmegaConf

LAUNCHERS = ("local", "submitit_local", "slurm")  # conf/launcher/<name>.yaml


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
