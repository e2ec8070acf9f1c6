"""Difficulty statistics of the arm-and-buttons world: do-nothing and random-policy toggles and success, and
whether the arm reaches every (sensor) button.

    nice -n 19 .venv/bin/python bench/diagnostics/world_difficulty.py [--world original|previous] [--rounds 4]
        [--out FILE] [KEY=VALUE ...]

--world original: conf/env/arm_buttons.yaml (the Chapter 6 code's world, the default); previous: with the env
block of conf/experiment/previous_defaults.yaml (mechanical buttons; its reach is tests/test_arm_buttons.py's).
KEY=VALUE pairs override env keys or WorldSpec fields on top, e.g. gravity_compensation=false.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from components.envs.arm_buttons import make_arm_buttons  # noqa: E402
from components.envs.arm_buttons.difficulty import buttons_reached, episode_statistics  # noqa: E402


def world_config(world: str, overrides: list[str]) -> dict:
    env = OmegaConf.load(ROOT / "conf" / "env" / "arm_buttons.yaml")
    if world == "previous":
        env = OmegaConf.merge(env, OmegaConf.load(ROOT / "conf" / "experiment" / "previous_defaults.yaml").env)
    env = OmegaConf.merge(env, OmegaConf.from_dotlist(overrides))
    env = OmegaConf.to_container(env)
    for key in ("name", "num_envs", "num_threads"):
        env.pop(key)
    return env


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--world", choices=("original", "previous"), default="original")
    parser.add_argument("--rounds", type=int, default=4, help="episodes per world (40 worlds)")
    parser.add_argument("--out", default=None, help="default: bench/results/world_difficulty_<world>.json")
    parser.add_argument("overrides", nargs="*", metavar="KEY=VALUE")
    args = parser.parse_args()
    out = Path(args.out or ROOT / "bench" / "results" / f"world_difficulty_{args.world}.json")
    world = world_config(args.world, args.overrides)
    result = {"when": time.strftime("%Y-%m-%dT%H:%M:%S"), "command": " ".join(sys.argv), "world": world}
    for policy in ("nothing", "random"):
        env = make_arm_buttons(num_envs=40, seed=1000, **world)
        result[policy] = episode_statistics(env, policy, args.rounds, seed=1)
        env.close()
    if world["buttons"] == "sensor":
        env = make_arm_buttons(num_envs=4, seed=0, **world)
        result["buttons_reached"] = buttons_reached(env)
        env.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
