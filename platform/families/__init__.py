"""Experiment families beside Chapter 6's RL grid: each has its own top-level Hydra config, single-run command
and sweep files (`family: <name>` in the file). A family is a module with

    CONFIG_NAME                                  its conf/<CONFIG_NAME>.yaml
    main(args)                                   `python -m platform <family> [overrides]`: one run
    plan(sweep, overrides) -> Plan               `python -m platform plan sweep=NAME` (platform/sweep_kinds.py)
    run_sweep(sweep, overrides) -> list[int]     `python -m platform sweep=NAME`: exit codes of its runs
    status(sweep, overrides) -> str              `python -m platform status sweep=NAME`
    report(sweep, overrides) -> dict[str, Path]  `python -m platform report sweep=NAME`

Adding a family is one module and one line here; platform/sweep_kinds.py dispatches its sweeps with the others.
"""

from __future__ import annotations

import importlib
from platform.config import ConfigError
from types import ModuleType

FAMILIES = {
    "encoders": "platform.families.encoders",  # Chapter 3: lossy compression of multimodal input
    "curiosity": "platform.families.curiosity",  # Chapter 4: prediction-based intrinsic motivation
    "binocular": "platform.families.binocular",  # Chapter 5, section 5.4: active efficient coding, online
    "binocular_offline": "platform.families.binocular_offline",  # Chapter 5, section 5.3: Fig. 5.2's V-curves
}


def get(name: str) -> ModuleType:
    if name not in FAMILIES:
        raise ConfigError(f"sweep.family: unknown family {name!r} (families: {', '.join(sorted(FAMILIES))})")
    return importlib.import_module(FAMILIES[name])


def of(sweep: dict) -> ModuleType | None:
    """The family module a sweep file names with `family:`, or None for the RL grid's own sweeps."""
    return get(sweep["family"]) if "family" in sweep else None
