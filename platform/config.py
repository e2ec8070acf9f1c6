"""A command's config, in one place: Hydra composition, the split of command-line overrides between a sweep and
its runs, the MLflow store a config tracks to, and the one-line `config error:` exit (code 2) for bad input.

Every command composes through `compose_run`, reads its store through `tracking_uri`, and wraps its work in
`config_errors()`, so a bad key or value is the same one line whichever command met it.
"""

from __future__ import annotations

import contextlib
import difflib
import re
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from platform import tracking
from platform.paths import CONFIG_DIR

import yaml
from hydra import compose, initialize_config_dir
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException


class ConfigError(ValueError):
    """A bad config value; its message is one line that starts with the dotted config key (or the file)."""


RUN_CONFIG = "config"  # conf/config.yaml: one RL run; experiment families have their own (conf/encoders.yaml)
SWEEP_KEYS = ("seeds", "n_trials", "metric", "allow_long")  # change the sweep itself, not every run
METRICS = (
    "eval/success",
    "eval/success_final",
)  # the thesis code's success (any observation) and the text's (last step)


def compose_run(overrides: Sequence[str], config_name: str = RUN_CONFIG) -> DictConfig:
    """conf/<config_name>.yaml composed with Hydra overrides, as a run composes it."""
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        return compose(config_name, overrides=list(overrides))


def config_groups(config_name: str = RUN_CONFIG) -> list[str]:
    """The config groups a top-level config chooses from (its defaults list), in its order; a group chosen twice
    under other packages (`aec_encoder@parvo`, `aec_encoder@magno`) once."""
    defaults = yaml.safe_load((Path(CONFIG_DIR) / f"{config_name}.yaml").read_text())["defaults"]
    groups = [next(iter(entry)).split("@")[0] for entry in defaults if isinstance(entry, dict)]
    return list(dict.fromkeys(group for group in groups if "/" not in group))


def group_choices(group: str) -> list[str]:
    return sorted(path.stem for path in (Path(CONFIG_DIR) / group).glob("*.yaml"))


def split_overrides(overrides: list[str]) -> tuple[dict, list[str]]:
    """`seeds=3`, `n_trials=8`, `metric=eval/success_final` (the table's success definition) and `allow_long=true`
    change the sweep; every other override applies to each run."""
    sweep_level, per_run = {}, []
    for override in overrides:
        key, _, value = override.partition("=")
        if key == "metric":
            if value not in METRICS:
                raise ConfigError(f"metric: expected one of {', '.join(METRICS)}, got {value!r}")
            sweep_level[key] = value
        elif key == "allow_long":
            if value not in ("true", "false"):
                raise ConfigError(f"allow_long: expected true or false, got {value!r}")
            sweep_level[key] = value == "true"
        elif key in SWEEP_KEYS:
            if not value.isdigit() or int(value) <= 0:
                raise ConfigError(f"{key}: expected a positive int, got {value!r}")
            sweep_level[key] = int(value)
        else:
            per_run.append(override)
    return sweep_level, per_run


def tracking_uri(cfg: DictConfig) -> str:
    """The MLflow store a composed config tracks to: `tracking.uri`, or mlflow.db in the working directory."""
    return cfg.tracking.uri or tracking.default_tracking_uri(Path.cwd())


def store_path(uri: str) -> Path | None:
    """The file or directory of a local store (sqlite:///FILE, file:DIR or a plain path); None for a server."""
    if uri.startswith("sqlite:///"):
        return Path(uri.removeprefix("sqlite:///"))
    if uri.startswith("file:"):
        return Path(uri.removeprefix("file:").removeprefix("//"))
    return None if re.match(r"^[a-z][a-z0-9+.-]*://", uri) else Path(uri)


def store_exists(uri: str) -> bool:
    """Whether a store is there to read. Opening a local store that is not there creates it, so a command that
    only reads asks this first; a server's store is the server's business."""
    path = store_path(uri)
    return path is None or path.exists()


