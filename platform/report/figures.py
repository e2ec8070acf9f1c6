"""Figures: the thesis's learning-curve figures (Figs. 6.6-6.10) and a performance profile per finding."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from platform.report.stats import (
    NOT_LEARNED_THRESHOLD,
    PROFILE_TAUS,
    History,
    did_not_learn,
    mean_curve,
    performance_profile,
    run_score,
)
from platform.report.text import value_text
from platform.report.verdicts import Cell, cell_name, finding_cells
from platform.sweep_schema import row_cells

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


@dataclass(frozen=True)
class FigureSpec:
    number: str  # "6.6": the thesis figure, and the row `figure` key that selects it
    title: str
    prefix: str  # rows without a `figure` key: comparable rows whose label starts with this
    drop_failed: bool = False  # Fig. 6.7: runs scoring <= NOT_LEARNED_THRESHOLD removed


FIGURES = (
    FigureSpec("6.6", "default agent", "default ("),
    FigureSpec(
        "6.7", f"default agent, runs scoring <= {NOT_LEARNED_THRESHOLD:g} % removed", "default (", drop_failed=True
    ),
    FigureSpec("6.8", "AS agent", "AS"),
    FigureSpec("6.9", "BN agent", "BN"),
    FigureSpec("6.10", "H-TD3 agent", "H-TD3"),
)


def in_figure(row: Mapping, spec: FigureSpec) -> bool:
    """A row's optional `figure` key (a quoted number or a list of them: YAML reads 6.10 as 6.1) names its
    figures; without it, the label prefix decides, and non-comparable rows (appendix figures) are left out."""
    if "figure" in row:
        wanted = row["figure"]
        return spec.number in ([wanted] if isinstance(wanted, str) else [str(w) for w in wanted])
    return bool(row.get("comparable", True)) and row["label"].startswith(spec.prefix)


Panel = tuple[Mapping, list[tuple[object, int, tuple[np.ndarray, np.ndarray, np.ndarray]]]]


def figure_panels(sweep: Mapping, curves_by_cell: Mapping[Cell, Sequence[History]], spec: FigureSpec) -> list[Panel]:
    """What one figure shows, apart from drawing it: per row of the figure, (row, [(value, n runs, mean
    curve)]) for the values that have a curve, after Fig. 6.7's filter where the spec asks for it."""
    panels = []
    for row in (row for row in sweep["rows"] if in_figure(row, spec)):
        lines = []
        for _, value, _ in row_cells(row):
            runs = list(curves_by_cell.get((row["label"], value), []))
            if spec.drop_failed:
                runs = [h for h in runs if not did_not_learn(run_score(h))]
            curve = mean_curve(runs)
            if curve is not None:
                lines.append((value, len(runs), curve))
        panels.append((row, lines))
    return panels


def _draw(spec: FigureSpec, panels: Sequence[Panel], path: Path) -> None:
    figure = Figure(figsize=(5 * len(panels), 4), layout="constrained")
    FigureCanvasAgg(figure)  # Agg without pyplot: no global backend, no GUI
    for index, (row, lines) in enumerate(panels):
        axes = figure.add_subplot(1, len(panels), index + 1)
        name = row.get("param", "").rsplit(".", 1)[-1]
        for value, n_runs, (steps, mean, std) in lines:
            (line,) = axes.plot(steps, mean, label=f"{name} = {value_text(value)} (n={n_runs})")
            axes.fill_between(steps, mean - std, mean + std, color=line.get_color(), alpha=0.2)
        if lines:
            axes.legend(fontsize=8)
        else:
            axes.text(0.5, 0.5, "no finished runs", ha="center", va="center", transform=axes.transAxes)
        axes.set_title(row["label"], fontsize=10)
        axes.set_xlabel("training episodes")
        axes.set_ylabel("success rate (%)")
        axes.set_ylim(0, 100)
        axes.grid(alpha=0.3)
    figure.suptitle(f"Fig. {spec.number}: {spec.title}")
    figure.savefig(path, dpi=100)


def learning_curve_figures(
    sweep: Mapping, curves_by_cell: Mapping[Cell, Sequence[History]], out_dir: str | Path
) -> list[Path]:
    """Figs. 6.6-6.10 as fig_6_6.png ...: one panel per sweep row, one line per value, mean ± std over
    seeds shaded; a figure without rows in this sweep is skipped."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for spec in FIGURES:
        panels = figure_panels(sweep, curves_by_cell, spec)
        if panels:
            path = out_dir / f"fig_{spec.number.replace('.', '_')}.png"
            _draw(spec, panels, path)
            paths.append(path)
    return paths


def performance_profile_figures(
    sweep: Mapping, scores_by_cell: Mapping[Cell, Sequence[float]], out_dir: str | Path
) -> list[Path]:
    """profile_<ID>.png per finding with a finished run: one line (with its CI band) per cell of the finding."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for finding in sweep.get("findings", []):
        cells = [cell for cell in finding_cells(finding) if scores_by_cell.get(cell)]
        if not cells:
            continue
        figure = Figure(figsize=(6, 4), layout="constrained")
        FigureCanvasAgg(figure)
        axes = figure.add_subplot()
        for cell in cells:
            profile, ci = performance_profile(scores_by_cell[cell])
            (line,) = axes.plot(PROFILE_TAUS, profile, label=f"{cell_name(cell)} (n={len(scores_by_cell[cell])})")
            axes.fill_between(PROFILE_TAUS, ci[0], ci[1], color=line.get_color(), alpha=0.2)
        axes.set_xlabel("run score τ (mean evaluation success, %)")
        axes.set_ylabel("fraction of runs scoring above τ")
        axes.set_ylim(-0.02, 1.02)
        axes.grid(alpha=0.3)
        axes.legend(fontsize=8)
        axes.set_title(f"{finding['id']}: {finding['claim']}", fontsize=9)
        path = out_dir / f"profile_{finding['id']}.png"
        figure.savefig(path, dpi=100)
        paths.append(path)
    return paths
