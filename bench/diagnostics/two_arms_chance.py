"""The chance level of the two-arm figures' frame errors (Figs. 3.8-3.11): the squared pixel error of predicting every
test frame by the training frames' mean frame, averaged over channels and test frames, then over the left and right
half, as `components.encoders.realistic_training.half_frame_errors` measures a reconstruction. A reconstruction no
better than this has learned nothing of that half. The thesis gives about 0.027 for its frames (section 3.4.3).

    .venv/bin/python bench/diagnostics/two_arms_chance.py DATASET.npz [DATASET.npz ...] [--test-size 1000]

writes bench/results/ch3_two_arms_size/chance.json, and the first dataset's first 8 frames, 4x enlarged, as frames.png.
The thesis does not give its camera; the chance level it states is what ours is chosen by:

    .venv/bin/python bench/diagnostics/two_arms_chance.py --cameras 3.4,0.8,40 1.7,0.95,45 [--frames 600]

renders `--frames` frames (a third of them the test set) for each camera (distance m, height m, fovy deg) into a
temporary folder and writes their chance levels to bench/results/ch3_two_arms_size/cameras.json and their first 8
frames to cameras_<camera>.png.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from components.encoders.realistic import generate, two_arms_data  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "ch3_two_arms_size" / "chance.json"
SAMPLE = RESULTS.with_name("frames.png")
CAMERAS = RESULTS.with_name("cameras.json")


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


def camera_chance(cameras: list[str], frames: int) -> dict[str, dict[str, float]]:
    """Chance levels of `frames` new frames seen by each camera "distance,height,fovy"."""
    result = {}
    with tempfile.TemporaryDirectory() as folder:
        for camera in cameras:
            distance, height, fovy = (float(v) for v in camera.split(","))
            spec = two_arms_data(
                frames - frames // 3, frames // 3, 0, camera_distance=distance, camera_height=height, fovy=fovy
            )
            path = Path(folder) / f"{spec.name}.npz"
            generate(spec, path)
            result[camera] = mean_frame_errors(path, spec.test_size)
            save_sample(path, CAMERAS.with_name(f"cameras_{camera.replace(',', '_')}.png"))
            print(camera, result[camera], flush=True)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("datasets", nargs="*", type=Path)
    parser.add_argument("--test-size", type=int, default=1000)
    parser.add_argument("--cameras", nargs="+", help="distance,height,fovy of each camera to render")
    parser.add_argument("--frames", type=int, default=600)
    args = parser.parse_args()
    if args.cameras:
        CAMERAS.write_text(json.dumps(camera_chance(args.cameras, args.frames), indent=1) + "\n")
        return
    result = {path.name: mean_frame_errors(path, args.test_size) for path in args.datasets}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=1) + "\n")
    save_sample(args.datasets[0], SAMPLE)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
