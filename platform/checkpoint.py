"""A run's checkpoint: written atomically after every evaluation, with the one before it kept beside it.

`checkpoint.pt` is the latest and `checkpoint.previous.pt` the one before. A kill during a write leaves both
intact, and a damaged latest (a truncated copy, a full disk) costs one evaluation period instead of the run:
resuming falls back to the previous one with a one-line warning. When neither loads, `check_resumable` says so
in one line before the run starts, and keeps copies of the damaged files outside the run directory, where
`resume=false` (which removes the run directory) cannot delete them.

A checkpoint records the device type it was written on. A run resumes on that type only: CPU and CUDA
generators are different algorithms (Mersenne Twister, Philox), so the random streams cannot go on elsewhere.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path
from platform.build import ConfigError

import torch

CHECKPOINT = "checkpoint.pt"
PREVIOUS = "checkpoint.previous.pt"
DAMAGED_DIR = "_damaged"  # beside the run directories of an experiment: runs/<experiment>/_damaged/<run key>/


class CheckpointError(ConfigError):
    """Neither the latest nor the previous checkpoint of a run loads."""


def previous_of(path: Path) -> Path:
    return path.with_name(PREVIOUS)


def save_checkpoint(path: Path, agent, buffer, env, counters: dict) -> None:
    """Atomic at every instant: `path` always holds a whole checkpoint, and the one it replaces becomes
    `checkpoint.previous.pt` (a hard link, so no copy of a large replay buffer)."""
    state = {
        "agent": agent.state_dict(),
        "buffer": buffer.state_dict(),
        "env_rng": env.rng_state(),
        "counters": counters,
        "device": agent.device.type,
    }
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    if path.exists():
        previous, previous_tmp = previous_of(path), path.with_suffix(".previous.tmp")
        previous_tmp.unlink(missing_ok=True)
        try:
            os.link(path, previous_tmp)
        except OSError:  # a filesystem without hard links
            shutil.copyfile(path, previous_tmp)
        os.replace(previous_tmp, previous)
    os.replace(tmp, path)


def _load_error(path: Path) -> tuple[str | None, str]:
    """Why `path` does not load (one line), or None if it does, and the device type it was written on (the
    platform's checkpoints before that field are CPU ones); mmap reads only the archive's index."""
    if not path.exists():
        return "absent", "cpu"
    try:
        state = torch.load(path, weights_only=False, mmap=True, map_location="cpu")
        state["counters"]
    except Exception as error:  # a damaged file raises whatever its bytes trigger (EOFError, RuntimeError, ...)
        return f"{type(error).__name__}: {' '.join(str(error).split())[:200]}", "cpu"
    return None, state.get("device", "cpu")


def check_resumable(path: Path, run_key: str, device: torch.device) -> None:
    """Raise a one-line CheckpointError if neither `path` nor the previous checkpoint loads (copies of both
    damaged files are kept in runs/<experiment>/_damaged/<run key>/ first), or if the one that loads was
    written on another device type than `device`. A missing latest is no error: the run starts from scratch."""
    if not path.exists():
        return
    latest_error, written_on = _load_error(path)
    previous = previous_of(path)
    previous_error = None
    if latest_error:
        previous_error, written_on = _load_error(previous)
    if latest_error is None or previous_error is None:
        if written_on != device.type:
            raise CheckpointError(
                f"resume: {path} was written by this run on {written_on}, and this process runs it on "
                f"{device.type}; its random streams go on on {written_on} only: set device={written_on}, "
                f"or resume=false to start over"
            )
        return
    aside = path.parent.parent / DAMAGED_DIR / run_key
    aside.mkdir(parents=True, exist_ok=True)
    for damaged in (path, previous):
        if damaged.exists() and not (aside / damaged.name).exists():
            try:
                os.link(damaged, aside / damaged.name)
            except OSError:
                shutil.copyfile(damaged, aside / damaged.name)
    raise CheckpointError(
        f"resume: {path} does not load ({latest_error}), nor does {previous.name} ({previous_error}); copies are kept "
        f"in {aside}; resume=false starts the run over"
    )


def load_checkpoint(path: Path, agent, buffer, env) -> dict:
    """Restore agent, buffer and env randomness from `path`, or from the previous checkpoint if `path` does not
    load (one-line warning naming both); returns the counters of the one restored."""
    try:
        state = torch.load(path, weights_only=False)
    except Exception as error:
        previous = previous_of(path)
        reason = " ".join(str(error).split())[:200]
        print(
            f"warning: {path} does not load ({type(error).__name__}: {reason}); resuming from {previous} instead",
            file=sys.stderr,
            flush=True,
        )
        try:
            state = torch.load(previous, weights_only=False)
        except Exception as previous_error:
            raise CheckpointError(
                f"resume: neither {path} nor {previous.name} loads ({type(previous_error).__name__}); "
                f"resume=false starts the run over"
            ) from None
    agent.load_state_dict(state["agent"])
    buffer.load_state_dict(state["buffer"])
    env.set_rng_state(state["env_rng"])
    return state["counters"]
