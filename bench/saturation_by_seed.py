"""How many seeds' policies saturate early (tanh output at +-1, zero actor gradient)? One short run per seed.

    .venv/bin/python bench/saturation_by_seed.py --seeds 1-8 [--episodes 400] [--out F.json] [-- overrides...]

Each seed is one CLI run (`budget=local budget.episodes=E budget.eval_every_rounds=4`, 1 thread) in MLflow experiment
`saturation-by-seed`; the table holds every evaluation's (episodes, success, eval/saturated_actions, return).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from platform.tracking import read_metrics  # noqa: E402

SATURATED = 0.5  # a policy with more than half its action components at +-1 counts as saturated


def seeds_from(text: str) -> list[int]:
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def evaluations(run_dir: Path) -> list[dict]:
    rows = read_metrics(run_dir)
    return [
        {
            "episodes": row["step"],
            "success": row["metrics"]["eval/success"],
            "saturated": row["metrics"]["eval/saturated_actions"],
            "return": row["metrics"]["eval/return"],
        }
        for row in rows
        if "eval/success" in row["metrics"]
    ]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", default="1-8")
    parser.add_argument("--episodes", type=int, default=400)
    parser.add_argument("--out", required=True)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    common = [
        "budget=local",
        f"budget.episodes={args.episodes}",
        "budget.eval_every_rounds=4",
        "threads=1",
        "env.num_threads=1",
        "progress=false",
        "tracking.experiment=saturation-by-seed",
        *args.overrides,
    ]
    result = {
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "command": " ".join(sys.argv),
        "run_overrides": common,
        "seeds": {},
    }
    for seed in seeds_from(args.seeds):
        started = time.time()
        log = subprocess.run(
            [sys.executable, "-m", "platform", *common, f"seed={seed}"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        key, run_dir = re.search(r"^run (\w+)(?::| already finished \() ?([^\s)]+)", log, re.M).groups()
        evals = evaluations(Path(run_dir))
        result["seeds"][seed] = {
            "run_key": key,
            "wall_s": round(time.time() - started),
            "evaluations": evals,
            "saturated_at_end": evals[-1]["saturated"] > SATURATED,
        }
        print(
            seed,
            key,
            [(e["episodes"], round(e["success"], 3), round(e["saturated"], 3), round(e["return"], 2)) for e in evals],
            flush=True,
        )
    ends = [s["saturated_at_end"] for s in result["seeds"].values()]
    result["saturated_at_end"] = f"{sum(ends)} of {len(ends)}"
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1))
    print("saturated at the end:", result["saturated_at_end"])


if __name__ == "__main__":
    main()
