"""What the two-arm sweeps cost before any of their jobs has finished (`plan` needs a finished job to estimate):
the CPU seconds of one training batch of each network kind of components/encoders/realistic_training.py, on
one thread at each sweep's batch size, and of rendering one frame; then each sweep's total, network by network.

A job (one architecture, one option) trains, per repetition: option 2's pretrained conv autoencoder; C's two
predictors (conv and deconv networks in option 1, MLPs in option 2); and per d_z the joint autoencoder and the
readout, each for the schedule's batches. Rendering is once per dataset (training and test frames).

    .venv/bin/python bench/speed/ch3_two_arms_cost.py [--sweeps ch3_two_arms_thesis ch3_two_arms_option2_thesis]

writes bench/results/ch3_speed/two_arms_cost.json.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
from platform.families.encoders import components, expand  # noqa: E402
from platform.sweep import load_sweep  # noqa: E402

import torch  # noqa: E402

from components.encoders.realistic import two_arms_data  # noqa: E402
from components.encoders.realistic_training import (  # noqa: E402
    CODE_V,
    JointAutoencoder,
    VisionAutoencoder,
    cross_modality_predictors,
    mlp,
    summed_mse,
)

RESULTS = ROOT / "bench" / "results" / "ch3_speed" / "two_arms_cost.json"
D_P = 14  # the right arm's joint positions and velocities
TARGETS = 34
STEPS = 12  # timed batches per network, after 3 untimed


def seconds_per_batch(modules, loss_of, batch_size: int) -> float:
    """CPU seconds of one Adam step of `modules` on `loss_of(batch_size)`."""
    optimiser = torch.optim.Adam([p for m in modules for p in m.parameters()], lr=1e-3)
    for step in range(3 + STEPS):
        if step == 3:
            started = time.process_time()
        loss = loss_of(batch_size)
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
    return (time.process_time() - started) / STEPS


def joint_loss(joint: JointAutoencoder, y_v: torch.Tensor, proprio: torch.Tensor) -> torch.Tensor:
    v_hat, p_hat = joint.decode(joint.encode(y_v, proprio))
    return 0.5 * summed_mse(p_hat, proprio) + 0.5 * summed_mse(v_hat, y_v)  # eq. 3.26


def network_costs(batch_size: int, d_z: int) -> dict[str, dict[str, float]]:
    """Per option, the CPU-s per batch of each network kind a job trains (d_z: the joint autoencoder's code)."""
    frames, proprio = torch.randn(batch_size, 3, 32, 64), torch.randn(batch_size, D_P)
    code = torch.randn(batch_size, CODE_V)
    costs = {}
    for option, pretrained in (("conv", False), ("pretrained", True)):
        vision = type("Pathway", (), {"pretrained": pretrained})()
        y_v = code if pretrained else frames
        joint = JointAutoencoder(vision, d_z, D_P)
        m_v, m_p = cross_modality_predictors(vision, D_P)
        readout = mlp(d_z, TARGETS)
        z = torch.randn(batch_size, d_z)
        costs[option] = {
            "joint": seconds_per_batch([joint], lambda b: joint_loss(joint, y_v, proprio), batch_size),
            "predictors": seconds_per_batch(
                [m_v, m_p], lambda b: summed_mse(m_v(proprio), y_v) + summed_mse(m_p(y_v), proprio), batch_size
            ),
            "readout": seconds_per_batch(
                [readout], lambda b: summed_mse(readout(z), torch.zeros(b, TARGETS)), batch_size
            ),
        }
        if pretrained:
            autoencoder = VisionAutoencoder()
            costs[option]["pretrain"] = seconds_per_batch(
                [autoencoder], lambda b: summed_mse(autoencoder(frames), frames), batch_size
            )
    return costs


def render_seconds(frames: int = 200) -> float:
    """CPU seconds per frame of generating a dataset (poses, forward kinematics, EGL rendering on the CPU)."""
    with tempfile.TemporaryDirectory() as cache:
        started = time.process_time()
        two_arms_data(size=frames - 10, test_size=10, cache_dir=cache).load()
        return (time.process_time() - started) / frames


def sweep_cost(name: str, costs: dict[int, dict], d_z: int, per_frame: float) -> dict:
    """The sweep's CPU hours: each job's trainings at its schedule, and the rendering of its datasets once.
    `costs` caches `network_costs` by batch size."""
    sweep = load_sweep(name)
    jobs = expand(sweep, [])
    hours, datasets = 0.0, {}
    for job in jobs:
        spec, architecture, schedule, d_zs = components(job.cfg)
        if schedule.batch_size not in costs:
            costs[schedule.batch_size] = network_costs(schedule.batch_size, d_z)
        option = costs[schedule.batch_size][job.cfg.encoders_data.vision]
        per_repetition = len(d_zs) * (option["joint"] + option["readout"])
        per_repetition += option.get("pretrain", 0.0) + (option["predictors"] if architecture.cross_modal else 0.0)
        hours += job.cfg.repetitions * per_repetition * schedule.batches / 3600
        datasets[spec.name] = spec.size + spec.test_size
    render_hours = sum(datasets.values()) * per_frame / 3600
    return {
        "jobs": len(jobs),
        "training_cpu_hours": round(hours, 2),
        "render_cpu_hours": round(render_hours, 2),
        "frames_rendered": sum(datasets.values()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweeps", nargs="+", default=["ch3_two_arms_thesis", "ch3_two_arms_option2_thesis"])
    parser.add_argument("--d-z", type=int, default=32, help="the joint code's size the batch costs are timed at")
    args = parser.parse_args()
    torch.set_num_threads(1)
    costs: dict[int, dict] = {}
    per_frame = render_seconds()
    sweeps = {name: sweep_cost(name, costs, args.d_z, per_frame) for name in args.sweeps}
    result = {
        "cpu_seconds_per_batch": {
            f"batch {size}": {o: {k: round(v, 4) for k, v in c.items()} for o, c in by_option.items()}
            for size, by_option in costs.items()
        },
        "timed_at_d_z": args.d_z,
        "render_cpu_seconds_per_frame": round(per_frame, 4),
        "sweeps": sweeps,
        "load_average": os.getloadavg()[0],
        "note": "CPU seconds of this process on one thread; the machine's other work slows the wall clock, not these",
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
