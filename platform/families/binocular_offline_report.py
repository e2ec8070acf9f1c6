"""The report of a binocular_offline sweep: Fig. 5.2 and the verdicts of the sweep's findings.

Fig. 5.2: (a) l_fine, (b) l_coarse and (c) l against each joint's error, one curve per sigma (mean over the test
textures, then over seeds), 3 rows x 4 joints. The V of a curve l(e) on the test grid is measured by
- `curve_measures`: the error at its minimum, the depth of its ends (the lower end over the minimum, relative to
  the minimum) and its half-width at half depth (where l crosses halfway from the minimum to the mean of the ends,
  linearly interpolated; the grid's end where it never does);
- `sharpness(at)`: (mean of l(-at), l(+at)) - l(0)) / l(0), l interpolated on the grid.
The findings' thresholds are the sweep file's (sweeps/ch5_fig_5_2.yaml).

Each run's curves come from its run directory's finished.json, else from the sweep's committed run records
(`records:`, a folder of <run key>.json: {"run_key", "joint", "sigma", "seed", "curves"}).
"""

from __future__ import annotations

import json
from pathlib import Path
from platform.families.reports import finished_cells, pyplot, save_figure, write_findings
from platform.families.runs import FINISHED
from platform.verdict import NO_RUNS, share_verdict

import numpy as np

LOSSES = ("l_fine", "l_coarse", "l")
PANELS = {"l_fine": "(a) fine scale, l_fine", "l_coarse": "(b) coarse scale, l_coarse", "l": "(c) both scales, l"}
UNITS = {"pan": "px/iteration", "tilt": "px/iteration", "vergence": "px", "cyclovergence": "deg"}


def curve_measures(errors: list[float], curve: list[float]) -> dict[str, float]:
    """The V of one curve: `argmin` (the error at the minimum), `minimum`, `end_depth` ((the lower end - minimum)
    / minimum) and `half_width` (half the span around the minimum where l stays below halfway to the ends)."""
    e, loss = np.asarray(errors, dtype=float), np.asarray(curve, dtype=float)
    low = int(np.argmin(loss))
    minimum = float(loss[low])
    level = minimum + (0.5 * (loss[0] + loss[-1]) - minimum) / 2

    def crossing(indices) -> float:  # the first error past the minimum, in this direction, where l reaches level
        for before, after in zip(indices[:-1], indices[1:]):
            if loss[after] >= level:
                return float(np.interp(level, [loss[before], loss[after]], [e[before], e[after]]))
        return float(e[indices[-1]])

    right, left = crossing(list(range(low, len(loss)))), crossing(list(range(low, -1, -1)))
    return {
        "argmin": float(e[low]),
        "minimum": minimum,
        "end_depth": (min(loss[0], loss[-1]) - minimum) / minimum,
        "half_width": (right - left) / 2,
    }


def sharpness(errors: list[float], curve: list[float], at: float) -> float:
    """(mean of l(-at) and l(+at) - l(0)) / l(0): how much the curve rises `at` away from a zero error."""
    e, loss = np.asarray(errors, dtype=float), np.asarray(curve, dtype=float)
    centre = float(np.interp(0.0, e, loss))
    return (0.5 * (np.interp(-at, e, loss) + np.interp(at, e, loss)) - centre) / centre


def rank_correlation(x: list[float], y: list[float]) -> float:
    """Spearman's rank correlation (no ties expected: sigmas are distinct, sharpness values real)."""
    rx, ry = (np.argsort(np.argsort(np.asarray(v, dtype=float))).astype(float) for v in (x, y))
    if rx.std() == 0 or ry.std() == 0:
        return float("nan")
    return float(np.corrcoef(rx, ry)[0, 1])


def run_curves(job, records: dict[str, dict]) -> dict | None:
    """A finished run's mean curves {"errors", "l_fine", "l_coarse", "l"} (a binocular_offline.Job), from its run
    directory, else its committed record."""
    finished = job.run_dir / FINISHED
    if finished.exists():
        curves = json.loads(finished.read_text())["curves"]
    elif job.key in records:
        curves = records[job.key]["curves"]
    else:
        return None
    return {name: curves[name] for name in ("errors", *LOSSES)}


def record_of(job) -> dict:
    """A finished run's committed record: its (joint, sigma, seed), budget, wall time and mean V-curves."""
    summary = json.loads((job.run_dir / FINISHED).read_text())
    curves = {name: summary["curves"][name] for name in ("errors", *LOSSES)}
    record = {"joint": job.joint, "sigma": job.sigma, "seed": job.seed}
    return record | {"batches": summary["batches"], "wall_s": summary["wall_s"], "curves": curves}


def mean_curves(runs: list[dict]) -> dict:
    """The mean over seeds of runs' curves on one grid."""
    return {"errors": runs[0]["errors"]} | {name: np.mean([r[name] for r in runs], axis=0).tolist() for name in LOSSES}


