"""`python -m platform`: the Hydra app for one run; `list`; `render`; sweeps (`sweep=NAME`, `status`, `report`);
and one run of another experiment family (`python -m platform encoders ...`, platform/families/)."""

from __future__ import annotations

import logging
import os
import re
import sys
from pathlib import Path

os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")  # TorchRL logs every storage initialisation at INFO
os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering on the CPU
# Hydra's job logging prints INFO to stdout: PyOpenGL's "No OpenGL_accelerate module loaded" and dm_control's
# (absl) "MUJOCO_GL=egl, attempting to import ..." and "MuJoCo library version is: ..." are start-up noise.
for _noisy in ("OpenGL", "absl"):
    logging.getLogger(_noisy).setLevel(logging.WARNING)

from platform.build import ConfigError, validate  # noqa: E402
from platform.paths import CONFIG_DIR  # noqa: E402

import hydra  # noqa: E402
from hydra.errors import ConfigCompositionException, MissingConfigException  # noqa: E402
from omegaconf import DictConfig  # noqa: E402


def list_components() -> None:
    from components.registry import KINDS, entries

    for kind in KINDS:
        for name, entry in sorted(entries(kind).items()):
            torchrl = f" [{entry.builds.__name__}: torchrl {entry.torchrl_base.__name__}]" if entry.torchrl_base else ""
            print(f"{kind:<12} {name:<20} {entry.description}{torchrl}")


