"""The platform's `preset=reference` TD3 beside Stable-Baselines3's TD3, on the same dm_control worlds; and
SB3's TD3 on the platform's round schedule, the bridge's peer row (sweeps/studies/td3_bridge.yaml).

    .venv/bin/python bench/peers/peer_td3.py sb3 [--tasks T,..] [--seeds 0-4] [--episodes N]  # SB3's side
    python -m platform sweep=studies/peer_td3                                      # the platform's side
    .venv/bin/python bench/peers/peer_td3.py platform     # its finished runs' curves beside SB3's
    .venv/bin/python bench/peers/peer_td3.py table        # table.md, curves.png
    .venv/bin/python bench/peers/peer_td3.py rounds --world cartpole|arm [--seeds 0-7]  # the bridge's SB3 row

Both sides train on one world (`components.envs.dmc`, num_envs=1, the action repeat and episode length of
TASKS), with SB3's TD3 defaults (Fujimoto et al. 2018 as SB3 ships them): policy and twin critics 400-300 ReLU,
Adam 1e-3, batch 256, gamma 0.99, tau 0.005, policy delay 2 (target updates on actor steps), target smoothing
N(0, 0.2) clipped at 0.5, exploration N(0, 0.1) on every step, uniform-random actions for the first
`learning_starts` control steps, a FIFO buffer of 10^6 transitions, and one update per control step after them
(tests/test_reference_td3.py checks that preset=reference composes these). SB3 sees the platform's world through
`sb3.PlatformWorld`, a gymnasium.Env around the same DMCBatchEnv.

Evaluation, the same on both sides: one noiseless episode before training and after every `eval_every`
training episodes; a run's final score is the mean evaluation return over its last `FINAL_FRACTION` of
episodes (single episodes are noisy). Each side's per-seed curves: `bench/results/peer_td3/<side>/<task>/seed<k>.json`;
a finished SB3 seed is skipped, an unfinished one starts over.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
sys.path.insert(1, str(Path(__file__).resolve().parent))
from platform.report import RESAMPLES, interval_estimates  # noqa: E402
from platform.report.runs import run_dir_evaluations  # noqa: E402
from platform.saturation import SATURATED_FRACTION, is_saturated  # noqa: E402
from platform.sweep import expand, load_sweep  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402
from sb3 import FINAL_FRACTION, PlatformWorld, dmc_world, final_score, run_sb3, seeds_from, write_json  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "peer_td3"

# Per task: action repeat, training episodes, evaluation period (episodes): budgets at which SB3 learns the task,
# chosen from one SB3 seed per task (bench/results/peer_td3/README.md says which are confirmed).
TASKS = {
    "cartpole-balance": {"action_repeat": 4, "episodes": 40, "eval_every": 4},
    "point_mass-easy": {"action_repeat": 4, "episodes": 200, "eval_every": 10},
    "walker-walk": {"action_repeat": 4, "episodes": 40, "eval_every": 4},
}


def result_file(side: str, task: str, seed: int) -> Path:
    return RESULTS / side / task / f"seed{seed}.json"


def sb3_side(args) -> None:
    torch.set_num_threads(1)
    for task in args.tasks:
        for seed in args.seeds:
            episodes = args.episodes or TASKS[task]["episodes"]
            eval_every = args.eval_every or TASKS[task]["eval_every"]
            path = result_file("sb3" if not args.tag else f"sb3_{args.tag}", task, seed)
            if path.exists() and json.loads(path.read_text()).get("finished"):
                print(f"sb3 {task} seed {seed}: finished, skipped ({path})", flush=True)
                continue
            action_repeat = TASKS[task]["action_repeat"]
            result = run_sb3(
                dmc_world(task, seed, action_repeat),
                dmc_world(task, seed + 10_000, action_repeat),
                seed,
                episodes,
                eval_every,
                path,
                record={"task": task, "action_repeat": action_repeat},
            )
            print(
                f"sb3 {task} seed {seed}: final {result['final_return']:.1f}, {result['updates']} updates, "
                f"{result['wall_s']:.0f} s, curve {[round(p['return']) for p in result['curve']]}",
                flush=True,
            )


def platform_side(args) -> None:
    """The finished runs of sweeps/studies/peer_td3.yaml (their run directories) as per-seed curve files."""
    for planned in expand(load_sweep("studies/peer_td3"), [f"seeds={max(args.seeds) + 1}"]):
        task, run_dir = planned.cfg.env.task, Path(planned.cfg.output_dir).resolve() / "peer-td3" / planned.key
        path = result_file("platform", task, planned.seed)
        if task not in args.tasks or planned.seed not in args.seeds or not (run_dir / "finished.json").exists():
            continue
        curve = [
            {"episodes": e["episodes"], "return": e["return"], **{k: e[k] for k in SATURATION_KEYS if k in e}}
            for e in run_dir_evaluations(run_dir)
            if "return" in e
        ]
        episodes = planned.cfg.budget.episodes
        summary = json.loads((run_dir / "finished.json").read_text())
        result = {"side": "platform", "task": task, "seed": planned.seed, "episodes": episodes, "run_key": planned.key}
        result |= {"curve": curve, "updates": summary["updates"], "final_return": final_score(curve, episodes)}
        write_json(path, {**result, "finished": True})
        print(f"platform {task} seed {planned.seed}: final {result['final_return']:.1f} ({path})", flush=True)


SATURATION_KEYS = ("dead_tanh_fraction", "saturated_actions")


# SB3's TD3 on the platform's round schedule, in the bridge's two worlds (sweeps/studies/td3_bridge.yaml's first
# row of each): train_freq 40 episodes, after each rollout the platform's update count
# (`UpdateSchedule.updates_due` on the items after the warm-up), the reference's warm-up (random_warmup_steps
# control steps of 40 worlds, as SB3's learning_starts), evaluated on 40 episodes after every round.
ROUND_EPISODES = 40
BRIDGE_WORLDS = {"cartpole": "cartpole: preset=reference", "arm": "arm: preset=reference"}


def rounds_side(args) -> None:
    from platform.build import build_env

    from components.agents.config import UpdateSchedule

    bridge = load_sweep("studies/td3_bridge")
    row = next(r for r in bridge["rows"] if r["label"] == BRIDGE_WORLDS[args.world])
    cfg = expand({**bridge, "rows": [{**row, "overrides": [*row["overrides"], "env.num_envs=1"]}]}, [])[0].cfg
    schedule = UpdateSchedule(**{field.name: cfg.agent[field.name] for field in dataclasses.fields(UpdateSchedule)})
    learning_starts = cfg.agent.random_warmup_steps * ROUND_EPISODES  # SB3 counts steps of its one world

    def updates_due(env_steps: int, updates_done: int) -> int:
        return schedule.updates_due(max(0, env_steps - learning_starts), updates_done)

    torch.set_num_threads(1)
    for seed in args.seeds:
        path = ROOT / "bench" / "results" / "td3_bridge" / "sb3" / args.world / f"seed{seed}.json"
        if path.exists() and json.loads(path.read_text()).get("finished"):
            print(f"rounds {args.world} seed {seed}: finished, skipped", flush=True)
            continue
        result = run_sb3(
            PlatformWorld(build_env(cfg, seed=seed)),
            PlatformWorld(build_env(cfg, seed=seed + 10_000)),
            seed,
            cfg.budget.episodes,
            ROUND_EPISODES,
            path,
            eval_episodes=ROUND_EPISODES,
            model_overrides={
                "train_freq": (ROUND_EPISODES, "episode"),
                "gradient_steps": 0,
                "learning_starts": learning_starts,
            },
            record={"world": args.world, "critic_uses_per_item": schedule.critic_uses_per_item},
            updates_due=updates_due,
        )
        print(f"rounds {args.world} seed {seed}: {result['updates']} updates, {result['wall_s']:.0f} s", flush=True)


# -------------------------------------------------------------------------------------------------- table
def iqm_ci(values) -> tuple[float, float, float]:
    """IQM of one task's final scores and its 95% stratified-bootstrap CI over seeds: the report's
    `interval_estimates` (rliable, seeded, so a rebuilt table gives the same CI)."""
    return interval_estimates(values)["iqm"]


def load_side(side: str, task: str, finished_only: bool = True) -> list[dict]:
    folder = RESULTS / side / task
    runs = [json.loads(p.read_text()) for p in sorted(folder.glob("seed*.json"))] if folder.exists() else []
    return [r for r in runs if r.get("finished") or not finished_only]


def dead_actor_counts(runs: list[dict]) -> str:
    """Seeds whose evaluated policy was saturated (platform/saturation.py) at some evaluation, and at the last
    one, of the seeds that logged eval/dead_tanh_fraction (the first SB3 runs did not)."""
    logged = [r["curve"] for r in runs if all("dead_tanh_fraction" in p for p in r["curve"])]
    ever = sum(any(is_saturated(p["dead_tanh_fraction"]) for p in curve) for curve in logged)
    end = sum(is_saturated(curve[-1]["dead_tanh_fraction"]) for curve in logged)
    return f"{ever} / {end} of {len(logged)}"


def table(args) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = [
        "# preset=reference vs Stable-Baselines3 TD3 (2.9.2)",
        "",
        "Built by `.venv/bin/python bench/peers/peer_td3.py table` from the per-seed files under `sb3/` and "
        "`platform/`.",
        f"Final score: mean noiseless evaluation return over the last {FINAL_FRACTION:.0%} of each run's episodes.",
        "",
        "| task | episodes | side | seeds | final returns | IQM [95% CI] | dead actor: ever / at the end "
        "| wall-clock per run (s) | updates per run | target |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    tasks = [t for t in TASKS if load_side("sb3", t) or load_side("platform", t)]
    fig, axes = plt.subplots(1, max(len(tasks), 1), figsize=(5 * max(len(tasks), 1), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        estimates = {}
        for side, color in (("sb3", "tab:blue"), ("platform", "tab:red")):
            runs = load_side(side, task)
            if not runs:
                lines.append(f"| {task} | | {side} | 0 | | | | | | |")
                continue
            finals = [r["final_return"] for r in runs]
            point, low, high = iqm_ci(finals)
            estimates[side] = (point, low, high)
            target = ""
            if side == "platform" and "sb3" in estimates:
                sb3_point, sb3_low, sb3_high = estimates["sb3"]
                met = point >= 0.9 * sb3_point or sb3_low <= point <= sb3_high
                target = f"{'met' if met else 'NOT met'} ({point / sb3_point:.2f} x SB3)" if sb3_point else ""
            wall = np.mean([r["wall_s"] for r in runs if r.get("wall_s")] or [math.nan])
            lines.append(
                f"| {task} | {runs[0]['episodes']} | {side} | {len(runs)} | {', '.join(f'{v:.0f}' for v in finals)} | "
                f"{point:.1f} [{low:.1f}, {high:.1f}] | {dead_actor_counts(runs)} | {wall:.0f} | "
                f"{np.mean([r['updates'] for r in runs]):.0f} | {target} |"
            )
            grid = sorted({p["episodes"] for r in runs for p in r["curve"]})
            curves = np.array(
                [[next((p["return"] for p in r["curve"] if p["episodes"] == e), np.nan) for e in grid] for r in runs]
            )
            ax.plot(
                grid,
                np.nanmean(curves, 0),
                color=color,
                label=f"{'SB3 TD3' if side == 'sb3' else 'preset=reference'} ({len(runs)} seeds)",
            )
            ax.fill_between(grid, np.nanmin(curves, 0), np.nanmax(curves, 0), color=color, alpha=0.2)
        ax.set(title=task, xlabel="training episodes", ylabel="eval return")
        ax.legend(fontsize=8)
    lines += [
        "",
        f"CIs: rliable's stratified bootstrap ({RESAMPLES} resamples, seeded; `platform.report.interval_estimates`). "
        "Target: the platform's IQM >= 0.9 x SB3's, or inside SB3's CI.",
        f"Dead actor: at least {SATURATED_FRACTION:.0%} of the evaluated policy's outputs have float32 tanh exactly "
        "+-1, where the actor's gradient is exactly zero; ever = at some evaluation, at the end = at the last one.",
        "Plot: `curves.png` (mean over seeds, band = min to max).",
    ]
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    fig.savefig(RESULTS / "curves.png", dpi=110)
    (RESULTS / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("side", choices=["sb3", "platform", "table", "rounds"])
    parser.add_argument("--tasks", default=",".join(TASKS), type=lambda s: s.split(","))
    parser.add_argument("--seeds", default="0-4", type=seeds_from)
    parser.add_argument("--episodes", type=int, help="training episodes (default: TASKS)")
    parser.add_argument("--eval-every", type=int, help="episodes between evaluations (default: TASKS)")
    parser.add_argument("--tag", default="", help="write results under <side>_<tag>/ (budget probes, smoke checks)")
    parser.add_argument("--world", choices=list(BRIDGE_WORLDS), default="cartpole", help="rounds: the bridge's world")
    args = parser.parse_args()
    {"sb3": sb3_side, "platform": platform_side, "table": table, "rounds": rounds_side}[args.side](args)


if __name__ == "__main__":
    main()
