"""A run's checkpoint: written atomically after every evaluation, with the one before it kept beside it.

`checkpoint.pt` is the latest and `checkpoint.previous.pt` the one before. A kill during a write leaves both
intact, and a damaged latest (a truncated copy, a full disk) costs one evaluation period instead of the run:
resuming falls back to the previous one with a one-line warning. When neither loads, `check_resumable` says so
in one line before the run starts, and keeps copies of the damaged files outside the run directory, where
`resume=false` (which removes the run directory) cannot delete them.

A checkpoint records the device type it was written on. A run resumes on that type only: CPU and CUDA
generators are different algorithms (Mersenne Twister, Philox), so the random streams cannot go on elsewhere.

It also records its `computation`: what changes a run's numbers without being part of its run key. A resume
under another computation refuses in one line unless `resume=force` (see `check_computation`).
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


def computation(cfg) -> dict:
    """What a run's numbers depend on besides its run key, as the run's checkpoint and finished.json record it:
    torch's intra-op thread count (`threads`: a matrix product's sums are split, and so rounded, by thread),
    and MuJoCo's rollout threads (`env.num_threads`, which the run key holds where the env config sets it; each
    world is stepped by one thread, so it moves no number). The device type is recorded and checked apart."""
    return {"threads": cfg.threads, "env.num_threads": cfg.env.get("num_threads")}


def computation_text(values: dict) -> str:
    return " ".join(f"{key}={value}" for key, value in values.items())


def check_computation(recorded: dict | None, wanted: dict, what: str, force: bool, advice: str) -> str | None:
    """None if `recorded` (None: a record from before computations were recorded) is `wanted`; else the one line
    that says how they differ: raised as a ConfigError, or returned as a warning under `force`. `advice` says
    what to do, with {recorded} and {wanted} standing for the values that differ."""
    differ = {key: value for key, value in (recorded or {}).items() if wanted.get(key) != value}
    if not differ:
        return None
    theirs, ours = computation_text(differ), computation_text({key: wanted.get(key) for key in differ})
    line = f"{what} with {theirs}, and this command has {ours}"
    if force:
        return line
    raise ConfigError(f"{line}: the numbers depend on it; {advice.format(recorded=theirs, wanted=ours)}")


def previous_of(path: Path) -> Path:
    return path.with_name(PREVIOUS)


def save_checkpoint(path: Path, agent, buffer, env, counters: dict, computed: dict | None = None) -> None:
    """Atomic at every instant: `path` always holds a whole checkpoint, and the one it replaces becomes
    `checkpoint.previous.pt` (a hard link, so no copy of a large replay buffer). `computed`: the run's
    `computation`."""
    state = {
        "agent": agent.state_dict(),
        "buffer": buffer.state_dict(),
        "env_rng": env.rng_state(),
        "counters": counters,
        "device": agent.device.type,
        "computation": computed,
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


def _load_error(path: Path) -> tuple[str | None, str, dict | None]:
    """Why `path` does not load (one line), or None if it does; the device type it was written on (the
    platform's checkpoints before that field are CPU ones) and its computation (None before that field);
    mmap reads only the archive's index."""
    if not path.exists():
        return "absent", "cpu", None
    try:
        state = torch.load(path, weights_only=False, mmap=True, map_location="cpu")
        state["counters"]
    except Exception as error:  # a damaged file raises whatever its bytes trigger (EOFError, RuntimeError, ...)
        return f"{type(error).__name__}: {' '.join(str(error).split())[:200]}", "cpu", None
    return None, state.get("device", "cpu"), state.get("computation")


def check_resumable(
    path: Path, run_key: str, device: torch.device, computed: dict | None = None, force: bool = False
) -> str | None:
    """Raise a one-line CheckpointError if neither `path` nor the previous checkpoint loads (copies of both
    damaged files are kept in runs/<experiment>/_damaged/<run key>/ first), or if the one that loads was
    written on another device type than `device`, or under another computation than `computed` (unless
    `force`: then the line that says so is returned). A missing latest is no error: the run starts from scratch."""
    if not path.exists():
        return None
    latest_error, written_on, recorded = _load_error(path)
    previous = previous_of(path)
    previous_error = None
    if latest_error:
        previous_error, written_on, recorded = _load_error(previous)
    if latest_error is None or previous_error is None:
        loads = path if latest_error is None else previous
        if written_on != device.type:
            raise CheckpointError(
                f"resume: {loads} was written by this run on {written_on}, and this process runs it on "
                f"{device.type}; its random streams go on on {written_on} only: set device={written_on}, "
                f"or resume=false to start over"
            )
        return check_computation(
            recorded,
            computed or {},
            f"resume: {loads} was computed",
            force,
            "{recorded} resumes it, resume=force goes on with {wanted} (one run of both), resume=false starts it over",
        )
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


def loadable_checkpoint(path: Path) -> Path:
    """The checkpoint a resume loads: `path`, or the previous one (with a one-line warning naming both) if `path`
    does not load."""
    error, _, _ = _load_error(path)
    if error is None:
        return path
    print(f"warning: {path} does not load ({error}); resuming from {previous_of(path)} instead", file=sys.stderr)
    return previous_of(path)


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
