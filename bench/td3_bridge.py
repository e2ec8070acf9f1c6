"""The bridge from `preset=reference` (TD3 as Fujimoto et al. 2018 and SB3 ship it) to the thesis's TD3, one
difference at a time: which of the thesis's choices make TD3's policy saturate, and how often.

    .venv/bin/python bench/td3_bridge.py [--world cartpole|arm|both] [--rows r1,r2] [--seeds 0-7]
        [--mode alone|cumulative|both] [--dry-run]      # run what has not finished (resumable)
    .venv/bin/python bench/td3_bridge.py --table-only     # bench/results/td3_bridge/{table.md,bridge.png}
    python -m platform sweep=td3_bridge launcher=slurm    # the platform's runs on a cluster (--write-sweep)

Each difference (ROWS) is switched alone on top of `preset=reference`, and cumulatively (every row up to it),
8 seeds each, to 400 episodes, evaluated after every round of 40 episodes. Worlds: dm_control cartpole-balance
(action repeat 4) and the arm-and-buttons world with `agent=td3 target=one_step` (section 6.4.1, 1-step TD).
The cumulative chain ends at the thesis preset itself (the table says whether its resolved config equals
`preset=thesis`'s); policy LR 1e-4 (Table 6.1's remedy) is a separate row, alone and on top of the chain.

Per row: the fraction of seeds whose policy is saturated (more than half the greedy actions' components
saturated) at 40, 160 and 400 episodes, measured by eval/dead_tanh_fraction (float32 tanh exactly +-1), or by
eval/saturated_actions (|a| >= 0.99) for runs without it (the table says which), and the final return (cartpole)
or return and success (arm: success counts episodes that start at the goal). "SB3 itself on that schedule" is
SB3's TD3 (bench/peer_td3.py's settings) with train_freq = 40 episodes, the platform's round's updates
(`UpdateSchedule.updates_due` on the items after the warm-up), and the
reference's warm-up (agent.random_warmup_steps control steps of 40 worlds, as SB3's learning_starts), on the
platform's world through bench/peer_td3.PlatformWorld, evaluated on 40 episodes after every round as the platform
is; its per-seed curves go to bench/results/td3_bridge/sb3/<world>/.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study import (  # noqa: E402
    ROOT,
    SATURATED,
    Row,
    fraction,
    planned,
    resolved,
    run_record,
    run_rows,
    saturation_metric,
    seeds_from,
    value_at,
)

RESULTS = ROOT / "bench" / "results" / "td3_bridge"
EPISODES = 400
CHECKPOINTS = (40, 160, 400)  # episodes at which saturation is counted
ROUND_EPISODES = 40  # the platform's worlds per round (env.num_envs), and SB3's rollout on the round schedule
EXPERIMENT = "td3-bridge"

WORLDS = {
    "cartpole": {
        "overrides": ["env=dmc", "env.task=cartpole-balance", "env.action_repeat=4", "target=one_step"],
        "scores": ("return",),
        "episode_steps": 250,
    },
    "arm": {
        "overrides": ["env=arm_buttons", "agent=td3", "target=one_step", "env.num_threads=1"],
        "scores": ("return", "success"),
        "episode_steps": 150,
    },
}
COMMON = [
    "preset=reference",
    f"budget.episodes={EPISODES}",
    "budget.eval_every_rounds=1",
    "threads=1",
    "progress=false",
    f"tracking.experiment={EXPERIMENT}",
]

# The thesis's value of each difference (conf/preset/thesis.yaml, the facts file), in the order.
# "network=mlp" keeps the reference's init unless the glorot row is on too (compose() pins it).
ROWS = [
    Row("rounds", "the round schedule (40 episodes, then all updates)", ["agent.schedule=rounds"]),
    Row(
        "sb3_rounds",
        "SB3 itself on that schedule",
        [],
        note="SB3 2.9.2 TD3, train_freq 40 episodes, the platform's update count",
    ),
    Row("truncated_noise", "truncated exploration noise", ["exploration.noise=truncated_normal"]),
    Row("no_warmup", "no random warm-up", ["agent.random_warmup_steps=0"]),
    Row("actor_round1", "actor from round 1 (not round 0)", ["agent.actor_first_round=1"]),
    Row("glorot", "glorot-uniform init", ["network.init=glorot_uniform"]),
    Row("thesis_networks", "bottleneck policy, 4x500 critics (network=mlp)", ["network=mlp"]),
    Row("huber", "Huber critic loss", ["agent.critic_loss=huber"]),
    Row(
        "gamma_tau_smoothing",
        "thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)",
        [
            "agent.gamma=0.965",
            "agent.tau=0.01",
            "agent.target_smoothing_std=0.01",
            "agent.target_smoothing_noise=truncated_normal",
        ],
    ),
    Row("actor_mean_critics", "actor loss on the mean of both critics", ["agent.actor_critics=mean"]),
    Row("target_every_step", "target updates after every critic step", ["agent.target_update=every_step"]),
    Row("policy_lr_1e-4", "policy LR 1e-4 (vs 1e-3)", ["network.policy_lr=0.0001"]),
    Row(
        "rest",
        "the rest of the thesis preset",
        [
            "buffer=cycling",
            "target.timing=insertion",
            "target.flag=current",
            "target.alpha=soft",
            "exploration.p_explore=0.1",
            "exploration.action_std=0.5",
            "agent.actor_schedule=every_other_round",
            "agent.actor_loss_reduction=sum",
            "agent.optimizer=keras_adam",
            "agent.clip_smoothed_action=false",
        ],
        note="cycling buffer, targets at insertion, p_explore 0.1, std 0.5, actor every other round, "
        "summed actor loss, Keras Adam, unclipped smoothed action",
    ),
]
NOT_IN_CHAIN = ("sb3_rounds", "policy_lr_1e-4")  # SB3 is not a platform option; the thesis preset keeps LR 1e-3


def compose(row_ids: list[str]) -> list[str]:
    """The overrides of the reference with these rows switched to the thesis's values."""
    overrides = [o for row in ROWS if row.id in row_ids for o in row.overrides]
    if "thesis_networks" in row_ids and "glorot" not in row_ids:
        overrides.append("network.init=torch_default")  # network=mlp's own default is glorot_uniform
    return overrides


