"""The report of a binocular sweep: Figs. 5.5-5.8, the random-weights control and the verdicts of the sweep's
findings (section 5.4.3).

- Fig. 5.5: the reconstruction error l (eq. 5.12, the joint's pathway) against each joint's error on the
  controlled-error set of the last evaluation: one blue curve per stimulus (the first seed's), the red mean over
  stimuli and seeds; beside it the same mean for the untrained learner (the random-weights control).
- Fig. 5.6: the probability of each action against the joint's error: the share of stimuli and seeds whose greedy
  action it is (the epsilon-greedy policy adds epsilon / n_actions to each).
- Fig. 5.7: the median |error| after an episode (10 iterations) of the behaviour set against the training
  iterations, with the 10-90 % and 25-75 % quantiles shaded (mean over seeds) and the 1 px line.
- Fig. 5.8: the signed error along the last evaluation's 20 greedy iterations from each initial error (10-90 %
  shaded), the red mean |error| and the [-1, 1] band.

Each run's numbers come from its run directory (metrics.jsonl, test_sets_initial.json, test_sets_final.json),
else from the sweep's committed run records (`records:`, a folder of <run key>.json: {"run_key", "label",
"metrics": [per-step records], "initial": sets, "final": sets}).
"""

from __future__ import annotations

import json
from pathlib import Path
from platform import tracking
from platform.families.reports import finished_data, pyplot, report_folder, save_figure, write_findings
from platform.families.runs import FINISHED
from platform.verdict import three_way

import numpy as np

from components.agents.aec import JOINTS
from components.envs.binocular.world import CYCLOVERGENCE_ACTIONS, PAN_TILT_VERGENCE_ACTIONS

INITIAL_SETS, FINAL_SETS = "test_sets_initial.json", "test_sets_final.json"
UNITS = {"pan": "px/it", "tilt": "px/it", "vergence": "px", "cyclovergence": "deg"}
ACTIONS = {"pan": PAN_TILT_VERGENCE_ACTIONS, "tilt": PAN_TILT_VERGENCE_ACTIONS}
ACTIONS |= {"vergence": PAN_TILT_VERGENCE_ACTIONS, "cyclovergence": CYCLOVERGENCE_ACTIONS}


def rounded(value, digits: int = 5):
    """A test set's nested lists with floats cut to `digits` significant digits: a record stays small."""
    if isinstance(value, list):
        return [rounded(v, digits) for v in value]
    if isinstance(value, dict):
        return {k: rounded(v, digits) for k, v in value.items()}
    return float(f"{value:.{digits}g}") if isinstance(value, float) else value


def run_data(job, records: dict[str, dict]) -> dict | None:
    """A finished run's metrics and test sets (a platform.families.binocular.Job), from its run directory, else its
    committed record."""
    run_dir = job.run_dir
    if (run_dir / FINISHED).exists():
        return {
            "metrics": tracking.read_metrics(run_dir),
            "initial": json.loads((run_dir / INITIAL_SETS).read_text())["sets"],
            "final": json.loads((run_dir / FINAL_SETS).read_text())["sets"],
        }
    return records.get(job.key)


def record_of(job) -> dict:
    """A finished run's committed record: its metrics and test sets, rounded to 5 significant digits."""
    return {"label": f"seed {job.seed}", **rounded(run_data(job, {}))}


def v_depth(errors: list[float], loss: np.ndarray) -> float:
    """How V-shaped a mean curve l(e) is: (mean of l at the two extreme errors - l at the error nearest 0) / that
    l at 0; ~0 for a flat curve, > 0 for a V."""
    centre = int(np.argmin(np.abs(errors)))
    return float((loss[[0, -1]].mean() - loss[centre]) / loss[centre])


def mean_curve(sets: dict, joint: str) -> np.ndarray:
    """l against the error, averaged over the stimuli: [points]."""
    return np.asarray(sets[joint]["loss"]).mean(axis=1)


def end_quantile(metrics: list[dict], joint: str, q: str = "q50") -> float:
    """The last evaluation's quantile `q` of the episode-end |error|."""
    key = f"{joint}_abs_error_{q}"
    return [r["metrics"][key] for r in metrics if key in r["metrics"]][-1]


