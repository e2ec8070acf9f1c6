"""What one Chapter 3 training costs, and whether training a job's (seed, d_z) networks as one group is faster
than one at a time (components/encoders/grouped.py). Both ways give the same numbers (tests/test_encoders.py).

    nice -n 19 .venv/bin/python bench/speed/ch3_speed.py [--batches 40] [--arch A] [--d-e 4] \
        [--out bench/results/ch3_speed/speed.json]

Times the whole job (data, predictors, autoencoder, readouts) both ways in one process, one thread, grouped
first and then one member at a time; the ratio is what a grid gains, the per-member time is its unit cost."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch

from components.encoders.architectures import cross_modality, joint_encoding, source_decoding
from components.encoders.synthetic import synthetic
from components.encoders.training import adam, train_and_read_out

ARCHS = {"A": joint_encoding, "B": source_decoding, "C": cross_modality}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--batches", type=int, default=40)
    parser.add_argument("--arch", default="A", choices=sorted(ARCHS))
    parser.add_argument("--d-e", type=int, default=4)
    parser.add_argument("--n", type=int, default=2)
    parser.add_argument("--d-z", default="1,2,4,8,12,16,24,32,40,48,64")
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--out", default="bench/results/ch3_speed/speed.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    spec = synthetic(n=args.n, d_e=args.d_e)
    members = [(s, int(d)) for s in range(args.repetitions) for d in args.d_z.split(",")]
    schedule = adam(batches=args.batches)
    arch = ARCHS[args.arch]()
    for seed in range(args.repetitions):
        spec.sample(seed)  # data generation is not what is compared (it is cached per process)
    train_and_read_out(spec, arch, [], [], adam(batches=2), members=members[:2])  # warm-up: first-call costs
    started, cpu = time.perf_counter(), time.process_time()
    train_and_read_out(spec, arch, [], [], schedule, members=members)
    grouped, grouped_cpu = time.perf_counter() - started, time.process_time() - cpu
    started, cpu = time.perf_counter(), time.process_time()
    for member in members:
        train_and_read_out(spec, arch, [], [], schedule, members=[member])
    single, single_cpu = time.perf_counter() - started, time.process_time() - cpu
    result = {
        "arch": args.arch,
        "n": args.n,
        "d_e": args.d_e,
        "batches": args.batches,
        "members": len(members),
        "grouped_wall_s": grouped,
        "one_at_a_time_wall_s": single,
        "grouped_cpu_s": grouped_cpu,
        "one_at_a_time_cpu_s": single_cpu,
        "speedup_cpu": single_cpu / grouped_cpu,
        "one_training_cpu_s_at_2500_batches_one_at_a_time": single_cpu / len(members) * 2500 / args.batches,
        "one_training_cpu_s_at_2500_batches_grouped": grouped_cpu / len(members) * 2500 / args.batches,
        "note": "one training = predictors (C), autoencoder and readouts of one (seed, d_z); data generation excluded",
    }
    print(json.dumps(result, indent=1))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
