"""How often the thesis's `default` TD3 saturates in the arm-and-buttons world, and whether it recovers; and the
20000-episode learning curves of the original code's world.

    .venv/bin/python bench/saturation_study.py [--study saturation] [--rows r1,r2] [--seeds 0-15]
        [--direction from_new|from_previous|both] [--dry-run]        # run what has not finished (resumable)
    .venv/bin/python bench/saturation_study.py --table-only          # bench/results/saturation_study/table.md
    .venv/bin/python bench/saturation_study.py --study curves [--rows default_ada] [--seeds 0-2] [--table-only]
                                                                     # bench/results/saturation_study/curves_20k.md

`saturation`: the thesis preset, `agent=td3 target=ada_step`, p_explore 0.1, to 2000 episodes, evaluated every
80 episodes. 16 seeds for the new default (the original code's world and learner) and for
`experiment=previous_defaults`; 8 seeds for each world/learner difference switched alone (DIFFERENCES, the actor's
first round first): `without:<key>` is the new default with that one key at its previous value, `only:<key>` the
previous defaults with that one key at the original's value (`--direction`); 8 seeds with p_explore 1.0.
Per seed: whether the greedy policy is saturated (more than half its action components saturated, by
eval/dead_tanh_fraction, else eval/saturated_actions; the table says which) at 160, 400 and 800 episodes, and
still at 2000; the episode since which it has been saturated; its mean evaluation success. Per configuration:
the runs that never leave saturation (saturated at every evaluation from their first saturated one to 2000),
the number to compare with the thesis's failed runs, which "never experience any reward" (section 6.6), and the
runs that fail by the thesis's definition (mean success <= 10%).

`curves`: `default` ada-step, AS n = 5 ada-step and `default` 1-step in the new default world, 3 seeds each, to
20000 episodes (budget=local's evaluations); bench/curves_20k_original.sh runs them in two queues. Per
configuration: mean evaluation success per 4000-episode block and the fraction of runs whose mean success so far
is above 10%, beside the thesis's numbers for those agents.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import yaml  # noqa: E402
from study import (  # noqa: E402
    ROOT,
    SATURATED,
    Row,
    fraction,
    planned,
    resolved,
    run_record,
    run_rows,
    saturated_since,
    saturation_metric,
    seeds_from,
    value_at,
)

RESULTS = ROOT / "bench" / "results" / "saturation_study"
FAILED = 0.10  # section 6.6: a run failed if its mean success did not exceed 10%

SATURATION = {
    "experiment": "saturation-study",
    "episodes": 2000,
    "common": [
        "agent=td3",
        "target=ada_step",
        "env=arm_buttons",
        "env.num_threads=1",
        "budget=local",
        "budget.eval_every_rounds=2",
        "threads=1",
        "progress=false",
    ],
    "checkpoints": (160, 400, 800, 2000),
    "records": "runs",  # each run's evaluations, committed (study.run_record)
}
CURVES = {
    "experiment": "curves-20k-original",
    "episodes": 20000,
    "common": ["env=arm_buttons", "env.num_threads=1", "budget=local", "threads=1", "progress=false"],
    "block": 4000,
    "records": "curve_runs",
}

# (key, original code's value, previous platform value); the facts file's "Details read from the original code".
# The actor's first round first: the one expected to matter most. A key whose value the new default does not
# change (the world keeps gravity compensation on) gets no row (`differs`).
DIFFERENCES = [
    ("agent.actor_first_round", "1", "0"),
    ("env.buttons", "sensor", "mechanical"),
    ("env.base_z", "-0.079", "0.0"),
    ("env.home", "[0,0,0,0,0,0,0]", "[0,-20,0,110,0,90,0]"),
    ("env.velocity_limit", "[110,110,128,128,204,184,184]", "[85,85,100,75,130,135,135]"),
    ("env.torque_limit", "[176,176,100,100,100,38,38]", "[320,320,176,176,110,40,40]"),
    ("env.gravity_compensation", "false", "true"),
    ("env.state_scales", "original", "limits"),
    ("agent.actor_loss_reduction", "sum", "mean"),
    ("agent.optimizer", "keras_adam", "torch_adam"),
    ("agent.clip_smoothed_action", "false", "true"),
    ("exploration.noise_norm", "after_clip", "before_clip"),
]

# The thesis's numbers for the curve configurations: Table 6.1 (mean success over 100000 episodes, 10 runs,
# ../shared/reference/table_6_1.csv) and section 6.6's failure share of `default`. Figs. 6.6 and 6.8 are plots
# whose per-block values the text does not give.
THESIS_CURVES = {
    "default_ada": "Table 6.1: 48.49% (mean over 100k episodes); 45-50% of default runs failed (section 6.6)",
    "as5_ada": "Table 6.1: 83.01%",
    "default_1step": "Table 6.1: 38.92%; 45-50% of default runs failed (section 6.6)",
}


def differs(base: list[str], key: str, value: str) -> bool:
    """Whether setting `key=value` changes the config composed from `base` (the new default keeps some previous
    values, e.g. gravity compensation; such a row would only repeat its base). True where it cannot be composed."""
    try:
        config = resolved([*SATURATION["common"], *base])
    except Exception:
        return True
    for part in key.split("."):
        config = config.get(part) if isinstance(config, dict) else None
    return config != yaml.safe_load(value)


def saturation_rows(direction: str) -> list[Row]:
    rows = [
        Row("new_default", "new default (original code's world and learner)", [], seeds=16),
        Row(
            "previous_defaults",
            "previous world and agent (experiment=previous_defaults)",
            ["experiment=previous_defaults"],
            seeds=16,
        ),
    ]
    if direction in ("from_new", "both"):
        rows += [
            Row(f"without:{key}", f"new default, {key}={previous}", [f"{key}={previous}"])
            for key, _, previous in DIFFERENCES
            if differs([], key, previous)
        ]
    if direction in ("from_previous", "both"):
        rows += [
            Row(
                f"only:{key}",
                f"previous defaults, {key}={original}",
                ["experiment=previous_defaults", f"{key}={original}"],
            )
            for key, original, _ in DIFFERENCES
            if differs(["experiment=previous_defaults"], key, original)
        ]
    rows.append(Row("p_explore_1", "new default, p_explore 1.0", ["exploration.p_explore=1.0"]))
    # bf16 (`precision`, its own run keys) beside the new default's seeds 0-3: does it learn as fp32 does here?
    rows.append(Row("bf16", "new default, precision=bf16", ["precision=bf16"], seeds=4))
    # Table 6.1's "low LR" default (policy LR 1e-4), the thesis's remedy for saturation (section 6.6)
    rows.append(Row("low_lr", "new default, network=low_lr (policy LR 1e-4)", ["network=low_lr"], seeds=4))
    return rows


def curve_rows() -> list[Row]:
    return [
        Row("default_ada", "default, ada-step", ["agent=td3", "target=ada_step"], seeds=3),
        Row("as5_ada", "AS n = 5, ada-step", ["agent=as", "target=ada_step"], seeds=3),
        Row("default_1step", "default, 1-step", ["agent=td3", "target=one_step"], seeds=3),
    ]


def common_overrides(study: dict, episodes: int) -> list[str]:
    return [*study["common"], f"budget.episodes={episodes}", f"tracking.experiment={study['experiment']}"]


SWEEPS = {
    "saturation": ROOT / "sweeps" / "saturation_study.yaml",
    "curves": ROOT / "sweeps" / "curves_20k_original.yaml",
}
SWEEP_USE = {
    "saturation": (
        "# How often the thesis's default TD3 saturates, and whether it recovers: bench/saturation_study.py's\n"
        "# runs as a sweep, for a cluster (written by `bench/saturation_study.py --write-sweep`: edit the bench).\n"
        "#   python -m platform sweep=saturation_study launcher=slurm seeds_per_process=8\n"
        "#   .venv/bin/python bench/saturation_study.py --direction both --table-only   # the saturation table\n"
    ),
    "curves": (
        "# Learning curves to 20000 episodes in the original code's world: `bench/saturation_study.py --study\n"
        "# curves` as a sweep, for a cluster whose run directories outlive a job (written by\n"
        "# `bench/saturation_study.py --write-sweep`: edit the bench). Each run is hours on one core; a requeued\n"
        "# job resumes it (resume=auto).\n"
        "#   python -m platform sweep=curves_20k_original launcher=slurm\n"
        "#   .venv/bin/python bench/saturation_study.py --study curves --table-only   # the curves table\n"
    ),
}


def sweep_file(study: str) -> str:
    """A study as a sweep (`python -m platform sweep=<name> launcher=slurm ...`): the same runs, so the same run
    keys and directories, which `--table-only` then reads. Each row is a cell at its p_explore; the study's
    common overrides are every row's base."""
    config, rows = (SATURATION, saturation_rows("both")) if study == "saturation" else (CURVES, curve_rows())
    common = [o for o in config["common"] if not o.startswith("budget=")]
    sweep_rows = []
    for row in rows:
        p_explore = [o for o in row.overrides if o.startswith("exploration.p_explore=")]
        base = [o for o in row.overrides if o not in p_explore]
        sweep_rows.append(
            {
                "label": row.label,
                "base": [*common, f"budget.episodes={config['episodes']}", *base],
                "param": "exploration.p_explore",
                "values": [float(p_explore[0].split("=")[1]) if p_explore else 0.1],
                "seeds": row.seeds,
            }
        )
    seeds = max(row.seeds for row in rows)
    body = {"name": config["experiment"], "kind": "grid", "budget": "local", "seeds": seeds, "metric": "eval/success"}
    return SWEEP_USE[study] + yaml.safe_dump({**body, "rows": sweep_rows}, sort_keys=False, width=200)


