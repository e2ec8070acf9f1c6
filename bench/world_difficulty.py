"""Difficulty statistics of the arm-and-buttons world: do-nothing and random-policy toggles and success.

    .venv/bin/python bench/world_difficulty.py [--rounds 4] [--out bench/results/world_difficulty.json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from components.envs.arm_buttons import make_arm_buttons  # noqa: E402
from components.envs.arm_buttons.difficulty import episode_statistics  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=4, help="episodes per world (40 worlds)")
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "world_difficulty.json"))
    args = parser.parse_args()
    result = {"when": time.strftime("%Y-%m-%dT%H:%M:%S"), "command": " ".join(sys.argv)}
    for policy in ("nothing", "random"):
        env = make_arm_buttons(num_envs=40, seed=1000)
        result[policy] = episode_statistics(env, policy, args.rounds, seed=1)
        env.close()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