def finding(spec: dict, runs: list[dict]) -> dict:
    """One finding's verdict and the numbers behind it (`kind`: the rule; see sweeps/ch5_online.yaml)."""
    kind, joints = spec["kind"], spec.get("joints", list(JOINTS))
    threshold = spec["threshold"]
    if kind == "sub_pixel_end":  # every seed's median episode-end |error| below the threshold, on every joint
        values = {joint: [end_quantile(run["metrics"], joint) for run in runs] for joint in joints}
    elif kind == "within_iterations":  # the median |error| after `iterations` greedy iterations of the last test
        values = {
            joint: [
                float(np.median(np.abs(np.asarray(run["final"][joint]["behaviour"])[:, spec["iterations"]])))
                for run in runs
            ]
            for joint in joints
        }
    elif kind == "flat_untrained":  # the untrained learner's mean l(e) has a V depth below the threshold
        values = {
            joint: [abs(v_depth(run["initial"][joint]["errors"], mean_curve(run["initial"], joint))) for run in runs]
            for joint in joints
        }
    else:
        raise ValueError(f"findings: unknown kind {kind!r}")
    passed = [v < threshold for joint in joints for v in values[joint]]
    failed_all = any(values[joint] and all(v >= threshold for v in values[joint]) for joint in joints)
    numbers = "; ".join(f"{joint} " + ", ".join(f"{v:.3g}" for v in values[joint]) for joint in joints)
    return {
        "verdict": three_way(passed, failed_all),
        "evidence": f"{spec['measure']} per seed (< {threshold}): {numbers}",
    }


def fig_5_5(runs: list[dict], which: str, title: str, path: Path) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), squeeze=False)
    for ax, joint in zip(axes[0], JOINTS):
        errors = runs[0][which][joint]["errors"]
        for curve in np.asarray(runs[0][which][joint]["loss"]).T:
            ax.plot(errors, curve, color="tab:blue", alpha=0.35, lw=0.8)
        mean = np.mean([mean_curve(run[which], joint) for run in runs], axis=0)
        ax.plot(errors, mean, color="tab:red", lw=2, label=f"mean ({len(runs)} seeds)")
        ax.set_xlabel(f"{joint} error ({UNITS[joint]})")
        ax.set_title(f"{joint}: V depth {v_depth(errors, mean):.2f}", fontsize=9)
    axes[0][0].set_ylabel("reconstruction error l")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)


def fig_5_6(runs: list[dict], path: Path) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), squeeze=False)
    for ax, joint in zip(axes[0], JOINTS):
        errors, actions = runs[0]["final"][joint]["errors"], ACTIONS[joint]
        chosen = np.concatenate([np.asarray(run["final"][joint]["action"]) for run in runs], axis=1)  # [points, n]
        probability = np.stack([(chosen == a).mean(axis=1) for a in range(len(actions))])  # [actions, points]
        ax.imshow(
            probability,
            origin="lower",
            aspect="auto",
            cmap="viridis",
            vmin=0,
            vmax=1,
            extent=(errors[0], errors[-1], -0.5, len(actions) - 0.5),
        )
        ax.set_yticks(range(len(actions)), [f"{a:g}" for a in actions], fontsize=7)
        ax.set_xlabel(f"{joint} error ({UNITS[joint]})")
        ax.set_title(joint, fontsize=9)
    axes[0][0].set_ylabel("action")
    fig.suptitle("Fig. 5.6: probability of each greedy action against the joint error", fontsize=10)
    return save_figure(fig, path)


def fig_5_7(runs: list[dict], episode_steps: int, worlds: int, path: Path) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), squeeze=False)
    for ax, joint in zip(axes[0], JOINTS):
        evaluations = [[r for r in run["metrics"] if f"{joint}_abs_error_q50" in r["metrics"]] for run in runs]
        length = min(len(e) for e in evaluations)
        x = np.array([r["step"] * episode_steps for r in evaluations[0][:length]])

        def quantile(q: str) -> np.ndarray:
            return np.mean([[r["metrics"][f"{joint}_abs_error_{q}"] for r in e[:length]] for e in evaluations], 0)

        ax.fill_between(x, quantile("q10"), quantile("q90"), color="tab:red", alpha=0.15, lw=0)
        ax.fill_between(x, quantile("q25"), quantile("q75"), color="tab:red", alpha=0.3, lw=0)
        ax.plot(x, quantile("q50"), color="tab:red", lw=2, marker=".")
        ax.axhline(1.0, color="k", ls=":", lw=1)
        ax.set_xlabel(f"training iterations (of {worlds} worlds)")
        ax.set_title(f"{joint} |error| after an episode ({UNITS[joint]})", fontsize=9)
    axes[0][0].set_ylabel("median |error|")
    fig.suptitle(f"Fig. 5.7: episode-end error against training time ({len(runs)} seeds)", fontsize=10)
    return save_figure(fig, path)


