"""Sweep kinds: which module plans, runs, follows and reports a sweep file, and the plan every kind shows first.

A sweep file is a grid (`kind: grid`, the default; platform/sweep.py), an Optuna search (`kind: optuna`;
platform/optimize.py) or a sweep of another experiment family (`family: encoders`; platform/families/). Each kind
is a module with

    plan(sweep, overrides) -> Plan                `python -m platform plan sweep=NAME`
    run_sweep(sweep, overrides) -> list[int]      `python -m platform sweep=NAME`: exit codes of its runs
    status(sweep, overrides) -> str               `python -m platform status sweep=NAME`
    report(sweep, overrides) -> dict[str, Path]   `python -m platform report sweep=NAME`

Adding a kind is one module and one line in KINDS. A kind's module is imported only when a sweep of that kind is
used: Optuna and the families' trainers take seconds to import.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import os
import textwrap
from pathlib import Path
from platform import families
from platform.config import ConfigError
from platform.paths import CONFIG_DIR, ROOT, SWEEPS_DIR
from types import ModuleType

import yaml

KINDS = {
    "grid": "platform.sweep",
    "optuna": "platform.optimize",
    **families.FAMILIES,
}

# The speed benchmark (bench/speed.py): a thesis-budget run of the default agent, 2500 rounds of 40 episodes.
SPEED_RESULTS = ROOT / "bench" / "results" / "speed.json"
SPEED_RUN_EPISODES = 100_000

# A local sweep longer than this many days of this machine refuses to start unless allow_long=true. Refusing
# (exit code 2, one line) rather than asking or warning: a sweep command is often pasted from the README or run
# in a script, where a question would hang and a warning scrolls away while the machine is taken for weeks;
# nothing is lost by refusing, since the same command with allow_long=true starts it, and a cluster launcher or
# a smaller budget is usually what was meant.
LOCAL_DAYS_LIMIT = 1.0
LOCAL_LAUNCHERS = ("local", "submitit_local")
SMALLER_BUDGETS = {  # what the refusal offers instead: conf/budget/'s choices below the thesis's, with their episodes
    name: yaml.safe_load((Path(CONFIG_DIR) / "budget" / f"{name}.yaml").read_text())["episodes"]
    for name in ("local", "quick")
}


def sweep_path(name: str) -> Path:
    """The file `sweep=NAME` names: sweeps/NAME.yaml (NAME may hold a subfolder), or NAME itself if it ends in .yaml."""
    return Path(name).resolve() if name.endswith(".yaml") else (SWEEPS_DIR / f"{name}.yaml").resolve()


def title(sweep: dict, what: str) -> str:
    """A plan's first line: the sweep as named, its file and what kind of sweep it is."""
    path = sweep_path(sweep["file"])
    shown = path.relative_to(ROOT) if ROOT in path.parents else path
    return f"sweep {sweep['file']} ({shown}, {what} {sweep['name']!r})"


def kind_of(sweep: dict) -> str:
    return sweep["family"] if "family" in sweep else sweep.get("kind", "grid")


def module_of(sweep: dict) -> ModuleType:
    """The module that handles the sweep file's kind."""
    kind = kind_of(sweep)
    if kind not in KINDS:
        raise ConfigError(f"{sweep.get('file', 'sweep')}: unknown sweep kind {kind!r} (kinds: {', '.join(KINDS)})")
    return importlib.import_module(KINDS[kind])


@dataclasses.dataclass(frozen=True)
class Cost:
    """Core-seconds per unit of work (a training episode, or a family's job) and where it was measured."""

    core_seconds: float
    source: str


@dataclasses.dataclass
class Plan:
    """What a sweep would do: its cells, runs, budget and the work left, before anything starts."""

    title: str  # the sweep, its file and kind
    cells: list[str]  # the kind's table of cells (a header line first)
    runs: int
    finished: int
    budget: str  # the budget of one run
    work_left: float  # units of work of the runs not finished
    unit: str  # "episode", or a family's "job"
    cost: Cost | None
    launcher: str
    store: str  # where the finished runs were counted, or that there is no store

    @property
    def core_hours(self) -> float | None:
        return None if self.cost is None else self.work_left * self.cost.core_seconds / 3600

    @property
    def machine_days(self) -> float | None:
        """Days of this whole machine (every core busy), the best a local sweep can do."""
        return None if self.core_hours is None else self.core_hours / (os.cpu_count() or 1) / 24