USAGE = """\
usage: python -m platform COMMAND, from the repository root (any directory in the image: docker/Dockerfile)

  python -m platform [key=value ...]               one run: one choice per config group plus a seed,
                                                   e.g. agent=htd3 seed=3 budget=smoke (seconds)
  python -m platform -m seed=0,1,2 [key=value ...] Hydra multirun: several runs, one after another here
  python -m platform sweep=NAME [key=value ...]    every run of sweeps/NAME.yaml, e.g. sweep=htd3_grid (Table 6.1);
                                                   launcher=local|submitit_local|slurm chooses where they run
  python -m platform status sweep=NAME [...]       per cell: finished, running, failed and missing runs; ETA
  python -m platform report sweep=NAME [...]       the sweep's table beside the thesis's, its findings, figures
  python -m platform render run=RUN_DIR [...]      evaluation episodes of a saved agent as a video
  python -m platform list                          every registered component
  python -m platform --cfg job [key=value ...]     the composed config of a run
  python -m platform help                          this text

Results: runs/<experiment>/<run key>/ and MLflow (mlflow.db; .venv/bin/mlflow ui --backend-store-uri sqlite:///mlflow.db).
"""


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="config")
def app(cfg: DictConfig) -> dict | None:
    from platform.run import check_extension

    try:
        validate(cfg)
        check_extension(cfg)
    except ConfigError as error:
        print(f"config error: {error}", file=sys.stderr)
        sys.exit(2)

    from platform import tracking
    from platform.run import closing_lines, run_identity, run_lockstep, seed_configs

    configs = seed_configs(cfg)  # seeds_per_process=K: seeds s .. s+K-1, trained together (K = 1: this run)
    try:
        summaries = run_lockstep(configs, [None] * len(configs))
    except ConfigError as error:  # found once the run directory is known, e.g. a checkpoint that does not load
        print(f"config error: {error}", file=sys.stderr)
        sys.exit(2)
    uri = cfg.tracking.uri or tracking.default_tracking_uri(Path.cwd())
    for seeded, summary in zip(configs, summaries):
        print(" ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in summary.items()))
        print(closing_lines(seeded, summary, run_identity(seeded)[1], uri))
    return summaries[0]


def sweep_command(args: list[str]) -> None:
    """`sweep=NAME ...` runs a sweep; `status sweep=NAME ...` and `report sweep=NAME ...` report on it."""
    from platform import sweep

    command = args[0] if args[:1] in (["status"], ["report"]) else "run"
    args = args[1:] if command != "run" else args
    names = [a.partition("=")[2] for a in args if a.startswith("sweep=")]
    rest = [a for a in args if not a.startswith("sweep=")]
    try:
        if len(names) != 1 or not names[0]:
            raise ConfigError("sweep: name exactly one sweep, e.g. sweep=smoke_grid")
        if command == "status":
            print(sweep.status(names[0], rest))
        elif command == "report":
            sweep.report(names[0], rest)
        else:
            if any(sweep.run_sweep(names[0], rest)):
                sys.exit(1)  # the failed runs were listed; re-running the sweep retries them
    except (ConfigError, ConfigCompositionException) as error:
        print(f"config error: {error if isinstance(error, ConfigError) else composition_error(error)}", file=sys.stderr)
        sys.exit(2)


def composition_error(error: ConfigCompositionException) -> str:
    """Hydra's multi-line composition error as one line that starts with the config key, like a ConfigError."""
    if isinstance(error, MissingConfigException) and "/" in (error.missing_cfg_file or ""):
        group, _, choice = error.missing_cfg_file.rpartition("/")
        return f"{group}: no {choice!r} in conf/{group}/ (available: {', '.join(error.options or [])})"
    unknown = re.match(r"Could not override '([^']+)'", str(error))
    if unknown:
        return f"{unknown[1]}: not a key of the config (+{unknown[1]}=... would add it)"
    return " ".join(str(error).split())


def check_composition(args: list[str]) -> None:
    """Compose a single run's config before Hydra's app does, so that an unknown choice (`launcher=nope`)
    or key is one `config error:` line, as for sweeps, instead of Hydra's multi-line message. Command lines
    with Hydra flags (`-m`, `--cfg`, ...) go to Hydra unchecked: its own handling of them is what they ask for."""
    if any(a.startswith("-") for a in args):
        return
    from hydra import compose, initialize_config_dir

    try:
        with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
            compose(config_name="config", overrides=args)
    except ConfigCompositionException as error:
        print(f"config error: {composition_error(error)}", file=sys.stderr)
        sys.exit(2)


# Hydra flags that print instead of running (a launcher override does no harm there).
HYDRA_INFO_FLAGS = (
    "--cfg",
    "-c",
    "--help",
    "-h",
    "--hydra-help",
    "--info",
    "-i",
    "--resolve",
    "--shell-completion",
    "-sc",
)


def check_single_run_launcher(args: list[str]) -> None:
    """`launcher` chooses where a sweep's runs run; a single run or a Hydra multirun runs in this process,
    so a launcher override there is a one-line error instead of being ignored."""
    if any(a.split("=")[0] in HYDRA_INFO_FLAGS for a in args):
        return
    given = [a for a in args if a.lstrip("+~").partition("=")[0].split(".")[0] == "launcher" and a != "launcher=local"]
    if given:
        print(
            f"config error: launcher: {given[0]!r} applies to sweeps only (python -m platform sweep=NAME {given[0]}); "
            "a single run or -m runs in this process",
            file=sys.stderr,
        )
        sys.exit(2)


def render_command(args: list[str]) -> None:
    """`render run=DIR ...`: a video of a saved agent (platform/render.py); bad input is one config error line."""
    from platform import render

    try:
        render.main(args)
    except ConfigError as error:
        print(f"config error: {error}", file=sys.stderr)
        sys.exit(2)


def main() -> None:
    args = sys.argv[1:]
    from platform import families

    if args[:1] == ["help"]:
        print(USAGE, end="")
    elif args[:1] == ["list"]:
        list_components()
    elif args[:1] and args[0] in families.FAMILIES:
        families.get(args[0]).main(args[1:])  # another experiment family's single run
    elif args[:1] == ["render"]:
        render_command(args[1:])
    elif args[:1] in (["status"], ["report"]) or any(a.startswith("sweep=") for a in args):
        sweep_command(args)
    else:
        check_composition(args)
        check_single_run_launcher(args)
        app()
