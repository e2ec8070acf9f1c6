"""Name -> factory registry, one table per component kind.

Config groups in `conf/` select a component by `name`; `build(kind, cfg)` calls its factory with the
remaining keys as keyword arguments.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

KINDS = (
    "env",
    "agent",
    "network",
    "buffer",
    "exploration",
    "target",
    "encoder_data",
    "encoder_arch",
    "encoder_training",
)  # the last three: Chapter 3's encoders


@dataclasses.dataclass(frozen=True)
class Entry:
    kind: str
    name: str
    description: str
    factory: Callable[..., Any]


_REGISTRY: dict[str, dict[str, Entry]] = {kind: {} for kind in KINDS}


def register(kind: str, name: str, description: str):
    """Decorator: `@register("buffer", "uniform", "uniform sampling over TorchRL storage")`."""
    if kind not in _REGISTRY:
        raise ValueError(f"unknown component kind {kind!r}; kinds are {', '.join(KINDS)}")

    def decorate(factory):
        if name in _REGISTRY[kind]:
            raise ValueError(f"{kind} {name!r} is registered twice")
        _REGISTRY[kind][name] = Entry(kind, name, description, factory)
        return factory

    return decorate


def entries(kind: str) -> dict[str, Entry]:
    load_all()
    return dict(_REGISTRY[kind])


def get(kind: str, name: str) -> Entry:
    table = entries(kind)
    if name not in table:
        raise KeyError(f"unknown {kind} {name!r}; registered: {', '.join(sorted(table)) or 'none'}")
    return table[name]


def load_all() -> None:
    """Import every module that registers components (registration happens at import)."""
    import components.agents  # noqa: F401
    import components.buffers  # noqa: F401
    import components.encoders  # noqa: F401
    import components.envs  # noqa: F401
    import components.exploration  # noqa: F401
    import components.networks  # noqa: F401
    import components.targets  # noqa: F401