def configurations(mode: str, selected: list[str] | None) -> list[Row]:
    """Rows alone (`alone:<id>`) and the cumulative chain (`cumulative:<id>`: every chain row up to <id>)."""
    rows = [Row("reference", "preset=reference", [])]
    chain = [row.id for row in ROWS if row.id not in NOT_IN_CHAIN]
    if mode in ("alone", "both"):
        rows += [Row(f"alone:{r.id}", f"+ {r.label}", compose([r.id]), note=r.note) for r in ROWS]
    if mode in ("cumulative", "both"):
        rows += [
            Row(
                f"cumulative:{rid}",
                f"+ ... + {next(r.label for r in ROWS if r.id == rid)}",
                compose(chain[: i + 1]),
                note=next(r.note for r in ROWS if r.id == rid),
            )
            for i, rid in enumerate(chain)
        ]
        rows.append(
            Row("cumulative:policy_lr_1e-4", "the whole chain + policy LR 1e-4", compose(chain + ["policy_lr_1e-4"]))
        )
    if selected:
        rows = [r for r in rows if r.id in selected or r.id.split(":")[-1] in selected]
    return rows


def world_overrides(world: str) -> list[str]:
    return [*COMMON, *WORLDS[world]["overrides"]]


SWEEP = ROOT / "sweeps" / "td3_bridge.yaml"


def sweep_file(worlds: list[str], seeds: int) -> str:
    """The bridge's platform runs as a sweep (every row but SB3's, in both worlds): the same run keys and run
    directories, which `--table-only` reads. A sweep row varies one parameter; here it is the budget, at the
    bridge's one value."""
    rows = []
    for world in worlds:
        base = [o for o in world_overrides(world) if not o.startswith(("budget.episodes=", "tracking.experiment="))]
        for row in configurations("both", None):
            if row.id != "alone:sb3_rounds":
                rows.append(
                    {
                        "label": f"{world}: {row.label}",
                        "base": [*base, *row.overrides],
                        "param": "budget.episodes",
                        "values": [EPISODES],
                    }
                )
    body = {"name": EXPERIMENT, "kind": "grid", "budget": "local", "seeds": seeds, "metric": "eval/success"}
    header = (
        "# The bridge from preset=reference to the thesis's TD3: bench/td3_bridge.py's platform runs as a sweep,\n"
        "# for a cluster (written by `bench/td3_bridge.py --write-sweep`: edit the bench). SB3's row is not a\n"
        "# platform run: `bench/td3_bridge.py --rows sb3_rounds` runs it.\n"
        "#   python -m platform sweep=td3_bridge launcher=slurm seeds_per_process=8\n"
        "#   .venv/bin/python bench/td3_bridge.py --table-only   # the bridge table\n"
    )
    return header + yaml.safe_dump({**body, "rows": rows}, sort_keys=False, width=200)