def seed_runs(
    row: Row, seeds: list[int], common: list[str], records: Path
) -> list[tuple[int, list[dict] | None, bool]]:
    """(seed, evaluations or None if it cannot be composed here, finished) for each of the row's seeds, from its
    run directory or its record."""
    out = []
    for seed in [s for s in seeds if s < row.seeds]:
        try:
            key, run_dir = planned([*common, *row.overrides, f"seed={seed}"])
        except Exception:
            return [(seed, None, False) for seed in seeds if seed < row.seeds]
        out.append((seed, *run_record(records, key, run_dir)))
    return out


def saturation_table(rows: list[Row], seeds: list[int], episodes: int, records: Path) -> str:
    common = common_overrides(SATURATION, episodes)
    checkpoints = [c for c in SATURATION["checkpoints"] if c < episodes] + [episodes]
    head = " | ".join(f"sat. @{c}" for c in checkpoints)
    summary = [
        f"| configuration | seeds | {head} | never leave saturation | failed (mean success <= 10%) | metric |",
        "|---|---|" + "---|" * len(checkpoints) + "---|---|---|",
    ]
    per_seed = [
        f"| configuration | seed | {head} | saturated since | mean success | run key state |",
        "|---|---|" + "---|" * len(checkpoints) + "---|---|---|",
    ]
    for row in rows:
        runs = seed_runs(row, seeds, common, records)
        if runs and runs[0][1] is None:
            summary.append(
                f"| {row.label} | 0 | " + " | " * len(checkpoints) + " | | not composable in this checkout |"
            )
            continue
        done = [(seed, evals) for seed, evals, finished in runs if finished]
        names = {saturation_metric(evals) for _, evals in done}
        name = "dead_tanh_fraction" if names == {"dead_tanh_fraction"} else "saturated_actions"
        cells, never, failed = {c: [] for c in checkpoints}, [], []
        for seed, evals, finished in runs:
            flags = [
                None if value_at(evals, c, name) is None else value_at(evals, c, name) > SATURATED for c in checkpoints
            ]
            since = saturated_since(evals, name) if evals and name in evals[0] else None
            first = next((e["episodes"] for e in evals if e.get(name, 0) > SATURATED), None)
            success = [e["success"] for e in evals if "success" in e]
            mean_success = sum(success) / len(success) if success else None
            if finished:
                for c, flag in zip(checkpoints, flags):
                    cells[c].append(flag)
                never.append(since is not None and since == first)
                failed.append(mean_success is not None and mean_success <= FAILED)
            state = "finished" if finished else f"{evals[-1]['episodes'] if evals else 0} episodes so far"
            marks = " | ".join("-" if f is None else ("yes" if f else "no") for f in flags)
            per_seed.append(
                f"| {row.id} | {seed} | {marks} | {since if since is not None else '-'} | "
                f"{'-' if mean_success is None else f'{100 * mean_success:.1f}%'} | "
                f"{state} |"
            )
        count = f"{len(done)} of {row.seeds}" if len(done) < row.seeds else str(len(done))
        summary.append(
            f"| {row.label} | {count} | "
            + " | ".join(fraction(cells[c]) for c in checkpoints)
            + f" | {fraction(never)} | {fraction(failed)} | {name if done else '-'} |"
        )
    return "\n".join(
        [
            "# Saturation and recovery over seeds (thesis preset, default, ada-step, arm_buttons)",
            "",
            "Built by `.venv/bin/python bench/saturation_study.py --table-only` on "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} "
            f"from the finished runs (their run directories, else their records in `{records.name}/`); "
            f"run overrides `{' '.join(common)}`.",
            f"Saturated: more than {SATURATED:.0%} of the greedy action components saturated at that evaluation "
            "(metric column: dead_tanh_fraction = float32 tanh exactly +-1, saturated_actions = |a| >= 0.99). "
            "Never leave saturation: saturated at "
            f"every evaluation from its first saturated one to {episodes} episodes. "
            "Failed: mean evaluation success <= 10% (section 6.6).",
            "",
            *summary,
            "",
            "## Per seed (finished and unfinished runs)",
            "",
            *per_seed,
            "",
        ]
    )


