"""Chapter 3's encoders as a platform family: one run, the sweeps of Figs. 3.4 and 3.5, and their report.

A run (a job) is one architecture on one data configuration, for every d_z of `d_z` and every repetition:
all its (seed, d_z) networks train at once (components/encoders/training.py), or, on the two arms, seed by seed,
each seed's results kept in the run directory as it finishes. Its run key hashes the
resolved conf/encoders.yaml; MLflow gets r_m and r_e per seed as metrics whose step is d_z.

    python -m platform encoders encoders_arch=C encoders_data.d_e=10 d_z=[1,4,8] repetitions=3
    python -m platform sweep=ch3_fig_3_4 [encoders_training=thesis]
    python -m platform status sweep=ch3_fig_3_4
    python -m platform report sweep=ch3_fig_3_4

A sweep file (`family: encoders`) lists `architectures`, `panels` (a label and the overrides of one data
configuration), `d_z`, `repetitions`, `budget` (an encoders_training choice), optional `overrides` for every
job, optional `workers` (jobs at once, each in its own process; `launcher.workers=N` on the command line), and
`findings` (below).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path
from platform import tracking
from platform.build import build
from platform.config import ConfigError, compose_run, require_store, tracking_uri
from platform.families import encoders_two_arms_report as two_arms_report
from platform.families import runs
from platform.families.jobs import (
    SweepJob,
    require_keys,
    run_sweep_jobs,
    split_workers,
    sweep_in_workers,
    sweep_jobs,
    sweep_plan,
    sweep_status,
)
from platform.families.reports import finished_data
from platform.paths import run_dir
from platform.records import write_records
from platform.sweep import load_sweep
from platform.sweep_kinds import Plan
from platform.verdict import CONTRADICTED, HOLDS, INCONCLUSIVE, NO_RUNS

import numpy as np
import torch
from omegaconf import DictConfig, ListConfig, OmegaConf

CONFIG_NAME = "encoders"
SWEEP_KEYS = ("family", "name", "architectures", "panels", "d_z", "repetitions", "budget")


# -- one run -----------------------------------------------------------------------------------------


GROUPS = {  # this family's config groups and the registry kind each builds
    "encoders_data": "encoder_data",
    "encoders_arch": "encoder_arch",
    "encoders_training": "encoder_training",
}
USAGE = """\
usage: python -m platform encoders [GROUP=CHOICE ...] [key=value ...]: one job of Chapter 3's encoders
  one architecture on one data configuration, for every d_z and repetition, tracked in MLflow
  e.g. python -m platform encoders encoders_arch=C encoders_data.d_e=10 d_z=[1,4,8] repetitions=3
  groups: encoders_data, encoders_arch, encoders_training (python -m platform list shows their choices)
  keys: d_z (a list), repetitions, threads, output_dir, tracking.uri, tracking.experiment
