"""Saturation at given episodes: per row, the share of its finished seeds whose policy is saturated (one
definition: platform/saturation.py) at each of the table's `episodes`, and the mean of its `final` metrics at
the last of them. `peers` sets rows of the sweep beside a peer's runs (per-seed curves, e.g. SB3's)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from platform.paths import ROOT
from platform.report.text import md_row
from platform.saturation import SATURATED_FRACTION, SATURATION_METRICS, is_saturated

NOTE = (
    f"Saturated: at least {SATURATED_FRACTION:.0%} of the greedy policy's action components saturated at that "
    "evaluation, measured by the metric column (dead_tanh_fraction: float32 tanh exactly +-1; saturated_actions: "
    "|a| >= 0.99, for runs from before the first existed). Final: the mean over the seeds at the last episodes."
)


def _value_at(evaluations: Sequence[Mapping], episodes: int, name: str):
    return next((e[name] for e in evaluations if e["episodes"] == episodes and name in e), None)


def _fraction(flags: Sequence[bool]) -> str:
    return f"{sum(flags)}/{len(flags)}" if flags else "-"


def _formatted(name: str, mean: float) -> str:
    if name == "success":
        return f"{100 * mean:.1f}%"
    return f"{mean:.1f}" if abs(mean) >= 10 else f"{mean:.2f}"


def _saturation_at(evaluations: Sequence[Mapping], episodes: int) -> tuple[str, float] | None:
    """The run's saturation measure at that evaluation: the dead-tanh fraction, else (runs from before it) the
    |a| >= 0.99 fraction, with its name; None if it has neither there."""
    return next(
        ((name, value) for name in SATURATION_METRICS if (value := _value_at(evaluations, episodes, name)) is not None),
        None,
    )


def summary(runs: Sequence[Sequence[Mapping]], episodes: Sequence[int], final: Sequence[str]) -> dict:
    """One row's cells from its finished runs' evaluations: per episode count the seeds saturated ("k/n", and
    as a share), the mean of each `final` metric at the last of `episodes`, and the seeds that reached it."""
    saturated, shares, used = {}, {}, set()
    for at in episodes:
        measured = [m for m in (_saturation_at(e, at) for e in runs) if m is not None]
        used |= {name for name, _ in measured}
        flags = [is_saturated(value) for _, value in measured]
        saturated[at], shares[at] = _fraction(flags), (sum(flags) / len(flags) if flags else None)
    last = episodes[-1]
    means = {}
    for score in final:
        values = [v for v in (_value_at(e, last, score) for e in runs) if v is not None]
        if values:
            means[score] = sum(values) / len(values)
    reached = sum(_value_at(e, last, final[0]) is not None for e in runs) if final else len(runs)
    return {
        "metric": " / ".join(name for name in SATURATION_METRICS if name in used) or "-",
        "saturated": saturated,
        "saturated_share": shares,
        "final": " / ".join(_formatted(score, mean) for score, mean in means.items()) or "-",
        "final_means": means,
        "seeds": reached,
    }


def _header(episodes: Sequence[int]) -> list[str]:
    columns = ["configuration", "seeds", *(f"sat. @{at}" for at in episodes), "final", "metric", "note"]
    return ["| " + " | ".join(columns) + " |", "|---" * len(columns) + "|"]


def _line(label: str, planned: int, s: Mapping, episodes: Sequence[int], note: str) -> str:
    seeds = f"{s['seeds']} of {planned}" if s["seeds"] < planned else str(s["seeds"])
    return md_row(label, seeds, *(s["saturated"][at] for at in episodes), s["final"], s["metric"], note)


def selected(rows: Sequence[Mapping], wanted: Sequence[str] | None) -> list[Mapping]:
    """The rows a table shows: all, or those named by label or by a label prefix ending in ': '."""
    if not wanted:
        return list(rows)
    return [r for r in rows if any(r["label"] == w or (w.endswith(": ") and r["label"].startswith(w)) for w in wanted)]


def _shown(label: str, wanted: Sequence[str] | None) -> str:
    """The label without the prefix that selected it (the table's title names it)."""
    prefix = next((w for w in wanted or () if w.endswith(": ") and label.startswith(w)), "")
    return label[len(prefix) :]


def peer_runs(folder: str) -> tuple[list[list[dict]], int]:
    """A peer's finished runs' curves (`<folder>/seed<k>.json`, each {"finished", "curve": [evaluations]}) and
    how many seeds it has."""
    paths = sorted((ROOT / folder).glob("seed*.json"))
    runs = [json.loads(p.read_text()) for p in paths]
    return [r["curve"] for r in runs if r.get("finished")], len(paths)


def peers_table(sweep: Mapping, spec: Mapping, runs_by_cell: Mapping, planned_by_cell: Mapping) -> list[str]:
    """The selected rows, each peer after the row its `after` names (at the end without one)."""
    episodes, final, wanted = spec["episodes"], spec.get("final", []), spec.get("rows")
    rows = selected(sweep["rows"], wanted)
    peers = list(spec.get("peers", []))
    lines = _header(episodes)
    for row in [*rows, None]:
        for cell in (cell for cell in runs_by_cell if row and cell[0] == row["label"]):
            s = summary(runs_by_cell[cell], episodes, final)
            lines.append(_line(_shown(cell[0], wanted), planned_by_cell[cell], s, episodes, row.get("note", "")))
        after = row["label"] if row else None
        for peer in [p for p in peers if p.get("after", None) == after]:
            curves, planned = peer_runs(peer["curves"])
            s = summary(curves, episodes, final)
            lines.append(_line(peer["label"], planned, s, episodes, peer.get("note", "")))
    return lines


def saturation_table(sweep: Mapping, spec: Mapping, runs_by_cell: Mapping, planned_by_cell: Mapping) -> list[str]:
    return peers_table(sweep, {**spec, "peers": []}, runs_by_cell, planned_by_cell)
