"""The report of a curiosity sweep: Fig. 4.1 (b-e) for each learner and the verdicts of the sweep's findings.

Fig. 4.1 (b-e) is "a cumulative plot showing the per-iteration probability of a contact between the 2 arms and a
cube (red) or between themselves (blue), as a function of training time": read here as stacked areas, per
episode (200 iterations of the N worlds), the fraction of control steps with an arm-cube contact (red, bottom)
and with an arm-arm contact (blue, stacked on it), mean over seeds. The thesis shows the stochastic learner's.

Each run's curves come from its run directory's metrics.jsonl, else from the sweep's committed run records
(`records:`, a folder of <run key>.json: {"run_key", "label", "episodes": [per-episode metrics]}).
"""

from __future__ import annotations

from pathlib import Path
from platform import tracking
from platform.families.reports import finished_cells, pyplot, save_figure, write_findings
from platform.families.runs import FINISHED
from platform.verdict import CONTRADICTED, HOLDS, INCONCLUSIVE, NO_RUNS, three_way

import numpy as np

CURVES = (
    "cube_contact",
    "self_contact",
    "prediction_error",
    "prediction_error_std",
    "reward",
    "arm_speed",
    "entropy",
    "alpha",
)
# the share of a run's episodes that make its end; its start is its episodes of uniform-random actions
WINDOW = 0.2


def record_of(job) -> dict:
    """A finished run's committed record: its label and per-episode metrics."""
    episodes = [record["metrics"] for record in tracking.read_metrics(job.run_dir)]
    return {"label": f"{job.row} {job.learner} seed {job.seed}", "episodes": episodes}


def run_curves(job, records: dict[str, dict]) -> dict[str, np.ndarray] | None:
    """Per-episode metrics of a finished run (a platform.families.curiosity.Job), from its run directory, else its
    committed record."""
    run_dir = job.run_dir
    if (run_dir / FINISHED).exists():
        episodes = [record["metrics"] for record in tracking.read_metrics(run_dir)]
    elif job.key in records:
        episodes = records[job.key]["episodes"]
    else:
        return None
    curves = {name: np.array([e.get(name, np.nan) for e in episodes]) for name in CURVES}
    curves["contacts"] = curves["cube_contact"] + curves["self_contact"]
    # the episodes wholly inside the uniform-random warm-up (at least the first): the policy before learning
    curves["random_episodes"] = max(1, job.cfg.learner.random_steps // job.cfg.env.episode_steps)
    return curves


def ends(run: dict, name: str) -> tuple[float, float]:
    """A run's metric `name` at its start (mean over its random-action episodes) and its end (mean over its last
    WINDOW of episodes)."""
    curve = run[name]
    width = max(1, int(round(len(curve) * WINDOW)))
    return float(np.nanmean(curve[: run["random_episodes"]])), float(np.nanmean(curve[-width:]))


def change(runs: list[dict], name: str) -> list[tuple[float, float]]:
    return [ends(run, name) for run in runs]


def verdict_of(changes: list[float], want: str) -> str:
    """`want` 'up' or 'down': holds if every seed moves that way, contradicted if every seed moves the other."""
    sign = 1 if want == "up" else -1
    return three_way([sign * c > 0 for c in changes], all(sign * c < 0 for c in changes))


def finding(spec: dict, curves: dict) -> dict:
    """One finding's verdict and the numbers behind it (`kind`: the rule; see sweeps/ch4_fig_4_1.yaml)."""
    runs = curves.get((spec.get("row"), spec.get("learner", "sac")), [])
    kind = spec["kind"]
    if kind in ("increases", "decreases"):
        pairs = change(runs, spec["metric"])
        verdict = verdict_of([b - a for a, b in pairs], "up" if kind == "increases" else "down")
        numbers = ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in pairs)
        return {"verdict": verdict, "evidence": f"{spec['metric']} random -> last {WINDOW:.0%} per seed: {numbers}"}
    if kind == "not_reduced":  # the end stays within `tolerance` (relative) of the start, or above it
        pairs = change(runs, spec["metric"])
        kept = [b >= a * (1 - spec["tolerance"]) for a, b in pairs]
        verdict = three_way(kept)
        numbers = ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in pairs)
        return {"verdict": verdict, "evidence": f"{spec['metric']} random -> last {WINDOW:.0%} per seed: {numbers}"}
    if kind == "decreases_not_vanishing":  # down, but the end keeps more than `floor` of the start
        pairs = change(runs, "contacts")
        down = verdict_of([b - a for a, b in pairs], "down")
        kept = all(b > spec["floor"] * a for a, b in pairs)
        verdict = CONTRADICTED if down == HOLDS and not kept else down  # down, but to nothing: removed
        numbers = ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in pairs)
        return {"verdict": verdict, "evidence": f"contacts random -> last {WINDOW:.0%} per seed: {numbers}"}
    if kind == "fast_high_entropy":  # SAC's end arm speed above the random warm-up's, and its entropy above -|A|
        pairs = change(runs, "arm_speed")
        entropy = [ends(r, "entropy")[1] for r in runs]
        fast = [b > a for a, b in pairs]
        wide = [h > -spec["action_dim"] for h in entropy]
        both = [f and w for f, w in zip(fast, wide)]
        verdict = three_way(both)
        speeds = ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in pairs)
        return {
            "verdict": verdict,
            "evidence": f"arm speed (|q'| / top speed) random -> last per seed: {speeds}; end entropy "
            f"{', '.join(f'{h:.2f}' for h in entropy)} (target -{spec['action_dim']})",
        }
    if kind == "less_stable":  # TD3's spread over seeds of the end prediction error above SAC's, in most rows
        rows, wins, lines = spec["rows"], 0, []
        for row in rows:
            spreads = {}
            for learner in ("td3", "sac"):
                ends_ = [ends(r, "prediction_error")[1] for r in curves.get((row, learner), [])]
                spreads[learner] = float(np.std(ends_) / (abs(np.mean(ends_)) + 1e-12)) if len(ends_) > 1 else np.nan
            wins += spreads["td3"] > spreads["sac"]
            lines.append(f"{row}: td3 {spreads['td3']:.2f}, sac {spreads['sac']:.2f}")
        measured = [
            row for row in rows if len(curves.get((row, "td3"), [])) > 1 and len(curves.get((row, "sac"), [])) > 1
        ]
        verdict = (
            NO_RUNS if not measured else HOLDS if wins > len(rows) / 2 else CONTRADICTED if wins == 0 else INCONCLUSIVE
        )
        return {
            "verdict": verdict,
            "evidence": "coefficient of variation over seeds of the end prediction error: " + "; ".join(lines),
        }
    raise ValueError(f"findings: unknown kind {kind!r}")


