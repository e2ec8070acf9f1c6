"""The chance level of the two-arm figures' frame errors (Figs. 3.8-3.11): the squared pixel error of predicting every
test frame by the training frames' mean frame, averaged over channels and test frames, then over the left and right
half, as `components.encoders.realistic_training.half_frame_errors` measures a reconstruction. A reconstruction no
better than this has learned nothing of that half. The thesis gives about 0.027 for its frames (section 3.4.3).

    .venv/bin/python bench/diagnostics/two_arms_chance.py DATASET.npz [DATASET.npz ...] [--test-size 1000]

writes bench/results/ch3_two_arms_size/chance.json, and the first dataset's first 8 frames, 4x enlarged, as frames.png.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "bench" / "results" / "ch3_two_arms_size" / "chance.json"
SAMPLE = RESULTS.with_name("frames.png")


def mean_frame_errors(path: Path, test_size: int) -> dict[str, float]:
    with np.load(path) as data:
        frames = data["frames"].astype(np.float32) / 127.5 - 1.0  # (N, 32, 64, 3) in [-1, 1], as the runs see them
    train, test = frames[:-test_size], frames[-test_size:]
    error_map = ((test - train.mean(axis=0)) ** 2).mean(axis=-1).mean(axis=0)
    half = error_map.shape[1] // 2
    return {"frame_left": float(error_map[:, :half].mean()), "frame_right": float(error_map[:, half:].mean())}


def save_sample(path: Path, out: Path, scale: int = 4) -> None:
    """Frames 0-7 of a dataset as a 2 x 4 grid, each pixel `scale` x `scale`, to see what the networks see."""
    from PIL import Image

    with np.load(path) as data:
        frames = data["frames"][:8]
    grid = np.concatenate([np.concatenate(list(frames[row * 4 : row * 4 + 4]), axis=1) for row in range(2)], axis=0)
    Image.fromarray(grid).resize((grid.shape[1] * scale, grid.shape[0] * scale), Image.NEAREST).save(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("datasets", nargs="+", type=Path)
    parser.add_argument("--test-size", type=int, default=1000)
    args = parser.parse_args()
    result = {path.name: mean_frame_errors(path, args.test_size) for path in args.datasets}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=1) + "\n")
    save_sample(args.datasets[0], SAMPLE)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
