"""K seeds in one process (`seeds_per_process=K`): updates/s of K stacked learners against the same K learners
updated one after another, interleaved in one process, at the thesis's shapes (batch 256, critics 4 x 500, the
mlp policy), for `default` and AS n = 5, in fp32 and bf16 (`precision`); env steps/s of K x 40 worlds collecting
in lock-step on the process's one MuJoCo pool against one pool per run (A/B interleaved); and the GEMM-bound limit
of one update (its FLOPs from `torch.utils.flop_counter` over this CPU's measured GEMM rate, in that precision, at
the critic's layer size). Run on demand:

    .venv/bin/python bench/speed/stacked_speed.py [--k 1,2,4,10] [--threads 1,2] [--precision fp32,bf16] [--pairs 3]

Half the updates train the actor (the thesis's rate: every other round).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402
from platform.train import run_lockstep_episodes  # noqa: E402

import mujoco.rollout  # noqa: E402
import torch  # noqa: E402
from throughput import BUTTONS, OBSERVATION, composed_agent, thesis_items  # noqa: E402
from torch.utils.flop_counter import FlopCounterMode  # noqa: E402

from components.agents.stacked import StackedLearners  # noqa: E402
from components.envs.arm_buttons import physics  # noqa: E402
from components.registry import get  # noqa: E402

BATCH = 256
SHAPES = {"default": 1, "AS n=5": 5}


def learners(n_actions: int, k: int, precision: str) -> list:
    agents = []
    for seed in range(k):
        agent = composed_agent(n_actions, overrides=(f"precision={precision}",))
        torch.manual_seed(seed)  # distinct numbers per learner; the shapes are what is measured
        for p in agent.policy.parameters():
            p.data.add_(torch.randn_like(p) * 1e-3)
        agents.append(agent)
    return agents


def one_by_one(agents, batches, updates: int) -> float:
    started = time.perf_counter()
    for u in range(updates):
        for agent, batch in zip(agents, batches):
            agent.update(batch, train_actor=u % 2 == 1)
    return time.perf_counter() - started


def stacked(group: StackedLearners, batches, updates: int) -> float:
    started = time.perf_counter()
    for u in range(updates):
        group.update(batches, train_actor=u % 2 == 1)
    return time.perf_counter() - started


def update_flops(n_actions: int) -> float:
    """FLOPs of one update, the mean of a critic-only and a critic + actor update."""
    agent = composed_agent(n_actions)
    batch = thesis_items(BATCH, n_actions)
    total = 0
    for train_actor in (False, True):
        with FlopCounterMode(display=False) as counter:
            agent.update(batch.clone(), train_actor)
        total += counter.get_total_flops()
    return total / 2


DTYPES = {"fp32": torch.float32, "bf16": torch.bfloat16}


def gemm_rate(precision: str, repeats: int = 50) -> float:
    """FLOP/s of this CPU's matmul at the critic's hidden layer, [256, 500] x [500, 500], in `precision`."""
    a, b = torch.randn(BATCH, 500, dtype=DTYPES[precision]), torch.randn(500, 500, dtype=DTYPES[precision])
    for _ in range(5):
        a @ b
    started = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * BATCH * 500 * 500 * repeats / (time.perf_counter() - started)


def lockstep_runs(k: int, threads: int, pools: str) -> tuple[list, list]:
    """K runs' envs (40 worlds each) and agents; `pools`: "shared", the process's one MuJoCo pool (what runs use),
    or "one_per_run", a pool of `threads` threads for each run's worlds (the baseline, as before the pool was
    shared)."""
    make_pool = physics.thread_pool if pools == "shared" else (lambda n: mujoco.rollout.Rollout(nthread=n))
    original, physics.thread_pool = physics.thread_pool, make_pool
    try:
        envs = [get("env", "arm_buttons").factory(num_envs=40, seed=seed, num_threads=threads) for seed in range(k)]
    finally:
        physics.thread_pool = original
    agents = [composed_agent(1, envs[0].obs_dim, envs[0].goal_dim, envs[0].action_dim) for _ in range(k)]
    return envs, agents


def collection_speed(k: int, threads: int, pairs: int, episodes: int = 1) -> dict:
    """Env steps/s in total of K runs' exploring episodes in lock-step (`run_lockstep_episodes`), K x 40 worlds,
    on the shared pool and on one pool per run, A/B interleaved; the best of `pairs`."""
    runs = {pools: lockstep_runs(k, threads, pools) for pools in ("shared", "one_per_run")}
    seconds = {pools: [] for pools in runs}
    for envs, agents in runs.values():  # warm-up
        run_lockstep_episodes(envs, agents, explore=True)
    for _ in range(pairs):
        for pools, (envs, agents) in runs.items():
            started = time.perf_counter()
            for _ in range(episodes):
                run_lockstep_episodes(envs, agents, explore=True)
            seconds[pools].append(time.perf_counter() - started)
    steps = k * 40 * runs["shared"][0][0].episode_steps * episodes
    for envs, _ in runs.values():
        for env in envs:
            env.close()
    return {pools: steps / min(times) for pools, times in seconds.items()} | {"seconds": seconds}


def measure(n_actions: int, k: int, precision: str, updates: int, pairs: int) -> dict:
    batches = [thesis_items(BATCH, n_actions) for _ in range(k)]
    alone = learners(n_actions, k, precision)
    group = StackedLearners(learners(n_actions, k, precision))
    one_by_one(alone, batches, 2), stacked(group, batches, 2)  # warm-up
    times = {"one_by_one": [], "stacked": []}
    for _ in range(pairs):  # A/B interleaved: both see the same machine load
        times["one_by_one"].append(one_by_one(alone, batches, updates))
        times["stacked"].append(stacked(group, batches, updates))
    best = {name: min(values) for name, values in times.items()}
    return {
        "k": k,
        "updates_per_s_per_seed": {name: updates / t for name, t in best.items()},
        "updates_per_s_total": {name: k * updates / t for name, t in best.items()},
        "stacked_over_one_by_one_time": best["stacked"] / best["one_by_one"],
        "seconds": times,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--k", default="1,2,4,10")
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--precision", default="fp32,bf16")
    parser.add_argument("--updates", type=int, default=20)
    parser.add_argument("--pairs", type=int, default=3)
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "stacked_speed.json")
    args = parser.parse_args()
    results = {
        "command": "python bench/speed/stacked_speed.py " + " ".join(sys.argv[1:]),
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "cpu": platform.processor() or platform.machine(),
        "torch": torch.__version__,
        "batch": BATCH,
        "observation": OBSERVATION,
        "goal": BUTTONS,
        "by_threads": {},
    }
    ks = [int(k) for k in args.k.split(",")]
    for threads in [int(t) for t in args.threads.split(",")]:
        torch.set_num_threads(threads)
        per_threads = {"gemm_flops_per_s": {}, "shapes": {}}
        for precision in args.precision.split(","):
            gemm = per_threads["gemm_flops_per_s"][precision] = gemm_rate(precision)
            for shape, n_actions in SHAPES.items():
                flops = update_flops(n_actions)
                rows = []
                for k in ks:
                    row = measure(n_actions, k, precision, args.updates, args.pairs)
                    row["gemm_bound_updates_per_s_total"] = gemm / flops
                    row["fraction_of_gemm_bound"] = row["updates_per_s_total"]["stacked"] / (gemm / flops)
                    rows.append(row)
                    print(
                        f"threads {threads} {shape} {precision} K={k}: stacked "
                        f"{row['updates_per_s_total']['stacked']:.1f} updates/s in total, one by one "
                        f"{row['updates_per_s_total']['one_by_one']:.1f}; time ratio "
                        f"{row['stacked_over_one_by_one_time']:.3f}; {row['fraction_of_gemm_bound']:.0%} of the "
                        "GEMM bound",
                        flush=True,
                    )
                shape_rows = per_threads["shapes"].setdefault(shape, {"flops_per_update": flops, "by_precision": {}})
                shape_rows["by_precision"][precision] = rows
        per_threads["env_steps_per_s_total"] = {}
        for k in ks:
            per_threads["env_steps_per_s_total"][str(k)] = rates = collection_speed(k, threads, args.pairs)
            print(
                f"threads {threads} K={k}: {rates['shared']:.0f} env steps/s in total over {k} x 40 worlds on the "
                f"shared pool, {rates['one_per_run']:.0f} "
                "on one pool per run",
                flush=True,
            )
        results["by_threads"][str(threads)] = per_threads
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