def finding(spec: dict, curves: dict[tuple[str, float], dict]) -> dict:
    """One finding's verdict and the numbers behind it; `curves` maps (joint, sigma) to the seeds' mean curves."""
    kind, share = spec["kind"], spec["share"]
    if kind == "v_centred":  # argmin within `tolerance` of 0 and both ends `depth` above the minimum
        lines, passed, total = [], 0, 0
        for name in spec["losses"]:
            ok = []
            for (joint, sigma), c in sorted(curves.items()):
                m = curve_measures(c["errors"], c[name])
                ok.append(abs(m["argmin"]) <= spec["tolerance"] and m["end_depth"] >= spec["depth"])
                if not ok[-1]:
                    lines.append(f"{name} {joint} sigma {sigma:g}: argmin {m['argmin']:g}, depth {m['end_depth']:.3f}")
            passed, total = passed + sum(ok), total + len(ok)
        verdict = share_verdict(passed, total, share)
        misses = "; failing: " + "; ".join(lines) if lines else ""
        return {"verdict": verdict, "evidence": f"{passed} of {total} curves are Vs{misses}"}
    if kind == "sharper_as_sigma_falls":  # per joint, rank correlation of sigma and sharpness(at) <= max_correlation
        lines, passed, total = [], 0, 0
        for joint in sorted({j for j, _ in curves}):
            sigmas = sorted(s for j, s in curves if j == joint)
            if len(sigmas) < 3:
                continue
            values = [sharpness(curves[joint, s]["errors"], curves[joint, s][spec["loss"]], spec["at"]) for s in sigmas]
            rho = rank_correlation(sigmas, values)
            total += 1
            passed += bool(rho <= spec["max_correlation"])
            numbers = ", ".join(f"{s:g}: {v:.3f}" for s, v in zip(sigmas, values))
            lines.append(f"{joint} rho {rho:.2f} ({numbers})")
        if not total:
            return {"verdict": NO_RUNS, "evidence": "no joint has 3 sigmas finished"}
        return {
            "verdict": share_verdict(passed, total, share),
            "evidence": f"{passed} of {total} joints; sharpness of {spec['loss']} at +-{spec['at']:g} by sigma: "
            + "; ".join(lines),
        }
    if kind == "fine_sharper_coarse_wider":  # per curve pair: fine sharper at +-at, coarse wider at half depth
        lines, passed = [], 0
        for (joint, sigma), c in sorted(curves.items()):
            fine, coarse = (sharpness(c["errors"], c[n], spec["at"]) for n in ("l_fine", "l_coarse"))
            widths = [curve_measures(c["errors"], c[n])["half_width"] for n in ("l_fine", "l_coarse")]
            ok = fine > coarse and widths[1] > widths[0]
            passed += ok
            lines.append(
                f"{joint} {sigma:g}: sharpness {fine:.3f} vs {coarse:.3f}, width {widths[0]:.1f} vs {widths[1]:.1f}"
                + ("" if ok else " (no)")
            )
        return {
            "verdict": share_verdict(passed, len(curves), share),
            "evidence": f"{passed} of {len(curves)} (joint, sigma) pairs, fine vs coarse: " + "; ".join(lines),
        }
    raise ValueError(f"findings: unknown kind {kind!r}")


def figure(sweep: dict, curves: dict[tuple[str, float], dict], path: Path) -> Path:
    """Fig. 5.2: rows l_fine, l_coarse, l; columns the sweep's joints; one curve per sigma."""
    plt = pyplot()

    joints, sigmas = sweep["joints"], sorted(float(s) for s in sweep["sigmas"])
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(sigmas)))
    fig, axes = plt.subplots(len(LOSSES), len(joints), figsize=(3.4 * len(joints), 8.4), squeeze=False)
    for row, name in enumerate(LOSSES):
        for column, joint in enumerate(joints):
            ax = axes[row][column]
            for sigma, colour in zip(sigmas, colours):
                if (joint, sigma) in curves:
                    c = curves[joint, sigma]
                    ax.plot(c["errors"], c[name], color=colour, label=f"sigma {sigma:g}")
            if not ax.lines:
                ax.text(0.5, 0.5, "no finished runs", ha="center", transform=ax.transAxes)
            ax.set_title(f"{PANELS[name]}: {joint}", fontsize=9)
            ax.set_xlabel(f"{joint} error ({UNITS[joint]})", fontsize=8)
            ax.tick_params(labelsize=7)
        axes[row][0].set_ylabel(name)
    drawn = [ax for ax in axes.flat if ax.lines]
    if drawn:
        drawn[0].legend(fontsize=7)
    fig.suptitle(sweep.get("title", sweep["name"]), fontsize=10)
    return save_figure(fig, path)


def write_report(sweep: dict, jobs: list) -> dict[str, Path]:
    """fig_5_2.png and findings.md in the sweep's report folder; returns the files."""
    runs, out = finished_cells(sweep, jobs, run_curves, lambda job: (job.joint, job.sigma), record_of)
    if out is None:
        return {}
    curves = {cell: mean_curves(found) for cell, found in runs.items()}
    files = {"fig_5_2": figure(sweep, curves, out / "fig_5_2.png")}
    first = jobs[0].cfg
    ran = (
        f"Runs finished: {sum(len(v) for v in runs.values())} of {len(jobs)} ({first.batches} batches of "
        f"{first.batch_size} from {first.samples} views each). Curves: the mean over the test textures and seeds."
    )
    lines = [
        "| joint | sigma | seeds | loss | argmin | minimum | end depth | half-width |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (joint, sigma), c in sorted(curves.items()):
        for name in LOSSES:
            m = curve_measures(c["errors"], c[name])
            lines.append(
                f"| {joint} | {sigma:g} | {len(runs[joint, sigma])} | {name} | {m['argmin']:g} | {m['minimum']:.5f} "
                f"| {m['end_depth']:.3f} | {m['half_width']:.2f} |"
            )
    return write_findings(sweep, out, files, ran, lambda spec: finding(spec, curves), lines)