def fig_5_8(runs: list[dict], path: Path) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), squeeze=False)
    for ax, joint in zip(axes[0], JOINTS):
        trajectories = np.concatenate([np.asarray(run["final"][joint]["behaviour"]) for run in runs])
        x = np.arange(trajectories.shape[1])
        ax.fill_between(
            x, *np.quantile(trajectories, [0.1, 0.9], axis=0), color="tab:blue", alpha=0.25, lw=0, label="10-90 %"
        )
        ax.plot(x, np.abs(trajectories).mean(axis=0), color="tab:red", lw=2, label="mean |error|")
        for bound in (-1, 1):
            ax.axhline(bound, color="k", ls="--", lw=1)
        ax.set_xlabel("iteration")
        ax.set_title(f"{joint} error ({UNITS[joint]})", fontsize=9)
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Fig. 5.8: fixation and tracking from evenly spaced initial errors", fontsize=10)
    return save_figure(fig, path)


def write_report(sweep: dict, jobs: list) -> dict[str, Path]:
    """fig_5_5.png, fig_5_5_random_weights.png, fig_5_6.png, fig_5_7.png, fig_5_8.png and findings.md in the
    sweep's report folder; returns the files."""
    runs = [data for _, data in finished_data(sweep, jobs, run_data)]
    out = report_folder(sweep, jobs, len(runs), record_of)
    if out is None:
        return {}
    steps = jobs[0].cfg.env.episode_steps
    files = {
        "fig_5_5": fig_5_5(
            runs, "final", "Fig. 5.5: reconstruction error against the joint error (trained)", out / "fig_5_5.png"
        ),
        "fig_5_5_random_weights": fig_5_5(
            runs,
            "initial",
            "Random weights: the untrained learner's reconstruction error",
            out / "fig_5_5_random_weights.png",
        ),
        "fig_5_6": fig_5_6(runs, out / "fig_5_6.png"),
        "fig_5_7": fig_5_7(runs, steps, jobs[0].cfg.env.num_envs, out / "fig_5_7.png"),
        "fig_5_8": fig_5_8(runs, out / "fig_5_8.png"),
    }
    last = max(r["step"] for r in runs[0]["metrics"])
    ran = (
        f"Runs finished: {len(runs)} of {len(jobs)}; {last} episodes of {jobs[0].cfg.env.num_envs} worlds x {steps} "
        f"iterations each. Test sets: {jobs[0].cfg.evaluation.stimuli} stimuli at {jobs[0].cfg.evaluation.distance} m."
    )
    lines = [
        "Per joint, mean over seeds: the last evaluation's median episode-end |error|, the trained and the untrained "
        "mean l(e) (its V depth, the error of its minimum, its mean).",
        "",
        "| joint | median end abs error | trained V depth | trained minimum at | trained mean l | untrained V depth "
        "| untrained mean l |",
        "|---|---|---|---|---|---|---|",
    ]
    for joint in JOINTS:
        errors = runs[0]["final"][joint]["errors"]
        trained = np.mean([mean_curve(run["final"], joint) for run in runs], axis=0)
        untrained = np.mean([mean_curve(run["initial"], joint) for run in runs], axis=0)
        median = np.mean([end_quantile(run["metrics"], joint) for run in runs])
        lines.append(
            f"| {joint} | {median:.3f} {UNITS[joint]} | {v_depth(errors, trained):.3f} | "
            f"{errors[int(np.argmin(trained))]:.2f} {UNITS[joint]} | {trained.mean():.4f} | "
            f"{v_depth(errors, untrained):.3f} | {untrained.mean():.4f} |"
        )
    return write_findings(sweep, out, files, ran, lambda spec: finding(spec, runs), lines)