def no_store(uri: str) -> str:
    return f"no MLflow store at {uri}"


def require_store(uri: str, sweep_file: str) -> None:
    """A command that reads a sweep's results (report) stops here, with one line, where nothing has run."""
    if not store_exists(uri):
        raise ConfigError(
            f"tracking.uri: {no_store(uri)}; nothing to report yet (python -m platform sweep={sweep_file})"
        )


def did_you_mean(word: str, known: Sequence[str]) -> str:
    """`did you mean agent? ` for `agnet` among the known names, else ""."""
    close = difflib.get_close_matches(word, [str(k) for k in known], n=1, cutoff=0.6)
    return f"did you mean {close[0]}? " if close else ""


def composition_error(error: HydraException, overrides: Sequence[str] = (), config_name: str = RUN_CONFIG) -> str:
    """Hydra's multi-line composition error as one line that starts with the config key, like a ConfigError,
    with the nearest group, choice or key where the input looks misspelt."""
    if isinstance(error, MissingConfigException) and "/" in (error.missing_cfg_file or ""):
        group, _, choice = error.missing_cfg_file.rpartition("/")
        options = list(error.options or [])
        return (
            f"{group}: no {choice!r} in conf/{group}/ ({did_you_mean(choice, options)}available: {', '.join(options)})"
        )
    unknown = re.match(r"Could not override '([^']+)'", str(error))
    if unknown:
        key = unknown[1]
        parent, _, leaf = key.rpartition(".")
        others = [o for o in overrides if o.lstrip("+~").partition("=")[0] != key]
        try:
            node = (
                OmegaConf.select(compose_run(others, config_name), parent)
                if parent
                else compose_run(others, config_name)
            )
        except (HydraException, OmegaConfBaseException):
            node = None
        known = list(node.keys()) if isinstance(node, DictConfig) else []
        known += [] if parent else [g for g in config_groups(config_name) if g not in known]
        where = f"a key of {parent}" if parent else "a config group or key"
        guess = did_you_mean(leaf, known).rstrip()
        hint = guess or f"{parent or 'the config'} has {', '.join(map(str, known))}; +{key}=... would add it"
        return f"{key}: not {where} ({hint})"
    several = re.match(r"Ambiguous value for argument '([^=']+)=([^']*)'", str(error))
    if several:
        return (
            f"{several[1]}: {several[2]!r} is several values, a run takes one "
            f"(-m {several[1]}={several[2]} runs one each; a sweep's seeds=N sets its seeds)"
        )
    first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
    if isinstance(error, OverrideParseException):
        return f"{unparsable(overrides) or 'an override'}: not a Hydra override ({first})"
    return first.rstrip(".")


def unparsable(overrides: Sequence[str]) -> str | None:
    """The first override Hydra's grammar cannot read."""
    from hydra.core.override_parser.overrides_parser import OverridesParser  # only on this error's path

    parser = OverridesParser.create()
    for override in overrides:
        try:
            parser.parse_overrides([override])
        except OverrideParseException:
            return override
    return None


def config_error_exit(message: str) -> None:
    """The one line and exit code 2 of every bad input."""
    print(f"config error: {' '.join(message.split())}", file=sys.stderr)
    sys.exit(2)


@contextlib.contextmanager
def config_errors(overrides: Sequence[str] = (), config_name: str = RUN_CONFIG) -> Iterator[None]:
    """Run a command's checks and work: a ConfigError, a Hydra composition error or an OmegaConf error (a bad
    interpolation) becomes one `config error:` line and exit code 2."""
    try:
        yield
    except ConfigError as error:
        config_error_exit(str(error))
    except HydraException as error:
        config_error_exit(composition_error(error, overrides, config_name))
    except OmegaConfBaseException as error:
        config_error_exit(str(error).strip().splitlines()[0])
