"""From a composed config to components: every group's `name` picks a registered factory.

Validation happens here, before anything runs: an unknown name, a key the factory does not take, a value
of the wrong type or out of range all become one `ConfigError` line that names the config key.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import re
import typing
from pathlib import Path
from platform.config import ConfigError, config_groups, did_you_mean

import yaml
from omegaconf import DictConfig, OmegaConf

from components import registry

DEVICES = ("auto", "cpu", "cuda")


def _check_type(key: str, value, annotation) -> None:
    origin = typing.get_origin(annotation) or annotation
    if annotation is inspect.Parameter.empty or origin is typing.Union:
        return
    if origin is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    elif origin is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif origin is list:
        ok = isinstance(value, (list, tuple))
    elif origin in (str, bool):
        ok = isinstance(value, origin)
    else:
        return
    if not ok:
        raise ConfigError(f"{key}: expected {origin.__name__}, got {type(value).__name__} {value!r}")


def config_parameter(factory) -> tuple[str, type] | None:
    """The factory's `config` parameter when a dataclass types it (an agent family's config), else None."""
    hint = typing.get_type_hints(factory).get("config")
    return ("config", hint) if dataclasses.is_dataclass(hint) else None


def factory_parameters(factory) -> tuple[dict[str, inspect.Parameter], dict]:
    """The keys a factory takes and their types: its own parameters, with a config dataclass's fields in place of
    the parameter it types (factories use `from __future__ import annotations`, hence get_type_hints)."""
    parameters, hints = dict(inspect.signature(factory).parameters), typing.get_type_hints(factory)
    config = config_parameter(factory)
    if config is not None:
        del parameters[config[0]]
        for field in dataclasses.fields(config[1]):
            default = inspect.Parameter.empty if field.default is dataclasses.MISSING else field.default
            parameters[field.name] = inspect.Parameter(field.name, inspect.Parameter.KEYWORD_ONLY, default=default)
        hints = {**hints, **typing.get_type_hints(config[1])}
    return parameters, hints


def factory_arguments(factory, kwargs: dict) -> dict:
    """`kwargs` with a config dataclass's fields gathered into the instance the factory takes."""
    config = config_parameter(factory)
    if config is None:
        return kwargs
    fields = {field.name for field in dataclasses.fields(config[1])}
    rest = {key: value for key, value in kwargs.items() if key not in fields}
    return {**rest, config[0]: config[1](**{key: value for key, value in kwargs.items() if key in fields})}


def component_kwargs(kind: str, group: str, cfg: DictConfig | dict, **provided) -> tuple[registry.Entry, dict]:
    """Look up `cfg.name` in the registry and check the remaining keys against the factory's signature."""
    values = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    name = values.pop("name", None)
    try:
        entry = registry.get(kind, name)
    except KeyError as error:
        raise ConfigError(f"{group}.name: {error.args[0]}") from None
    parameters, hints = factory_parameters(entry.factory)
    open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())
    for key, value in values.items():
        if key not in parameters and open_ended:
            continue  # the factory checks keys it takes through **kwargs itself
        if key not in parameters:
            raise ConfigError(
                f"{group}.{key}: not a parameter of {kind} {name!r} "
                f"(takes {', '.join(p for p in parameters if p not in provided)})"
            )
        _check_type(f"{group}.{key}", value, hints.get(key, inspect.Parameter.empty))
    missing = [
        p
        for p, spec in parameters.items()
        if spec.default is inspect.Parameter.empty
        and spec.kind is not inspect.Parameter.VAR_KEYWORD
        and p not in values
        and p not in provided
    ]
    if missing:
        raise ConfigError(f"{group}.{missing[0]}: required by {kind} {name!r} but not set")
    return entry, {**values, **provided}


def build(kind: str, group: str, cfg, **provided):
    """Call the factory; a ValueError it raises about its own keys is reported under the group's key."""
    entry, kwargs = component_kwargs(kind, group, cfg, **provided)
    try:
        return entry.factory(**factory_arguments(entry.factory, kwargs))
    except ConfigError:
        raise
    except ValueError as error:
        message = str(error).splitlines()[0]
        keyed = re.match(r"[\w.\[\]]+\.[\w\[\]]+: ", message)  # `env.task: ...`, a message naming its key
        raise ConfigError(message if keyed else f"{group}: {message}") from None