# ------------------------------------------------------------------------------------- SB3 on the rounds
def sb3_rounds(world: str, seeds: list[int]) -> None:
    """SB3's TD3 with the platform's round schedule: 40 episodes with a frozen policy, then the round's updates."""
    from platform.build import build_env

    from omegaconf import OmegaConf
    from peer_td3 import PlatformWorld, run_sb3

    from components.agents.config import UpdateSchedule

    cfg = OmegaConf.create(resolved([*world_overrides(world), "env.num_envs=1"]))
    schedule = UpdateSchedule(**{field.name: cfg.agent[field.name] for field in dataclasses.fields(UpdateSchedule)})
    # the reference's warm-up counts control steps of the 40-world batch; SB3 counts env steps
    learning_starts = cfg.agent.random_warmup_steps * ROUND_EPISODES

    def updates_due(env_steps: int, updates_done: int) -> int:
        """The platform's count on the items after the warm-up (`RoundUpdates.update`), so SB3 makes the updates
        the platform's round schedule makes, round by round."""
        return schedule.updates_due(max(0, env_steps - learning_starts), updates_done)

    import torch

    torch.set_num_threads(1)
    for seed in seeds:
        path = RESULTS / "sb3" / world / f"seed{seed}.json"
        if path.exists() and json.loads(path.read_text()).get("finished"):
            print(f"sb3_rounds {world} seed {seed}: finished", flush=True)
            continue
        result = run_sb3(
            PlatformWorld(build_env(cfg, seed=seed)),
            PlatformWorld(build_env(cfg, seed=seed + 10_000)),
            seed,
            EPISODES,
            ROUND_EPISODES,
            path,
            eval_episodes=ROUND_EPISODES,
            model_overrides={
                "train_freq": (ROUND_EPISODES, "episode"),
                "gradient_steps": 0,
                "learning_starts": learning_starts,
            },
            record={"world": world, "critic_uses_per_item": schedule.critic_uses_per_item},
            updates_due=updates_due,
        )
        print(f"sb3_rounds {world} seed {seed}: {result['updates']} updates, {result['wall_s']:.0f} s", flush=True)


# ------------------------------------------------------------------------------------------------ table
def formatted(score: str, mean: float) -> str:
    if score == "success":
        return f"{100 * mean:.1f}%"
    return f"{mean:.1f}" if abs(mean) >= 10 else f"{mean:.2f}"


def summarize(evals_per_seed: list[list[dict]], scores: tuple[str, ...]) -> dict:
    """A row's cells: per checkpoint the seeds saturated ("k/n" and as a share), the seeds' mean final score(s)."""
    names = {saturation_metric(e) for e in evals_per_seed if e}
    name = "dead_tanh_fraction" if names == {"dead_tanh_fraction"} else "saturated_actions"
    cells, shares = {}, {}
    for episodes in CHECKPOINTS:
        flags = [None if v is None else v > SATURATED for v in (value_at(e, episodes, name) for e in evals_per_seed)]
        known = [f for f in flags if f is not None]
        cells[episodes], shares[episodes] = fraction(flags), (sum(known) / len(known) if known else None)
    means = {}
    for score in scores:
        finals = [f for f in (value_at(e, EPISODES, score) for e in evals_per_seed) if f is not None]
        if finals:
            means[score] = sum(finals) / len(finals)
    final = " / ".join(formatted(score, mean) for score, mean in means.items()) or "-"
    seeds = sum(value_at(e, EPISODES, scores[0]) is not None for e in evals_per_seed)
    return {
        "metric": name if names else "-",
        "saturated": cells,
        "saturated_share": shares,
        "final": final,
        "final_means": means,
        "seeds": seeds,
    }


def sb3_evaluations(world: str) -> list[list[dict]]:
    folder = RESULTS / "sb3" / world
    runs = [json.loads(p.read_text()) for p in sorted(folder.glob("seed*.json"))] if folder.exists() else []
    return [r["curve"] for r in runs if r.get("finished")]