def figure(sweep: dict, curves: dict, learner: str, path: Path) -> Path:
    """Fig. 4.1 (b-e) for one learner: one panel per row, stacked contact probabilities against iterations."""
    plt = pyplot()

    rows = sweep["rows"]
    fig, axes = plt.subplots(1, len(rows), figsize=(3.6 * len(rows), 3.0), sharey=True, squeeze=False)
    for ax, row in zip(axes[0], rows):
        runs = curves.get((row["label"], learner), [])
        ax.set_title(f"({row.get('panel', '')}) {row['label']}", fontsize=9)
        ax.set_xlabel("training iterations (control steps)")
        if not runs:
            ax.text(0.5, 0.5, "no finished runs", ha="center", transform=ax.transAxes)
            continue
        length = min(len(r["cube_contact"]) for r in runs)
        cube = np.mean([r["cube_contact"][:length] for r in runs], axis=0)
        arm = np.mean([r["self_contact"][:length] for r in runs], axis=0)
        x = np.arange(1, length + 1) * sweep.get("episode_steps", 200)
        ax.fill_between(x, 0, cube, color="tab:red", alpha=0.8, label="arm-cube")
        ax.fill_between(x, cube, cube + arm, color="tab:blue", alpha=0.8, label="arm-arm")
        ax.text(0.02, 0.95, f"{len(runs)} seeds", transform=ax.transAxes, va="top", fontsize=8)
    axes[0][0].set_ylabel("P(contact) per iteration, stacked")
    drawn = [ax for ax in axes[0] if ax.collections]
    if drawn:
        drawn[-1].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"Fig. 4.1 (b-e), {learner}: {sweep.get('title', sweep['name'])}", fontsize=10)
    return save_figure(fig, path)


def write_report(sweep: dict, jobs: list) -> dict[str, Path]:
    """fig_4_1_<learner>.png per learner and findings.md in the sweep's report folder; returns the files."""
    curves, out = finished_cells(sweep, jobs, run_curves, lambda job: (job.row, job.learner), record_of)
    if out is None:
        return {}
    files = {
        f"fig_4_1_{learner}": figure(sweep, curves, learner, out / f"fig_4_1_{learner}.png")
        for learner in sweep["learners"]
    }
    ran = (
        f"Runs finished: {sum(len(v) for v in curves.values())} of {len(jobs)}. Start: a run's episodes of "
        f"uniform-random actions (the policy before learning); end: its last {WINDOW:.0%} of episodes."
    )
    lines = [
        "| row | learner | seeds | cube contact start -> end | self contact start -> end | "
        "prediction error start -> end |",
        "|---|---|---|---|---|---|",
    ]
    for (row, learner), runs in curves.items():
        cells = []
        for name in ("cube_contact", "self_contact", "prediction_error"):
            pairs = change(runs, name)
            cells.append(f"{np.mean([a for a, _ in pairs]):.4f} -> {np.mean([b for _, b in pairs]):.4f}")
        lines.append(f"| {row} | {learner} | {len(runs)} | " + " | ".join(cells) + " |")
    return write_findings(sweep, out, files, ran, lambda spec: finding(spec, curves), lines)
