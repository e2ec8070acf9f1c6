"""Why option 1's joint autoencoder (A) does not learn the left half of the two-arm frames: the same network and data
trained with eq. 3.26's loss, with its frame term rescaled, or on z-scored frames (`encoders_data.standardize_frames`,
not the thesis's). Frame errors are in [-1, 1] pixel units in every variant. Test errors are logged as training goes; at
the end a readout (eq. 3.28) reads both arms' state from each code, as the figures' runs do.

    .venv/bin/python bench/diagnostics/two_arms_joint_learning.py --variant NAME [--frames 2000] [--batches 2500]

NAME is one of VARIANTS. Each call writes bench/results/ch3_two_arms_size/joint_learning/NAME.json (variants may run
at once); the frames are rendered once into data/encoders (the runs' cache), with the default camera.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

import torch  # noqa: E402

from components.encoders.architectures import VisionPathway  # noqa: E402
from components.encoders.realistic import RealisticData, two_arms_data  # noqa: E402
from components.encoders.realistic_training import (  # noqa: E402
    JointAutoencoder,
    fit,
    half_frame_errors,
    mlp,
    summed_mse,
)
from components.encoders.training import Schedule  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "ch3_two_arms_size" / "joint_learning"
# name: (frame term's weight, frames z-scored); proprioception's term is weighted 1/2 in each
VARIANTS = {
    "eq_3_26": (0.5, False),  # the thesis's loss: both terms weighted 1/2
    "frame_term_weighted": ("1/var", False),  # 1/2 over the frames' mean pixel variance: as if it were 1, as y_p's
    "frames_standardized": (0.5, True),  # encoders_data.standardize_frames: z-scored, as eq. 3.3 does y_i
}


def train(variant: str, frames: int, batches: int, every: int, d_z: int) -> dict:
    w_v, standardized = VARIANTS[variant]
    cache = str(ROOT / "data" / "encoders")
    spec = two_arms_data(size=frames, test_size=1000, cache_dir=cache, standardize_frames=standardized)
    data: RealisticData = spec.load()
    v, p, targets = data.split("train")
    test_v, test_p, test_targets = data.split("test")
    pixel_variance = float(v.var(dim=0).mean()) * data.frame_scale**2  # of the [-1, 1] frames
    w_v = 0.5 / pixel_variance if w_v == "1/var" else w_v
    torch.manual_seed(0)
    generator = torch.Generator().manual_seed(0)
    network = JointAutoencoder(VisionPathway("conv", pretrained=False), d_z, p.shape[1])
    optimiser = torch.optim.Adam(network.parameters(), lr=1e-3)
    curve, started = [], time.perf_counter()
    for batch in range(1, batches + 1):
        rows = torch.randint(len(v), (128,), generator=generator)
        v_hat, p_hat = network.decode(network.encode(v[rows], p[rows]))
        loss = w_v * summed_mse(v_hat, v[rows]) + 0.5 * summed_mse(p_hat, p[rows])
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
        if batch % every == 0 or batch == batches:
            with torch.no_grad():
                test_v_hat, test_p_hat = network.decode(network.encode(test_v, test_p))
                errors = half_frame_errors(test_v_hat, test_v, data.frame_scale)  # in [-1, 1] pixel units
                point = {"batch": batch, "frame_left": errors["frame_left"], "frame_right": errors["frame_right"]}
                point["proprio"] = float(((test_p_hat - test_p) ** 2).mean())
            curve.append(point)
            print(variant, point, f"{time.perf_counter() - started:.0f} s", flush=True)
    with torch.no_grad():
        codes, test_codes = network.encode(v, p), network.encode(test_v, test_p)
    readout = mlp(codes.shape[1], targets.shape[1])
    schedule = Schedule(batches=batches, batch_size=128, lr=1e-3)  # the figures' readout, eq. 3.28
    fit([readout], lambda rows: summed_mse(readout(codes[rows]), targets[rows]), len(v), schedule, generator)
    with torch.no_grad():
        predicted = readout(test_codes)
    read = {f"r_{k}": float(((predicted[:, s] - test_targets[:, s]) ** 2).mean()) for k, s in data.SLICES.items()}
    setup = {"weights": {"proprio": 0.5, "frame": w_v}, "standardized": standardized, "pixel_variance": pixel_variance}
    return {"frames": frames, "d_z": d_z, "batches": batches} | setup | {"curve": curve} | read


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variant", choices=sorted(VARIANTS), required=True)
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--batches", type=int, default=2500)
    parser.add_argument("--every", type=int, default=250)
    parser.add_argument("--d-z", type=int, default=32)
    args = parser.parse_args()
    torch.set_num_threads(1)
    result = train(args.variant, args.frames, args.batches, args.every, args.d_z)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{args.variant}.json").write_text(json.dumps({"variant": args.variant} | result, indent=1) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k != "curve"}))


if __name__ == "__main__":
    main()