def resolve_device(device: str):
    """The run's `device` as a torch.device: `auto` is cuda where torch sees a CUDA device, else cpu; `cuda`
    without one is a ConfigError. (torch is imported here: the command line starts without it.)"""
    # torch only once a config is checked: the command line parses and composes without it
    import torch

    if device not in DEVICES:
        raise ConfigError(f"device: {device!r} is not one of {', '.join(DEVICES)}")
    if device == "cuda" and not torch.cuda.is_available():
        raise ConfigError(
            f"device: cuda, but this torch {torch.__version__} sees no CUDA device (device=auto or cpu runs on the CPU)"
        )
    if device == "auto":
        device = "cuda" if torch.cuda.is_available() else "cpu"
    return torch.device(device)


SEED_UPDATES = ("auto", "stacked", "one_by_one")


def resolve_seed_updates(cfg: DictConfig) -> str:
    """How K runs in one process update (`seed_updates`): `auto` stacks them on a GPU, where one update at the
    thesis's sizes is too small to fill the device, and updates them one by one on a CPU, where stacking gained
    at most 1.11x in fp32 and lost in bf16 (bench/results/stacked_speed.json), and each run is then bitwise the
    run made alone."""
    if cfg.seed_updates != "auto":
        return cfg.seed_updates
    return "stacked" if resolve_device(cfg.device).type == "cuda" else "one_by_one"


def build_env(cfg: DictConfig, seed: int):
    return build("env", "env", cfg.env, seed=seed)


def build_agent(cfg: DictConfig, observation_dim: int, goal_dim: int, action_dim: int):
    """Networks, exploration and critic target first, then the agent that is composed of them. The networks are
    initialised on the CPU (the same draws whatever the device), then moved to the run's `device`; the agent
    creates their targets and optimisers there."""
    agent_cfg = OmegaConf.to_container(cfg.agent, resolve=True)
    bottleneck = agent_cfg.pop("bottleneck")
    networks = build(
        "network",
        "network",
        cfg.network,
        observation_dim=observation_dim,
        goal_dim=goal_dim,
        action_dim=action_dim,
        n_actions=agent_cfg["n"],
        bottleneck=bottleneck,
    )
    networks = networks.to(resolve_device(cfg.get("device", "auto")))  # a config.yaml from before the key: auto
    exploration = build("exploration", "exploration", cfg.exploration)
    target = build("target", "target", cfg.target)
    return build(
        "agent",
        "agent",
        agent_cfg,
        networks=networks,
        exploration=exploration,
        target=target,
        precision=cfg.get("precision", "fp32"),
    )


def build_buffer(cfg: DictConfig):
    """The replay buffer, its storage on the run's `device`."""
    return build("buffer", "buffer", cfg.buffer, device=resolve_device(cfg.get("device", "auto")))


def _at_least(low: int):
    return lambda value: value >= low


RUN_KEYS = {  # conf/config.yaml's run-level keys: the types they take, their range and how to say it
    "seed": ((int,), _at_least(0), "a non-negative int"),
    "threads": ((int,), _at_least(1), "a positive int"),
    "seeds_per_process": ((int,), _at_least(1), "a positive int"),
    "resume": ((str, bool), lambda value: value in ("auto", True, False, "force"), "auto, true, false or force"),
    "extend_from": ((str, type(None)), bool, "a run directory or null"),
    "seed_updates": ((str,), lambda value: value in SEED_UPDATES, f"one of {', '.join(SEED_UPDATES)}"),
    "device": ((str,), lambda value: value in DEVICES, f"one of {', '.join(DEVICES)}"),
    "precision": ((str,), bool, "a precision"),
    "progress": ((bool,), lambda value: True, "true or false"),
    "output_dir": ((str,), bool, "a directory"),
    "tracking.uri": ((str, type(None)), bool, "an MLflow tracking URI or null"),
    "tracking.experiment": ((str,), bool, "an experiment name"),
    "tracking.video_episodes": ((int,), _at_least(0), "a non-negative int"),
    "tracking.video_every": ((int,), _at_least(0), "a non-negative int"),
    "tracking.ui_port": ((int,), lambda value: 1 <= value <= 65535, "a port from 1 to 65535"),
}