"""


def compose_job(overrides: list[str]) -> DictConfig:
    return compose_run(overrides, CONFIG_NAME)


def components(cfg: DictConfig):
    """Data spec, architecture and schedule from their groups; every bad key is one ConfigError line."""
    spec, architecture, schedule = (build(kind, group, cfg[group]) for group, kind in GROUPS.items())
    d_zs = OmegaConf.to_container(cfg.d_z, resolve=True) if isinstance(cfg.d_z, ListConfig) else [cfg.d_z]
    if not d_zs or not all(isinstance(d, int) and not isinstance(d, bool) and d >= 1 for d in d_zs):
        raise ConfigError(f"d_z: expected a list of ints >= 1, got {d_zs!r}")
    if not isinstance(cfg.repetitions, int) or cfg.repetitions < 1:
        raise ConfigError(f"repetitions: expected an int >= 1, got {cfg.repetitions!r}")
    return spec, architecture, schedule, sorted(set(d_zs))


def trainer(spec):
    """The training of a data kind, and whether it trains seed by seed: synthetic sources train every seed in one
    group (components/encoders/training.py); the two arms train one seed at a time, each independent of the others
    and up to an hour on a core (realistic_training.py), so a killed job resumes at its next seed."""
    # Each data kind's trainer imports its own simulator and data code: only the one a job uses.
    from components.encoders.realistic import RealisticSpec

    if isinstance(spec, RealisticSpec):
        from components.encoders.realistic_training import train_and_read_out  # MuJoCo's two arms

        return train_and_read_out, True
    from components.encoders.training import train_and_read_out  # synthetic sources

    return train_and_read_out, False


def job_identity(cfg: DictConfig) -> tuple[str, Path]:
    key = tracking.run_key(OmegaConf.to_container(cfg, resolve=True), 0)
    return key, run_dir(cfg, key)


def run_job(cfg: DictConfig, extra_tags: dict[str, str] | None = None) -> dict:
    """Train and read out one job, tracked in MLflow; a finished job (same run key) is not rerun."""
    spec, architecture, schedule, d_zs = components(cfg)
    key, run_dir = job_identity(cfg)
    if (summary := runs.finished_summary(key, run_dir)) is not None:
        return summary
    results, wall = runs.read_partial(run_dir)  # a killed job's finished seeds
    train, seed_by_seed = trainer(spec)
    todo = [s for s in range(cfg.repetitions) if (s, d_zs[0]) not in results]
    torch.set_num_threads(cfg.threads)
    data = cfg.encoders_data
    label = f"n{data.n}-dm{data.d_m}-de{data.d_e}" if data.name == "synthetic" else data.name
    tags = {"family": "encoders", "arch": architecture.name, "budget": str(cfg.encoders_training.batches)}
    tracker = runs.start_tracker(cfg, key, run_dir, f"{architecture.name}-{label}", tags | (extra_tags or {}))
    with tracker:
        for seeds in [[s] for s in todo] if seed_by_seed else [todo] if todo else []:
            started = time.perf_counter()
            results |= train(spec, architecture, seeds, d_zs, schedule)
            wall += time.perf_counter() - started
            runs.write_partial(run_dir, results, wall)
        for d_z in d_zs:
            per_seed = {s: results[(s, d_z)] for s in range(cfg.repetitions)}
            names = [k for k, v in per_seed[0].items() if isinstance(v, float)]  # not the realistic data's error maps
            metrics = {f"{name}/seed{s}": r[name] for s, r in per_seed.items() for name in names}
            metrics |= {name: float(np.mean([r[name] for r in per_seed.values()])) for name in names}
            tracker.log_metrics(metrics, step=d_z)
        d_min = getattr(spec, "d_min", None)
        results = {f"{s},{d_z}": r for (s, d_z), r in results.items()}
        summary = runs.finish_run(tracker, {"wall_s": wall, "d_min": d_min, "results": results})
    print(f"run {key}: {architecture.name} {label}, {len(d_zs)} d_z x {cfg.repetitions} repetitions in {wall:.0f} s")
    return summary


def main(args: list[str]) -> None:
    """`python -m platform encoders [overrides]`: one job."""
    runs.run_command(args, USAGE, CONFIG_NAME, compose_job, components, run_job)


# -- sweeps ------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Job(SweepJob):
    arch: str
    panel: str


def expand(sweep: dict, overrides: list[str]) -> list[Job]:
    """One job per (panel, architecture), panel by panel (a partly run grid has whole columns of its figure),
    each config composed and validated before anything runs."""
    require_keys(sweep, SWEEP_KEYS)
    d_z = "[" + ",".join(str(int(d)) for d in sweep["d_z"]) + "]"
    budget, repetitions = f"encoders_training={sweep['budget']}", f"repetitions={sweep['repetitions']}"
    cells = (
        (
            [budget, f"encoders_arch={arch}", *panel["overrides"], f"d_z={d_z}", repetitions],
            f"sweep panel {panel['label']!r}, architecture {arch}",
            (arch, panel["label"]),
        )
        for panel in sweep["panels"]
        for arch in sweep["architectures"]
    )
    return sweep_jobs(sweep, overrides, cells, compose_job, components, job_identity, Job)


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    """Every job not finished yet under a parent MLflow run, then the report. One worker runs the jobs one after
    the other in this process; more run that many at once, each in a process of its own (a job trains on one
    thread, so a second core needs a second job)."""
    jobs = expand(sweep, overrides)
    workers, _ = split_workers(sweep, overrides)

    def describe(job: Job) -> str:
        return f"{job.arch}, {job.panel}"

    def own_tags(job: Job) -> dict[str, str]:
        return {"row": job.arch, "panel": job.panel}

    def in_process(job: Job, tags: dict[str, str]) -> int:
        try:
            run_job(job.cfg, own_tags(job) | tags)
            return 0
        except Exception as error:  # noqa: BLE001 -- one failed job must not lose the others; it is listed and retried
            print(f"run {job.key}: {type(error).__name__}: {error}", file=sys.stderr)
            return 1

    if workers == 1:
        codes = run_sweep_jobs(sweep, jobs, "encoders", overrides, in_process, describe)
    else:
        codes = sweep_in_workers(sweep, overrides, "encoders", jobs, describe, own_tags)
    report(sweep, overrides)
    return codes


def _panel_width(sweep: dict) -> int:
    """The panel column fits the longest label: status and plan stay aligned whatever the labels."""
    return max(12, *(len(panel["label"]) for panel in sweep["panels"]))


def status(sweep: dict, overrides: list[str]) -> str:
    width = _panel_width(sweep)

    def row(job: Job, state: str) -> str:
        return f"{job.arch:<14} {job.panel:<{width}} {state:<10} {job.key}"

    return sweep_status(expand(sweep, overrides), f"{'architecture':<14} {'panel':<{width}} {'state':<10} key", row)


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The sweep's jobs (panel x architecture), those finished, and their cost from the finished jobs' wall times."""
    jobs = expand(sweep, overrides)
    width = _panel_width(sweep)
    columns = f"{'panel':<{width}} {'architectures':<24} {'jobs':>5} {'finished':>8}"

    def row(panel: str, mine: list[Job], done: int) -> str:
        return f"{panel:<{width}} {', '.join(job.arch for job in mine):<24} {len(mine):>5} {done:>8}"

    first = jobs[0].cfg
    schedule = first.encoders_training
    budget = (
        f"{sweep['budget']}: {schedule.batches} batches of {schedule.batch_size} per network, "
        f"d_z in {list(sweep['d_z'])}, {first.repetitions} repetitions"
    )
    return sweep_plan(sweep, jobs, "encoders", columns, lambda job: job.panel, row, budget, unit="job")