def chain_equals_thesis(world: str) -> str:
    """Whether the whole cumulative chain resolves to the thesis preset's config (keys that differ, if any)."""
    chain = [row.id for row in ROWS if row.id not in NOT_IN_CHAIN]
    try:
        mine = resolved([*world_overrides(world), *compose(chain)])
        thesis = resolved([*world_overrides(world), "preset=thesis"])
    except Exception as error:  # the options are not all in this checkout yet
        return f"not checked ({type(error).__name__}: {str(error).splitlines()[0]})"
    mine.pop("preset", None), thesis.pop("preset", None)

    def flat(d, prefix=""):
        out = {}
        for k, v in d.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
        return out

    a, b = flat(mine), flat(thesis)
    differ = {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)}
    return (
        "yes"
        if not differ
        else "no: " + ", ".join(f"{k} chain={v[0]!r} thesis={v[1]!r}" for k, v in sorted(differ.items()))
    )


def collect(worlds: list[str], seeds: list[int]) -> dict[str, list[tuple[Row, dict | None, str]]]:
    """Per world, every row with its summary over the finished seeds (None and a note if it does not compose)."""
    collected = {}
    for world in worlds:
        collected[world] = []
        for row in configurations("both", None):
            note = row.note
            if row.id == "alone:sb3_rounds":
                evals = sb3_evaluations(world)
            else:
                evals = []
                for seed in seeds:
                    try:
                        key, run_dir = planned([*world_overrides(world), *row.overrides, f"seed={seed}"])
                    except Exception as error:
                        evals, note = None, f"not composable here: {str(error).splitlines()[0][:80]}"
                        break
                    seed_evals, finished = run_record(RESULTS / "runs", key, run_dir)
                    if finished:
                        evals.append(seed_evals)
            summary = None if evals is None else summarize(evals, WORLDS[world]["scores"])
            collected[world].append((row, summary, note))
    return collected


