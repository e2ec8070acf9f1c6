"""bf16 autocast and torch.compile of the critic and actor losses, alone and together, A/B in one process: training
episodes per minute of the real round (collect, store, update) of a `network=low_lr budget=local` run.

    .venv/bin/python bench/speed/precision_compile_ab.py [--blocks 6] [--rounds 3] [--warmup 4]
        [--out bench/results/precision_compile_ab.json]

Four variants are built side by side from the same seed: fp32, bf16 (`precision=bf16`), fp32 + compile, bf16 +
compile, where compile is `torch.compile` of the loss module's `value_loss` and `actor_loss` (the rest of the update,
backward and the optimiser steps, stays eager). Each variant first trains `--warmup` rounds (compilation included,
its seconds recorded), then the blocks interleave the variants: `--rounds` rounds of each in turn, `--blocks` times,
so that the machine's load falls on all alike. A round is `platform.train.train_round`, what a run does between its
evaluations. Reported: per variant the episodes per minute of each block, their median, the ratio to
fp32 in the same block and their median (above 1 is faster); the updates per second the rounds logged.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import platform  # noqa: E402, F401  (the repo's package, which keeps the stdlib API)
from platform.config import compose_run  # noqa: E402
from platform.train import RoundUpdates, build_run, train_round  # noqa: E402

import torch  # noqa: E402

VARIANTS = {
    "fp32": ("fp32", False),
    "bf16": ("bf16", False),
    "fp32+compile": ("fp32", True),
    "bf16+compile": ("bf16", True),
}


class Variant:
    """One run's env, agent and buffer, trained round by round as `run_lockstep` does for one run."""

    def __init__(self, precision: str, compiled: bool, seed: int):
        cfg = compose_run(
            [
                "network=low_lr",
                "budget=local",
                "threads=1",
                "device=cpu",
                f"precision={precision}",
                f"seed={seed}",
                "progress=false",
            ]
        )
        self.env, self.agent, self.buffer = build_run(cfg)
        if compiled:
            losses = self.agent.loss_module
            losses.value_loss = torch.compile(losses.value_loss)
            losses.actor_loss = torch.compile(losses.actor_loss)
        self.counters = {"round": 0, "episodes": 0, "items": 0, "updates": 0, "evaluated_round": -1}

    def rounds(self, count: int) -> tuple[float, list[float]]:
        """Seconds for `count` rounds, and each round's logged updates per second."""
        started, speeds = time.perf_counter(), []
        for _ in range(count):
            learner = RoundUpdates([self.agent], [self.buffer], self.counters, 0)
            metrics = train_round([self.env], [self.agent], learner, self.counters["round"])
            self.counters["episodes"] += self.env.num_envs
            self.counters["round"] += 1
            speeds.append(metrics[0]["speed/updates_per_s"])
        return time.perf_counter() - started, speeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--blocks", type=int, default=6)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--warmup", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated, fp32 first")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "precision_compile_ab.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    names = args.variants.split(",")
    if names[0] != "fp32" or not set(names) <= set(VARIANTS):
        raise SystemExit(f"--variants: fp32 first, then any of {', '.join(VARIANTS)}")
    variants = {name: Variant(*VARIANTS[name], args.seed) for name in names}
    worlds = next(iter(variants.values())).env.num_envs
    result = {name: {"warmup_s": None, "episodes_per_min": [], "updates_per_s": []} for name in variants}
    for name, variant in variants.items():
        result[name]["warmup_s"] = round(variant.rounds(args.warmup)[0], 1)
        print(f"{name}: {args.warmup} warm-up rounds in {result[name]['warmup_s']} s", flush=True)
    for block in range(args.blocks):
        for name, variant in variants.items():
            seconds, speeds = variant.rounds(args.rounds)
            result[name]["episodes_per_min"].append(round(60 * args.rounds * worlds / seconds, 1))
            result[name]["updates_per_s"] += [round(s, 1) for s in speeds]
        print(f"block {block}: " + ", ".join(f"{n} {r['episodes_per_min'][-1]}" for n, r in result.items()), flush=True)
    base = result["fp32"]["episodes_per_min"]
    for values in result.values():
        values["median_episodes_per_min"] = statistics.median(values["episodes_per_min"])
        values["ratio_to_fp32_per_block"] = [round(v / b, 3) for v, b in zip(values["episodes_per_min"], base)]
        values["ratio_to_fp32"] = statistics.median(values["ratio_to_fp32_per_block"])
        values["median_updates_per_s"] = statistics.median(values["updates_per_s"])
    record = {
        "command": " ".join(["bench/speed/precision_compile_ab.py", *sys.argv[1:]]),
        "config": "network=low_lr budget=local threads=1 device=cpu",
        "worlds": worlds,
        "torch": torch.__version__,
        "time": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "variants": result,
    }
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    print(json.dumps({name: values["ratio_to_fp32"] for name, values in result.items()}))


if __name__ == "__main__":
    main()