# -- report ------------------------------------------------------------------------------------------


Curves = dict[str, np.ndarray]  # "d_z": (D,), "r_m", "r_e": (repetitions, D)


def job_results(job: Job, records: dict[str, dict]) -> dict[tuple[int, int], dict] | None:
    """A finished job's results per (seed, d_z): from its run directory, else from the sweep's committed record;
    None where it has not finished."""
    path = job.run_dir / runs.FINISHED
    raw = json.loads(path.read_text())["results"] if path.exists() else records.get(job.key, {}).get("results")
    return None if raw is None else {tuple(int(v) for v in k.split(",")): r for k, r in raw.items()}


def record_of(job: Job) -> dict:
    """What a job's record keeps: its results, error maps (the two arms') to 4 significant digits."""
    results = json.loads((job.run_dir / runs.FINISHED).read_text())["results"]
    for result in results.values():
        if "error_map" in result:
            result["error_map"] = [[float(f"{v:.4g}") for v in row] for row in result["error_map"]]
    return {"results": results}


def collect(sweep: dict, jobs: list[Job]) -> dict[tuple[str, str], dict[tuple[int, int], dict]]:
    """(architecture, panel) -> the results of its finished job."""
    return {(job.arch, job.panel): results for job, results in finished_data(sweep, jobs, job_results)}