def speed_benchmark_cost() -> Cost | None:
    """The default agent's core-seconds per training episode from the speed benchmark's throughputs (env steps,
    updates, buffer) at its torch thread count; None where the benchmark has not been run."""
    if not SPEED_RESULTS.exists():
        return None
    measured = json.loads(SPEED_RESULTS.read_text())
    wall_s = measured["thesis_run_hours_default_estimate"] * 3600 / SPEED_RUN_EPISODES
    return Cost(
        wall_s * measured["torch_threads"],
        f"the speed benchmark's default agent, {SPEED_RESULTS.relative_to(ROOT)} ({measured['when'][:10]}): "
        "a lower bound, without evaluations, checkpoints or AS's n actions",
    )


def measured_cost(finished: list[tuple[float, float]], unit: str) -> Cost | None:
    """The mean core-seconds per unit of finished runs, each given as (core-seconds, units of work)."""
    if not finished:
        return None
    per_unit = sum(seconds / units for seconds, units in finished) / len(finished)
    return Cost(per_unit, f"the mean of this sweep's {len(finished)} finished runs (wall time x threads / {unit}s)")


def too_long(plan: Plan, allowed: bool) -> str | None:
    """The one line a local sweep over LOCAL_DAYS_LIMIT days of this machine refuses with, unless `allowed`."""
    days = plan.machine_days
    if allowed or plan.launcher not in LOCAL_LAUNCHERS or days is None or days <= LOCAL_DAYS_LIMIT:
        return None
    smaller = ", ".join(f"budget={name}: {episodes} episodes" for name, episodes in SMALLER_BUDGETS.items())
    return (
        f"launcher: {plan.runs - plan.finished} runs left, about {plan.core_hours:,.0f} core-hours: {days:,.1f} days "
        f"of this {os.cpu_count()}-core machine with launcher={plan.launcher}; run it on a cluster (launcher=slurm), "
        f"at a smaller budget ({smaller}) or with fewer seeds (seeds=2), or pass allow_long=true"
    )


def duration(hours: float) -> str:
    if hours < 1:
        return f"{hours * 60:.0f} min"
    return f"{hours:.1f} h" if hours < 48 else f"{hours / 24:,.1f} days"


def format_plan(plan: Plan) -> str:
    lines = [
        plan.title,
        *plan.cells,
        f"budget per run: {plan.budget}",
        f"finished: {plan.finished} of {plan.runs} runs",
    ]
    lines[-1] += f" ({plan.store})"
    left = plan.runs - plan.finished
    if not left:
        lines.append("nothing left to run")
    elif plan.cost is None:
        lines.append(f"estimate: none: no measured cost per {plan.unit} yet (a finished run of this sweep gives one)")
    else:
        lines.append(
            f"estimate: {left} runs, {plan.work_left:,.0f} {plan.unit}s x {plan.cost.core_seconds:.3g} core-s = "
            f"{plan.core_hours:,.{0 if plan.core_hours >= 100 else 1 if plan.core_hours >= 1 else 3}f} core-hours: "
            f"{duration(plan.machine_days * 24)} of this {os.cpu_count()}-core machine"
        )
        lines.append(
            textwrap.fill(
                f"cost per {plan.unit}: {plan.cost.source}", 116, initial_indent="  ", subsequent_indent="    "
            )
        )
    if too_long(plan, allowed=False):
        smaller = ", ".join(f"budget={name} ({episodes} episodes)" for name, episodes in SMALLER_BUDGETS.items())
        lines += [
            f"over {LOCAL_DAYS_LIMIT:g} day of this machine with launcher={plan.launcher}: the sweep refuses to start "
            "without allow_long=true;",
            f"  launcher=slurm runs it on a cluster; {smaller} or seeds=2 make it smaller",
        ]
    return "\n".join(lines)
