"""Chapter 3's grouped training (components/encoders/training.py) on one Fig. 3.4 job: architecture A (or B, C),
n = 2, d_m = 4, d_e = 4, d_z in {1, 4, 8, 16, 32, 64}, 3 repetitions, i.e. 18 (seed, d_z) trainings at the
thesis's shapes (20000 training samples, batches of 128). A/B interleaved in one process, on one thread:

- `grouped`: the job's 18 members trained as one group (what a run does);
- `one_at_a_time`: the same 18 members trained alone, one after the other;
- `baseline` (with --baseline REV): the job grouped with components/encoders/training.py as it was at REV.

CPU seconds (this process's) and wall seconds per variant; the ratios, and the CPU-s of one training and of
Fig. 3.4's 12 jobs at 2500 batches, extrapolated linearly in the batches (evaluation is a fixed cost that this
overstates by a little). Run on demand:

    .venv/bin/python bench/speed/ch3_speed.py [--batches 100] [--pairs 2] [--arch A] [--baseline REV] [--name N]

writes bench/results/ch3_speed/<name>.json.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402, F401

import torch  # noqa: E402

from components import registry  # noqa: E402
from components.encoders import training  # noqa: E402
from components.encoders.synthetic import synthetic  # noqa: E402

D_Z = (1, 4, 8, 16, 32, 64)
SEEDS = (0, 1, 2)
THESIS_BATCHES = 2500
FIG_3_4_TRAININGS = 12 * len(D_Z) * len(SEEDS)  # 4 panels x 3 architectures, each a job of 18 trainings


def module_at(revision: str):
    """components/encoders/training.py as it was at `revision`, imported as a module of its own; its `adam` is
    already registered by the current module, so registration is skipped while it is imported."""
    source = subprocess.run(
        ["git", "show", f"{revision}:components/encoders/training.py"], cwd=ROOT, capture_output=True, text=True
    )
    if source.returncode:
        raise SystemExit(f"--baseline: {source.stderr.strip()}")
    path = Path(tempfile.mkdtemp()) / "baseline_training.py"
    path.write_text(source.stdout)
    spec = importlib.util.spec_from_file_location("baseline_training", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    register, registry.register = registry.register, lambda *args: lambda factory: factory
    try:
        spec.loader.exec_module(module)
    finally:
        registry.register = register
    return module


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--batches", type=int, default=100)
    parser.add_argument("--pairs", type=int, default=2)
    parser.add_argument("--arch", default="A", choices=["A", "B", "C"])
    parser.add_argument("--baseline", default=None, help="a git revision whose training.py is the baseline")
    parser.add_argument("--name", default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    spec = synthetic(n=2, d_m=4, d_e=4)
    architecture = registry.get("encoder_arch", args.arch).factory()
    schedule = training.adam(batches=args.batches)
    for seed in SEEDS:
        spec.sample(seed)  # data generation is outside every timing
    members = [(s, d) for s in SEEDS for d in D_Z]

    def grouped(module=training):
        return module.train_and_read_out(spec, architecture, SEEDS, D_Z, schedule)

    def one_at_a_time():
        out = {}
        for member in members:
            out |= training.train_and_read_out(spec, architecture, [], [], schedule, members=[member])
        return out

    variants = {"grouped": grouped, "one_at_a_time": one_at_a_time}
    if args.baseline:
        baseline = module_at(args.baseline)
        variants["baseline"] = lambda: grouped(baseline)
    times = {name: {"cpu_s": [], "wall_s": []} for name in variants}
    results = {}
    for pair in range(args.pairs):
        order = list(variants)[pair % len(variants) :] + list(variants)[: pair % len(variants)]
        for name in order:
            cpu, wall = time.process_time(), time.perf_counter()
            results[name] = variants[name]()
            times[name]["cpu_s"].append(time.process_time() - cpu)
            times[name]["wall_s"].append(time.perf_counter() - wall)
            print(f"pair {pair} {name}: {times[name]['cpu_s'][-1]:.1f} CPU-s, {times[name]['wall_s'][-1]:.1f} s")
    cpu = {name: min(t["cpu_s"]) for name, t in times.items()}
    per_training = {name: c / args.batches * THESIS_BATCHES / len(members) for name, c in cpu.items()}
    largest_change = {
        name: max(abs(results[name][m]["r_m"] - results["grouped"][m]["r_m"]) for m in members) for name in results
    }
    out = {
        "arch": args.arch,
        "n": 2,
        "d_e": 4,
        "d_z": list(D_Z),
        "repetitions": len(SEEDS),
        "members": len(members),
        "batches": args.batches,
        "pairs": args.pairs,
        "baseline_revision": args.baseline,
        "times": times,
        "min_cpu_s": cpu,
        "cpu_ratio_one_at_a_time_over_grouped": cpu["one_at_a_time"] / cpu["grouped"],
        **({"cpu_ratio_baseline_over_grouped": cpu["baseline"] / cpu["grouped"]} if args.baseline else {}),
        "one_training_cpu_s_at_2500_batches": per_training,
        "fig_3_4_cpu_min_at_2500_batches": {n: t * FIG_3_4_TRAININGS / 60 for n, t in per_training.items()},
        "largest_r_m_difference_from_grouped": largest_change,
        "torch": torch.__version__,
        "threads": 1,
        "note": "min over pairs; the machine is shared, so compare ratios, not absolute times",
    }
    name = args.name or f"speed_{args.arch}_de4_{args.batches}b"
    path = ROOT / "bench" / "results" / "ch3_speed" / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps({k: out[k] for k in ("min_cpu_s", "one_training_cpu_s_at_2500_batches")}, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
