"""Where one Fig. 3.4 job's time goes (architecture A or C, n = 2, d_e = 4, d_z in {1, 4, 8, 16, 32, 64}, 3
repetitions, the thesis's shapes): CPU seconds per phase (the predictors' fit for C, the autoencoder's, the
readouts', and evaluation on whole sets), and, from torch's profiler, the share of each kind of op (GEMMs, Adam,
batch gathers, element-wise) and what is left to Python. A short slice of the thesis's 2500 batches, on one
thread. Run on demand:

    .venv/bin/python bench/speed/ch3_profile.py [--batches 50] [--arch A]

writes bench/results/ch3_speed/profile_<arch>_<batches>b.json.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402, F401

import torch  # noqa: E402
from torch.profiler import ProfilerActivity, profile  # noqa: E402

from components import registry  # noqa: E402
from components.encoders import training  # noqa: E402
from components.encoders.synthetic import synthetic  # noqa: E402

D_Z, SEEDS = (1, 4, 8, 16, 32, 64), (0, 1, 2)
OP_KINDS = {  # aten op -> what it is in a training step
    "aten::baddbmm": "gemm",
    "aten::bmm": "gemm",
    "aten::_fused_adam_": "adam",
    "aten::index_select": "batch gather",
    "aten::randint": "batch gather",
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--batches", type=int, default=50)
    parser.add_argument("--arch", default="A", choices=["A", "B", "C"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    spec = synthetic(n=2, d_m=4, d_e=4)
    for seed in SEEDS:
        spec.sample(seed)
    architecture = registry.get("encoder_arch", args.arch).factory()
    phases = collections.defaultdict(float)
    fit, apply = training.fit, training._apply
    fits = iter(["predictors", "autoencoder", "readouts"] if architecture.cross_modal else ["autoencoder", "readouts"])

    def timed_fit(*a, **k):  # the module's own fit, timed by phase
        started = time.process_time()
        fit(*a, **k)
        phases[f"fit {next(fits)}"] += time.process_time() - started

    def timed_apply(*a, **k):
        started = time.process_time()
        out = apply(*a, **k)
        phases["evaluation"] += time.process_time() - started
        return out

    training.fit, training._apply = timed_fit, timed_apply
    schedule = training.adam(batches=args.batches)
    started = time.process_time()
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        training.train_and_read_out(spec, architecture, SEEDS, D_Z, schedule)
    total = time.process_time() - started
    training.fit, training._apply = fit, apply
    by_kind = collections.defaultdict(float)
    for event in prof.key_averages():
        by_kind[OP_KINDS.get(event.key, "element-wise and other aten ops")] += event.self_cpu_time_total
    profiled = sum(by_kind.values())
    out = {
        "arch": args.arch,
        "batches": args.batches,
        "members": len(SEEDS) * len(D_Z),
        "cpu_s_total": total,
        "cpu_s_by_phase": dict(phases) | {"other": total - sum(phases.values())},
        "share_of_aten_self_time": {k: v / profiled for k, v in sorted(by_kind.items(), key=lambda kv: -kv[1])},
        "note": "the profiler's op times include its own overhead and the shared machine's contention; shares only",
    }
    path = ROOT / "bench" / "results" / "ch3_speed" / f"profile_{args.arch}_{args.batches}b.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
