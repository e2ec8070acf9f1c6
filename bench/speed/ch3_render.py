"""Rendering cost per frame of the two-arm dataset (32 x 64 RGB, MUJOCO_GL=egl), measured while generating it.

nice -n 19 .venv/bin/python bench/speed/ch3_render.py [--frames 100] [--out bench/results/ch3_two_arms/render.json]
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from components.encoders.realistic import two_arms_data


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--out", default="bench/results/ch3_two_arms/render.json")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        data = two_arms_data(size=args.frames - 10, test_size=10, cache_dir=cache).load()
    result = {
        "frames": args.frames,
        "seconds_per_frame": data.seconds_per_frame,
        "note": "update_scene + render only; 2 shared CPU cores, no GPU",
    }
    print(json.dumps(result))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
