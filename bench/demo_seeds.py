"""The quick start's demo (`experiment=demo`) over seeds: what a newcomer can count on, not one curve.

    .venv/bin/python bench/demo_seeds.py [--seeds 0-5]        # runs what has not finished (resumable), then the table
    .venv/bin/python bench/demo_seeds.py --table-only
    .venv/bin/python bench/demo_seeds.py --set budget.episodes=400 network.policy_lr=0.001 network.critic_lr=0.001 \
        --out bench/results/demo_reference/lr_1e-3_400_episodes   # the demo of before, at the paper's rates

Each seed is an ordinary run (`python -m platform experiment=demo seed=k threads=1`, MLflow
experiment "demo" in ./mlflow.db). Per seed: the first, peak and final evaluation return, and the share of greedy
policy outputs at float32 tanh's exact +-1 at the end; over seeds: the range and the median of the final return.
Results: bench/results/demo_reference/summary.json and README.md.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study import ROOT, Row, evaluations, planned, resolved, run_rows, seeds_from  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "demo_reference"
COMMON = ["experiment=demo", "threads=1", "progress=false"]


def summarise(seeds: list[int], common: list[str]) -> dict:
    per_seed = {}
    for seed in seeds:
        _, run_dir = planned([*common, f"seed={seed}"])
        evals = evaluations(run_dir)
        if evals:
            returns = [e["return"] for e in evals]
            per_seed[seed] = {
                "run_key": run_dir.name,
                "episodes": evals[-1]["episodes"],
                "first": returns[0],
                "peak": max(returns),
                "final": returns[-1],
                "dead_tanh_fraction": evals[-1].get("dead_tanh_fraction"),
            }
    budget = resolved(common)["budget"]["episodes"]
    finals = [s["final"] for s in per_seed.values() if s["episodes"] == budget]
    return {
        "episodes": budget,
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "command": "python -m platform " + " ".join(common) + " seed=K",
        "seeds": per_seed,
        "finished_seeds": len(finals),
        "final_return_range": [min(finals), max(finals)] if finals else None,
        "final_return_median": statistics.median(finals) if finals else None,
    }


def write(summary: dict, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    lines = [
        "# `experiment=demo` over seeds",
        "",
        f"`{summary['command']}` ({summary['when']}, this 2-core machine).",
        "",
        "| seed | run key | episodes | first eval return | peak | final | dead tanh share (final) |",
        "|---|---|---|---|---|---|---|",
    ]
    for seed, s in sorted(summary["seeds"].items()):
        lines.append(
            f"| {seed} | {s['run_key']} | {s['episodes']} | {s['first']:.0f} | {s['peak']:.0f} | {s['final']:.0f} | "
            f"{s['dead_tanh_fraction']} |"
        )
    if summary["final_return_range"]:
        low, high = summary["final_return_range"]
        lines += [
            "",
            f"Final evaluation return at {summary['episodes']} episodes over {summary['finished_seeds']} seeds: "
            f"{low:.0f} to {high:.0f}, "
            f"median {summary['final_return_median']:.0f}.",
        ]
    (out / "README.md").write_text("\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0-5")
    parser.add_argument("--table-only", action="store_true")
    parser.add_argument("--set", nargs="*", default=[], help="overrides on top of experiment=demo")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    seeds, common = seeds_from(args.seeds), [*COMMON, *args.set]
    if not args.table_only:
        (ROOT / "bench" / "logs").mkdir(parents=True, exist_ok=True)
        run_rows(
            [Row("demo", "experiment=demo", [], seeds=max(seeds) + 1)],
            seeds,
            common,
            ROOT / "bench" / "logs" / "demo_seeds.log",
        )
    write(summarise(seeds, common), args.out)


if __name__ == "__main__":
    main()