def table(collected: dict, seeds: list[int]) -> str:
    lines = [
        "# The bridge from preset=reference to the thesis's TD3",
        "",
        "Built by `.venv/bin/python bench/td3_bridge.py --table-only` on "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} "
        "from the finished runs (run dirs `runs/td3-bridge/<run key>/`, else their records in `runs/` here).",
        f"Every run: `{' '.join(COMMON)}`, then its world's and its row's overrides.",
        f"Saturated: more than {SATURATED:.0%} of the greedy policy's action components saturated at that evaluation, "
        "measured by the metric column (dead_tanh_fraction: float32 tanh exactly +-1; saturated_actions: |a| >= 0.99).",
        f"Final: eval return (cartpole), eval return / eval success (arm) at {EPISODES} episodes, mean over the seeds.",
        "Arm success counts an episode whose start already matches the goal (the random buttons equal the random "
        "goal in about 1 of 16 starts), so at this budget it sits near that chance level; the arm return (Hamming "
        "distance removed, less the effort cost; about -5.3 when every joint is saturated) separates the rows.",
        f"Plot: `{PLOT}` (the same cells).",
        "",
    ]
    for world, rows in collected.items():
        lines += [
            f"## {world}: `{' '.join(WORLDS[world]['overrides'])}`",
            "",
            f"Chain ends at `preset=thesis`: {chain_equals_thesis(world)}",
            "",
            "| configuration | seeds | sat. @40 | sat. @160 | sat. @400 | final | metric | note |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for row, s, note in rows:
            if s is None:
                lines.append(f"| {row.label} | 0 | | | | | | {note} |")
                continue
            short = f"{s['seeds']} of {len(seeds)}" if s["seeds"] < len(seeds) else str(s["seeds"])
            lines.append(
                f"| {row.label} | {short} | {s['saturated'][40]} | {s['saturated'][160]} | {s['saturated'][400]} | "
                f"{s['final']} | {s['metric']} | {note} |"
            )
        lines.append("")
    return "\n".join(lines)


PLOT = "bridge.png"


def plot(collected: dict, path: Path) -> None:
    """Per world: the share of seeds saturated at 160 episodes (bars), at 40 and 400 (markers), and the final
    return, for each difference alone on the reference and at its place in the cumulative chain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # policy LR 1e-4 last: its cumulative row is the whole chain + it
    ordered = [*[r for r in ROWS if r.id != "policy_lr_1e-4"], *[r for r in ROWS if r.id == "policy_lr_1e-4"]]
    differences = ["reference", *[r.id for r in ordered]]
    labels = ["preset=reference", *[r.label for r in ordered]]
    y = list(range(len(differences)))
    fig, axes = plt.subplots(len(collected), 2, figsize=(14, 4.2 * len(collected)), squeeze=False)
    for (world, rows), (left, right) in zip(collected.items(), axes):
        by_id = {row.id: s for row, s, _ in rows}
        for offset, mode, colour in ((-0.2, "alone", "tab:blue"), (0.2, "cumulative", "tab:orange")):
            summaries = [by_id.get(d if d == "reference" else f"{mode}:{d}") for d in differences]
            ys = [i + offset for i, s in enumerate(summaries) if s and s["seeds"]]
            kept = [s for s in summaries if s and s["seeds"]]
            label = "alone on the reference" if mode == "alone" else "cumulative (table.md's '+ ... +' rows)"
            label += ": saturated at 160 episodes"
            left.barh(ys, [s["saturated_share"][160] for s in kept], height=0.4, color=colour, label=label)
            crosses = left.plot([s["saturated_share"][40] for s in kept], ys, "rx", markersize=5)
            dots = left.plot([s["saturated_share"][400] for s in kept], ys, "k.", markersize=5)
            right.barh(ys, [s["final_means"]["return"] for s in kept], height=0.4, color=colour)
        left.set(xlim=(-0.02, 1.05), title=f"{world}: share of seeds saturated")
        right.set(title=f"{world}: eval return at {EPISODES} episodes (mean over the seeds)")
        for ax in (left, right):
            ax.set_yticks(y, labels if ax is left else [""] * len(y), fontsize=8)
            ax.invert_yaxis()
            ax.grid(axis="x", alpha=0.3)
    handles, names = axes[0][0].get_legend_handles_labels()
    markers = [crosses[0], dots[0]], ["at 40", "at 400"]
    fig.legend([*handles, *markers[0]], [*names, *markers[1]], loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    global EPISODES, RESULTS
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--world", choices=[*WORLDS, "both"], default="both")
    parser.add_argument("--rows", type=lambda s: s.split(","), help="row ids (e.g. rounds,glorot or alone:glorot)")
    parser.add_argument("--seeds", default="0-7", type=seeds_from)
    parser.add_argument("--mode", choices=["alone", "cumulative", "both"], default="both")
    parser.add_argument(
        "--episodes", type=int, default=EPISODES, help="training episodes (fewer: a smoke check of the script)"
    )
    parser.add_argument(
        "--base-preset", default="reference", help="the preset the rows start from (another: a smoke check)"
    )
    parser.add_argument(
        "--override",
        action="append",
        default=[],
        help="a config override for every run, SB3's row included (before the rows' own: a variant of the bridge; "
        "use another --out)",
    )
    parser.add_argument("--out", type=Path, default=RESULTS, help="where table.md, the SB3 curves and the logs go")
    parser.add_argument("--dry-run", action="store_true", help="print the runs that would start")
    parser.add_argument("--table-only", action="store_true")
    parser.add_argument("--write-sweep", action="store_true", help=f"write {SWEEP.relative_to(ROOT)} and stop")
    args = parser.parse_args()
    if args.write_sweep:
        SWEEP.write_text(sweep_file(list(WORLDS), 8))
        print(f"wrote {SWEEP}")
        return
    os.chdir(ROOT)
    worlds = list(WORLDS) if args.world == "both" else [args.world]
    COMMON[COMMON.index(f"budget.episodes={EPISODES}")] = f"budget.episodes={args.episodes}"
    COMMON[COMMON.index("preset=reference")] = f"preset={args.base_preset}"
    COMMON.extend(args.override)
    EPISODES, RESULTS = args.episodes, args.out
    if not args.table_only:
        for world in worlds:
            # every seed --seeds names runs, past the rows' 8 too (more seeds for one comparison: another --out)
            rows = [dataclasses.replace(r, seeds=max(args.seeds) + 1) for r in configurations(args.mode, args.rows)]
            run_rows(
                [r for r in rows if r.id != "alone:sb3_rounds"],
                args.seeds,
                world_overrides(world),
                ROOT / "bench" / "logs" / f"td3_bridge_{world}.log",
                RESULTS / "runs",
                dry_run=args.dry_run,
            )
            if any(r.id == "alone:sb3_rounds" for r in rows) and not args.dry_run:
                sb3_rounds(world, args.seeds)
    if args.dry_run:
        return
    collected = collect(list(WORLDS), args.seeds)  # both worlds, so a run of one world keeps the other's rows
    text = table(collected, args.seeds)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "table.md").write_text(text + "\n")
    plot(collected, RESULTS / PLOT)
    print(text)


if __name__ == "__main__":
    main()