def check_run_keys(cfg: DictConfig) -> None:
    """The run-level keys' types and ranges, the paths they name and no unknown top-level key: what a single run's
    command line checks at once, before torch is imported."""
    known = {*config_groups(), *(key.split(".")[0] for key in RUN_KEYS)}
    for key in cfg:
        if key not in known:
            guess = did_you_mean(key, sorted(known)).strip() or f"known: {', '.join(sorted(known))}"
            raise ConfigError(f"{key}: not a config group or key ({guess})")
    for key, (types, in_range, expected) in RUN_KEYS.items():
        value = OmegaConf.select(cfg, key)
        wrong_type = not isinstance(value, types) or (isinstance(value, bool) and bool not in types)
        if wrong_type or (value is not None and not in_range(value)):
            raise ConfigError(f"{key}: expected {expected}, got {value!r}")
    if file := file_in_the_way(Path(cfg.output_dir)):
        raise ConfigError(f"output_dir: {file} is a file, not a directory")
    store = cfg.tracking.uri and cfg.tracking.uri.startswith("sqlite:///") and Path(cfg.tracking.uri[10:]).parent
    if store and (file := file_in_the_way(store)):  # missing directories are made with the store
        raise ConfigError(f"tracking.uri: {file} is a file, not a directory for the SQLite store")
    if cfg.extend_from and not Path(cfg.extend_from).is_dir():
        raise ConfigError(f"extend_from: no run directory {cfg.extend_from}")


def file_in_the_way(folder: Path) -> Path | None:
    """The nearest existing path at or above `folder` if it is not a directory (making `folder` would fail)."""
    existing = next(path for path in (folder, *folder.parents) if path.exists())
    return None if existing.is_dir() else existing


# what the training loop reads of a world besides TorchRL's EnvBase (platform/train.py, Env)
LOOP_ENV_ATTRIBUTES = ("num_envs", "episode_steps", "obs_dim", "goal_dim", "action_dim")


@functools.lru_cache(maxsize=64)
def _check_env(env_yaml: str, seed: int) -> None:
    """Build one world of the env config and close it: a task name or an option only the simulator can check
    (`env.task=cheetah-rnu`) fails here, before any run directory exists. Cached: a sweep's cells share worlds."""
    env = build("env", "env", {**yaml.safe_load(env_yaml), "num_envs": 1}, seed=seed)
    env.close()
    missing = [name for name in LOOP_ENV_ATTRIBUTES if not hasattr(env, name)]
    if missing:  # a world of another family (the binocular eyes): its sizes are not those of a goal-and-action loop
        raise ConfigError(
            f"env: {yaml.safe_load(env_yaml)['name']} is not a world of this training loop (no {', '.join(missing)}); "
            "it belongs to another experiment family"
        )


def validate(cfg: DictConfig) -> None:
    """Check a composed config completely without training: run-level keys, names, keys, types and ranges of every
    component, and one world of the env."""
    check_run_keys(cfg)  # before torch is imported: the command line's quick checks first
    from components.networks import PRECISIONS  # the networks module imports torch: only when validating

    resolve_device(cfg.device)
    if cfg.precision not in PRECISIONS:
        raise ConfigError(f"precision: {cfg.precision!r} is not one of {', '.join(PRECISIONS)}")
    component_kwargs("env", "env", cfg.env, seed=cfg.seed)
    _check_env(OmegaConf.to_yaml(cfg.env, resolve=True), cfg.seed)
    build_agent(cfg, observation_dim=4, goal_dim=1, action_dim=2)  # tiny dims: only the config is being checked
    build_buffer(cfg)
    budget = cfg.budget
    for key in ("episodes", "eval_every_rounds"):
        if not isinstance(budget[key], int) or budget[key] <= 0:
            raise ConfigError(f"budget.{key}: expected a positive int, got {budget[key]!r}")
    if cfg.seeds_per_process > 1 and cfg.get("extend_from"):
        raise ConfigError("extend_from: continues one run; with seeds_per_process > 1 run each seed's extension alone")