def curves_table(rows: list[Row], seeds: list[int], episodes: int, records: Path) -> str:
    common = common_overrides(CURVES, episodes)
    block = CURVES["block"]
    edges = list(range(0, episodes, block))
    head = " | ".join(f"{a}-{a + block}" for a in edges)
    lines = [
        "# Learning curves to 20000 episodes, the original code's world (thesis preset, arm_buttons)",
        "",
        "Built by `bench/curves_20k_original.sh --table-only` on "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
        f"run overrides `{' '.join(common)}`, MLflow experiment `{CURVES['experiment']}`.",
        "Block columns: mean evaluation success (%) over the evaluations in that block, mean over the seeds that "
        "reached it (seeds in brackets). Above 10%: runs whose mean success so far exceeds 10% "
        "(section 6.6's failure threshold).",
        "",
        f"| configuration | seeds (episodes reached) | {head} | above 10% | the thesis |",
        "|---|---|" + "---|" * len(edges) + "---|---|",
    ]
    for row in rows:
        runs = seed_runs(row, seeds, common, records)
        if runs and runs[0][1] is None:
            lines.append(
                f"| {row.label} | not composable in this checkout | "
                + " | " * len(edges)
                + f" | {THESIS_CURVES[row.id]} |"
            )
            continue
        cells = []
        for a in edges:
            means = []
            for _, evals, _ in runs:
                inside = [e["success"] for e in evals if a < e["episodes"] <= a + block and "success" in e]
                if inside and evals[-1]["episodes"] >= a + block:
                    means.append(sum(inside) / len(inside))
            cells.append(f"{100 * sum(means) / len(means):.1f} ({len(means)})" if means else "-")
        above = []
        for _, evals, _ in runs:
            success = [e["success"] for e in evals if "success" in e and e["episodes"] > 0]
            above.append(sum(success) / len(success) > FAILED if success else None)
        reached = ", ".join(str(evals[-1]["episodes"] if evals else 0) for _, evals, _ in runs)
        lines.append(
            f"| {row.label} | {len(runs)} ({reached}) | "
            + " | ".join(cells)
            + f" | {fraction(above)} | {THESIS_CURVES[row.id]} |"
        )
    lines += [
        "",
        "The thesis has AS n = 5 well above `default` (Table 6.1: 83.01% vs 48.49%, ada-step, p_explore 0.1); "
        "compare the rows above, with the number of seeds in brackets.",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--study", choices=["saturation", "curves"], default="saturation")
    parser.add_argument(
        "--rows", type=lambda s: s.split(","), help="row ids, e.g. new_default,without:agent.actor_first_round"
    )
    parser.add_argument("--seeds", type=seeds_from, help="default: every row's seeds (16, 8 or 3)")
    parser.add_argument("--direction", choices=["from_new", "from_previous", "both"], default="from_new")
    parser.add_argument("--episodes", type=int, help="training episodes (fewer: a smoke check of the script)")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--dry-run", action="store_true")
    parser.add_argument("--table-only", action="store_true")
    parser.add_argument("--write-sweep", action="store_true", help="write both studies' sweeps/*.yaml and stop")
    args = parser.parse_args()
    if args.write_sweep:
        for name, path in SWEEPS.items():
            path.write_text(sweep_file(name))
            print(f"wrote {path}")
        return
    os.chdir(ROOT)
    study = SATURATION if args.study == "saturation" else CURVES
    episodes = args.episodes or study["episodes"]
    rows = saturation_rows(args.direction) if args.study == "saturation" else curve_rows()
    if args.rows:
        rows = [r for r in rows if r.id in args.rows]
    seeds = args.seeds if args.seeds is not None else list(range(max(r.seeds for r in rows)))
    if not args.table_only:
        run_rows(
            rows,
            seeds,
            common_overrides(study, episodes),
            ROOT / "bench" / "logs" / f"{study['experiment']}.log",
            args.out / study["records"],
            dry_run=args.dry_run,
        )
    args.out.mkdir(parents=True, exist_ok=True)
    if args.study == "saturation":
        text = saturation_table(rows, seeds, episodes, args.out / study["records"])
        (args.out / "table.md").write_text(text)
    else:
        text = curves_table(rows, seeds, episodes, args.out / study["records"])
        (args.out / "curves_20k.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
