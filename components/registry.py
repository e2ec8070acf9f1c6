"""Name -> factory registry, one table per component kind.

Config groups in `conf/` select a component by `name`; `build(kind, cfg)` calls its factory with the
remaining keys as keyword arguments. A factory's return annotation says what it builds; `Entry.torchrl_base`
names the TorchRL (or tensordict) class that object is, so `python -m platform list` shows which components
drop into a TorchRL script (a `ReplayBuffer`, an `EnvBase`, a `TensorDictModule`, ...).
"""

from __future__ import annotations

import dataclasses
import importlib
import typing
from collections.abc import Callable
from typing import Any

TORCHRL_PACKAGES = ("torchrl", "tensordict")

KINDS = (
    "env",
    "agent",
    "network",
    "buffer",
    "exploration",
    "target",
    "intrinsic",  # Chapter 4's prediction-error rewards
    "learner",  # Chapter 4's goal-free learners (SAC, TD3 from TorchRL's losses)
    "encoder_data",
    "encoder_arch",
    "encoder_training",  # encoder_data, encoder_arch, encoder_training: Chapter 3's encoders
    "encoder_vision",  # Chapter 3's visual pathway on the two-arm data: option 1 or option 2
    "aec_encoder",  # Chapter 5's patch autoencoders of the two visual pathways
    "aec_learner",  # Chapter 5's DQN on the encoders' codes, rewarded by eq. 5.15
)


@dataclasses.dataclass(frozen=True)
class Entry:
    kind: str
    name: str
    description: str
    factory: Callable[..., Any]

    @property
    def builds(self) -> type | None:
        """The class the factory's return annotation names (None where it names none)."""
        try:
            built = typing.get_type_hints(self.factory).get("return")
        except NameError:  # an annotation that does not resolve names no class
            return None
        return built if isinstance(built, type) else None

    @property
    def torchrl_base(self) -> type | None:
        """The nearest TorchRL or tensordict class among those the built class derives from, if any."""
        for base in self.builds.__mro__ if self.builds else ():
            if base.__module__.split(".")[0] in TORCHRL_PACKAGES:
                return base
        return None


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
    load(kind)
    return dict(_REGISTRY[kind])


def get(kind: str, name: str) -> Entry:
    table = entries(kind)
    if name not in table:
        raise KeyError(f"unknown {kind} {name!r}; registered: {', '.join(sorted(table)) or 'none'}")
    return table[name]


# The module whose import registers each kind's components (registration happens at import): building an agent
# imports no world (MuJoCo, dm_control) and no encoder, so the update path runs where only torch and TorchRL are.
KIND_MODULES = {
    "env": "components.envs",
    "agent": "components.agents",
    "network": "components.networks",
    "buffer": "components.buffers",
    "exploration": "components.exploration",
    "target": "components.targets",
    "intrinsic": "components.intrinsic",
    "learner": "components.agents",
    "encoder_data": "components.encoders",
    "encoder_arch": "components.encoders",
    "encoder_training": "components.encoders",
    "encoder_vision": "components.encoders",
    "aec_encoder": "components.encoders.binocular",
    "aec_learner": "components.agents.aec",
}


def load(kind: str) -> None:
    """Import the module that registers `kind`'s components."""
    importlib.import_module(KIND_MODULES[kind])