def curves_of(job: Job, results: dict[tuple[int, int], dict]) -> Curves:
    """A synthetic job's curves: r_m and r_e (repetitions, D) against its d_z, and its d_min."""
    d_zs = sorted({d for _, d in results})
    seeds = range(job.cfg.repetitions)
    curve = {name: np.array([[results[(s, d)][name] for d in d_zs] for s in seeds]) for name in ("r_m", "r_e")}
    return {"d_z": np.array(d_zs), **curve, "d_min": components(job.cfg)[0].d_min}


def figure(sweep: dict, curves: dict[tuple[str, str], Curves], path: Path) -> Path:
    """Figs. 3.4/3.5: r_m red, r_e blue against d_z, mean ± std over repetitions, the point (0, 1) prepended,
    and the d_min = d_m + n d_e line dotted; one row per architecture, one column per panel."""
    # matplotlib only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    archs, panels = sweep["architectures"], [p["label"] for p in sweep["panels"]]
    fig = Figure(figsize=(3.2 * len(panels), 2.6 * len(archs)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(archs), len(panels), squeeze=False, sharey=True)
    for row, arch in enumerate(archs):
        for col, panel in enumerate(panels):
            ax = axes[row, col]
            curve = curves.get((arch, panel))
            ax.set_title(f"{arch}: {panel}", fontsize=9)
            ax.grid(alpha=0.3)
            if curve is None:
                ax.text(0.5, 0.5, "not run", transform=ax.transAxes, ha="center")
                continue
            x = np.concatenate([[0], curve["d_z"]])
            for name, colour in (("r_m", "red"), ("r_e", "blue")):
                mean = np.concatenate([[1.0], curve[name].mean(axis=0)])
                std = np.concatenate([[0.0], curve[name].std(axis=0)])
                ax.plot(x, mean, color=colour, label=name)
                ax.fill_between(x, mean - std, mean + std, color=colour, alpha=0.25, linewidth=0)
            ax.axvline(curve["d_min"], color="grey", linestyle=":")
            ax.set_ylim(-0.05, 1.15)
        axes[row, 0].set_ylabel("readout MSE")
    for ax in axes[-1]:
        ax.set_xlabel("d_z")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(sweep.get("title", sweep["name"]), fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def _mean(curve: Curves, name: str) -> np.ndarray:
    return curve[name].mean(axis=0)


def shared_below_exclusive(finding: dict, curves: dict) -> tuple[str, str]:
    """Section 3.4.1, A and B: r_m < r_e at every d_z, the gap r_e - r_m largest below d_min. Contradicted where
    some d_z has r_m above r_e in every repetition, or the largest gap lies at or above d_min."""
    reasons, verdict = [], HOLDS
    for arch in finding["architectures"]:
        for (a, panel), curve in curves.items():
            if a != arch:
                continue
            gaps = curve["r_e"] - curve["r_m"]  # (repetitions, D), paired by seed
            mean_gap = gaps.mean(axis=0)
            below = curve["d_z"] < curve["d_min"]
            widest = curve["d_z"][int(np.argmax(mean_gap))]
            reversed_everywhere = [int(d) for d, g in zip(curve["d_z"], gaps.T) if (g < 0).all()]
            not_below = [int(d) for d, g in zip(curve["d_z"], mean_gap) if g <= 0]
            if reversed_everywhere or widest >= curve["d_min"]:
                verdict = CONTRADICTED
            elif not_below and verdict == HOLDS:
                verdict = INCONCLUSIVE
            reasons.append(
                f"{arch} {panel}: r_m < r_e at {int((mean_gap > 0).sum())}/{len(mean_gap)} d_z, widest gap "
                f"{mean_gap.max():.2f} at d_z={widest} (d_min={curve['d_min']})"
                + (
                    f", below d_min mean gap {mean_gap[below].mean():.2f} vs {mean_gap[~below].mean():.2f} above"
                    if below.any() and (~below).any()
                    else ""
                )
            )
    return verdict, "; ".join(reasons)


def exclusive_stays_high(finding: dict, curves: dict) -> tuple[str, str]:
    """Section 3.4.1, C: r_e stays high (>= `low`) at every d_z; the thesis measured about `about` at large d_z."""
    curve = curves.get((finding["architecture"], finding["panel"]))
    if curve is None:
        return NO_RUNS, "panel not run"
    r_e = _mean(curve, "r_e")
    lowest = float(r_e.min())
    verdict = HOLDS if lowest >= finding["low"] else CONTRADICTED if lowest < finding["low"] - 0.2 else INCONCLUSIVE
    return verdict, (
        f"{finding['architecture']} {finding['panel']}: min r_e over d_z {lowest:.2f} (threshold {finding['low']}), "
        f"r_e at d_z={int(curve['d_z'][-1])} {r_e[-1]:.2f} (thesis: about {finding['about']})"
    )


def faster_decay_with_n(finding: dict, curves: dict) -> tuple[str, str]:
    """Section 3.4.2: with more modalities r_m decays faster in A and B, not in C. Decay is measured as the mean
    r_m over the d_z below `d_z_below` (smaller is faster); A and B must fall by more than `margin` from the
    first to the last panel and never rise by more than `margin` between panels; C must stay within ±margin."""
    margin, reasons, verdict = finding["margin"], [], HOLDS
    for arch in [*finding["faster"], *finding["unchanged"]]:
        panels = [p for (a, p) in curves if a == arch]
        if len(panels) < 2:
            return NO_RUNS if not panels else INCONCLUSIVE, f"{arch}: fewer than 2 panels run"
        decay = [
            float(_mean(curves[(arch, p)], "r_m")[curves[(arch, p)]["d_z"] < finding["d_z_below"]].mean())
            for p in panels
        ]
        text = ", ".join(f"{p}: {d:.2f}" for p, d in zip(panels, decay))
        reasons.append(f"{arch} mean r_m for d_z < {finding['d_z_below']}: {text}")
        if arch in finding["faster"]:
            falls = decay[-1] < decay[0] - margin and all(b <= a + margin for a, b in zip(decay, decay[1:]))
            if not falls:
                verdict = CONTRADICTED if decay[-1] >= decay[0] else (INCONCLUSIVE if verdict == HOLDS else verdict)
        else:
            spread = max(decay) - min(decay)
            if spread > 2 * margin:
                verdict = CONTRADICTED
            elif spread > margin and verdict == HOLDS:
                verdict = INCONCLUSIVE
    return verdict, "; ".join(reasons)


def exclusive_level(finding: dict, curves: dict) -> tuple[str, str]:
    """Section 3.4.1, C: r_e converges around `about` at large d_z; holds within ±`tolerance` at the largest d_z."""
    curve = curves.get((finding["architecture"], finding["panel"]))
    if curve is None:
        return NO_RUNS, "panel not run"
    r_e, spread = _mean(curve, "r_e")[-1], curve["r_e"][:, -1].std()
    off = abs(r_e - finding["about"])
    verdict = (
        HOLDS
        if off <= finding["tolerance"]
        else CONTRADICTED
        if off > finding["tolerance"] + 2 * spread
        else INCONCLUSIVE
    )
    return verdict, (
        f"{finding['architecture']} {finding['panel']}: r_e at d_z={int(curve['d_z'][-1])} {r_e:.2f} ± {spread:.2f} "
        f"(thesis: about {finding['about']}, tolerance {finding['tolerance']})"
    )


FINDING_KINDS = {
    "shared_below_exclusive": shared_below_exclusive,
    "exclusive_stays_high": exclusive_stays_high,
    "exclusive_level": exclusive_level,
    "faster_decay_with_n": faster_decay_with_n,
}


def evaluate(finding: dict, curves: dict) -> dict:
    if finding["kind"] not in FINDING_KINDS:
        raise ConfigError(
            f"findings.{finding['id']}.kind: unknown {finding['kind']!r} (kinds: {', '.join(FINDING_KINDS)})"
        )
    if not curves:
        return {**finding, "verdict": NO_RUNS, "reason": "no finished run"}
    for curve in curves.values():
        if curve["r_m"].shape[0] < 2:
            return {**finding, "verdict": INCONCLUSIVE, "reason": "fewer than 2 repetitions: no spread"}
    verdict, reason = FINDING_KINDS[finding["kind"]](finding, curves)
    return {**finding, "verdict": verdict, "reason": reason}


def findings_of(sweep: dict) -> list[dict]:
    """The sweep's findings, or those of the sweep its `findings_of` names: the same claims and thresholds judged
    on other runs (a smoke or a thesis-budget version, the other option)."""
    if "findings_of" in sweep:
        return load_sweep(sweep["findings_of"]).get("findings", [])
    return sweep.get("findings", [])


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    """The figure, a table of r_m, r_e per d_z (mean ± std) and each finding's verdict beside the thesis's words."""
    jobs = expand(sweep, overrides)
    first = jobs[0].cfg
    if not sweep.get("records"):  # a sweep with committed records reports from them where no store is
        require_store(tracking_uri(first), sweep["file"])
    if sweep.get("records"):
        print(f"report: {write_records(jobs, sweep['records'][0], record_of)} job records in {sweep['records'][0]}")
    out_dir = Path(first.output_dir).resolve() / sweep["name"] / "_report"
    results = collect(sweep, jobs)
    if first.encoders_data.name == "two_arms":
        configs = {job.panel: job.cfg for job in jobs}
        files = two_arms_report.report(sweep, findings_of(sweep), results, configs, out_dir)
        _log_report(sweep, first, files, out_dir)
        return files
    by_cell = {(job.arch, job.panel): job for job in jobs}
    curves = {cell: curves_of(by_cell[cell], cell_results) for cell, cell_results in results.items()}
    files = {"figure": figure(sweep, curves, out_dir / f"{sweep.get('figure', sweep['name'])}.png")}
    schedule = first.encoders_training
    lines = [
        f"# {sweep.get('title', sweep['name'])}",
        "",
        f"Budget: {schedule.batches} batches of {schedule.batch_size} per network (thesis: 2500 of 128), "
        f"{first.repetitions} repetitions; d_z in {list(sweep['d_z'])}.",
        "",
        "| finding | thesis (Chapter 3) | verdict | evidence |",
        "|---|---|---|---|",
    ]
    findings = [evaluate(finding, curves) for finding in findings_of(sweep)]
    lines += [f"| {f['id']} | {f['claim']} | {f['verdict']} | {f['reason']} |" for f in findings]
    lines += ["", "| architecture | panel | d_z | r_m | r_e |", "|---|---|---|---|---|"]
    for (arch, panel), curve in curves.items():
        for i, d_z in enumerate(curve["d_z"]):
            lines.append(
                f"| {arch} | {panel} | {int(d_z)} | {curve['r_m'][:, i].mean():.3f} ± {curve['r_m'][:, i].std():.3f} "
                f"| {curve['r_e'][:, i].mean():.3f} ± {curve['r_e'][:, i].std():.3f} |"
            )
    files["findings.md"] = out_dir / "findings.md"
    files["findings.md"].write_text("\n".join(lines) + "\n")
    (out_dir / "findings.json").write_text(json.dumps(findings, indent=1, default=str))
    files["findings.json"] = out_dir / "findings.json"
    _log_report(sweep, first, files, out_dir)
    return files


def _log_report(sweep: dict, first: DictConfig, files: dict[str, Path], out_dir: Path) -> None:
    uri = tracking_uri(first)
    tracking.log_sweep_report(
        uri, sweep["name"], out_dir, files, {"sweep": sweep["name"], "kind": "sweep", "family": "encoders"}
    )
    print(files["findings.md"].read_text())


if __name__ == "__main__":
    runs.run_worker(run_job, *sys.argv[1:])
