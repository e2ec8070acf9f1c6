"""The GPU check: the update path (networks, targets, losses, optimisers, the replay buffer) on a CUDA device, on
synthetic episodes of the thesis world's shapes. It needs torch, tensordict, torchrl, omegaconf and hydra, no MuJoCo,
dm_control or MLflow, so it runs on a machine that has only torch (bench/gpu_wheels.txt carries the rest).

  (a) smoke: `device=cuda` agents and buffer built by the platform's factories from composed configs, a round of
      replay items stored and updated through the training loop's `RoundUpdates`, with the host syncs inside the
      update loop counted (torch.cuda.set_sync_debug_mode);
  (b) equivalence: 10 updates of the same agent on the CPU and on CUDA from the same initial parameters on the same
      fixed batches (stored targets, so no random draws), the largest relative difference of any parameter tensor;
  (b') resume: an agent's and its buffer's state saved and loaded on the device, then the same sampled updates
      from both, bitwise (what a resumed CUDA run needs); stack_size: seeds 0 and 1 stacked with K = 2 and
      K = 4 learners, bitwise the same or not;
  (c) speed: updates/s (batch 256, the actor on every other update) for `default` and AS n = 5 with the thesis
      networks (conf/network/mlp.yaml: policy 200-200-z-200-200, critics 4 x 500), fp32 and bf16: eager, with the
      losses under torch.compile, and as one replayed CUDA graph per update where that reproduces eager updates.

`--k` lists the numbers of seeds trained in one process (`seeds_per_process`: K learners stacked into one update,
components/agents/stacked.py); the speed table has a row per K. `--cpu` runs everything that does not need CUDA on
the CPU with small counts, to check the script. Results: OUT/gpu_check.json (bench/speed/gpu_check.sh).
"""

from __future__ import annotations

import argparse
import collections
import io
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402,F401
from platform.build import build_agent, build_buffer  # noqa: E402
from platform.train import RoundUpdates  # noqa: E402

import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from tensordict import TensorDict  # noqa: E402

sys.path.insert(0, str(ROOT / "tests"))
from episodes import synthetic_episode  # noqa: E402

from components.agents.stacked import StackedLearners  # noqa: E402

# The thesis world's shapes (components/envs/arm_buttons/model.py, which needs MuJoCo): 7 joints, their positions,
# velocities and forces plus the 4 switch states observed, a 4-switch goal, 150 control steps per episode.
JOINTS, BUTTONS, EPISODE_STEPS = 7, 4, 150
OBSERVATION, GOAL, ACTION = 3 * JOINTS + BUTTONS, BUTTONS, JOINTS
SHAPES = {"default": ["agent=td3"], "as_n5": ["agent=as"]}
PRECISIONS = ("fp32", "bf16")


def composed(*overrides: str):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def episodes(num_envs: int, n: int, generator: torch.Generator, d_z: int) -> TensorDict:
    """Synthetic episodes [num_envs, EPISODE_STEPS] as `platform.train.run_episodes` records them: random states
    and rewards, every other movement exploring (on the actions)."""
    explored = (torch.arange(EPISODE_STEPS // n) % 2 == 0).repeat(num_envs, 1)
    return synthetic_episode(explored, n, (OBSERVATION, GOAL, ACTION), generator, d_z=d_z)


def agent_and_buffer(overrides: list[str], device: str, seed: int = 0):
    cfg = composed(f"device={device}", *overrides)
    torch.manual_seed(seed)
    agent = build_agent(cfg, OBSERVATION, GOAL, ACTION)
    agent.seed(seed)
    buffer = build_buffer(cfg)
    buffer.seed(seed + 3)
    return cfg, agent, buffer


def synchronize(device: str) -> None:
    if device == "cuda":
        torch.cuda.synchronize()


def smoke(device: str, num_envs: int) -> dict:
    """(a) A round of the training loop's storing and updating on `device`, for every agent family."""
    results = {}
    for name, overrides in {**SHAPES, "htd3": ["agent=htd3"], "standard": ["preset=standard"]}.items():
        cfg, agent, buffer = agent_and_buffer([*overrides, "agent.critic_uses_per_item=1"], device)
        counters = {"items": 0, "updates": 0}
        learner = RoundUpdates([agent], [buffer], counters, learning_start_items=0)
        learner.store([episodes(num_envs, agent.n_actions, torch.Generator().manual_seed(0), cfg.agent.bottleneck)])
        learner.update(round_index=0)  # compiles nothing, allocates the optimiser states
        syncs = None
        if device == "cuda":
            learner.store([episodes(num_envs, agent.n_actions, torch.Generator().manual_seed(1), cfg.agent.bottleneck)])
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                torch.cuda.set_sync_debug_mode("warn")
                try:
                    learner.update(round_index=1)
                finally:
                    torch.cuda.set_sync_debug_mode("default")
            # where each synchronizing call was made (the Python line that called the operation)
            syncs = dict(collections.Counter(f"{Path(w.filename).name}:{w.lineno}" for w in caught))
        (means,) = learner.means()
        results[name] = {
            "updates": counters["updates"],
            "means": means,
            "finite": all(math.isfinite(v) for v in means.values()),
            "parameter_devices": sorted({str(p.device) for p in agent.policy.parameters()}),
            "buffer_device": str(buffer.storage.device),
            "host_syncs_in_update_loop": syncs,
        }
    return results


def parameters(agent) -> dict[str, torch.Tensor]:
    return {
        f"{name}.{key}": value.detach().cpu()
        for name in agent.MODULES
        if isinstance(getattr(agent, name), torch.nn.Module)
        for key, value in getattr(agent, name).state_dict().items()
    }


def equivalence(device: str, updates: int = 10) -> dict:
    """(b) The same updates on the CPU and on `device`: largest |a - b| / max|a| over the parameter tensors."""
    results = {}
    for name, overrides in {**SHAPES, "htd3": ["agent=htd3"]}.items():
        cfg, cpu_agent, _ = agent_and_buffer(overrides, "cpu")
        _, other, _ = agent_and_buffer(overrides, device)
        items = cpu_agent.make_items(
            episodes(8, cpu_agent.n_actions, torch.Generator().manual_seed(0), cfg.agent.bottleneck)
        )
        batch_size = cfg.agent.batch_size
        for step in range(updates):
            rows = torch.arange(step * batch_size, (step + 1) * batch_size) % len(items)
            cpu_agent.update(items[rows], train_actor=step % 2 == 1)
            other.update(items[rows].to(device), train_actor=step % 2 == 1)
        ours, theirs = parameters(cpu_agent), parameters(other)
        relative = {k: ((ours[k] - theirs[k]).abs().max() / ours[k].abs().max().clamp_min(1e-30)).item() for k in ours}
        worst = max(relative, key=relative.get)
        results[name] = {"updates": updates, "max_relative_difference": relative[worst], "where": worst}
    return results


def resume(device: str, updates: int = 4) -> dict:
    """(b') A checkpoint's round trip on `device`: the agent's and the buffer's state through torch.save and
    torch.load into fresh ones, then the same sampled updates on both; bitwise, as a resumed run must be."""
    results = {}
    for name, overrides in {**SHAPES, "htd3": ["agent=htd3"]}.items():
        cfg, agent, buffer = agent_and_buffer(overrides, device)
        buffer.extend(
            agent.make_items(episodes(8, agent.n_actions, torch.Generator().manual_seed(0), cfg.agent.bottleneck))
        )
        for step in range(updates):
            agent.update(buffer.sample(cfg.agent.batch_size), train_actor=step % 2 == 1)
        saved = io.BytesIO()
        torch.save({"agent": agent.state_dict(), "buffer": buffer.state_dict()}, saved)
        saved.seek(0)
        state = torch.load(saved, weights_only=False)
        _, restored, restored_buffer = agent_and_buffer(overrides, device, seed=1)
        restored.load_state_dict(state["agent"])
        restored_buffer.load_state_dict(state["buffer"])
        for step in range(updates):
            agent.update(buffer.sample(cfg.agent.batch_size), train_actor=step % 2 == 1)
            restored.update(restored_buffer.sample(cfg.agent.batch_size), train_actor=step % 2 == 1)
        ours, theirs = parameters(agent), parameters(restored)
        results[name] = {
            "bitwise": all(torch.equal(ours[k], theirs[k]) for k in ours),
            "buffer_device": str(restored_buffer.storage.device),
        }
    return results


def stack_size(device: str, updates: int = 6) -> dict:
    """(b'') Seeds 0 and 1 stacked with each other and with two more learners on `device`: whether their updates
    are bitwise the same (on the CPU they are: every slice of a batched matmul sums alike), so that a sweep may
    group a cell's seeds in jobs of any K >= 2."""
    results = {}
    for name, overrides in SHAPES.items():
        runs = {k: learners(tuple(overrides), device, k) for k in (2, 4)}
        equal = True
        for step in range(updates):
            metrics = {}
            for k, (cfg, _, buffers, _, update) in runs.items():
                metrics[k] = update([b.sample(cfg.agent.batch_size) for b in buffers], step % 2 == 1)
            equal &= all(
                torch.equal(two[key], four[key]) for two, four in zip(metrics[2], metrics[4][:2]) for key in two
            )
        for _, _, _, stack, _ in runs.values():
            stack.write_back()
        for two, four in zip(runs[2][1], runs[4][1][:2]):
            ours, theirs = parameters(two), parameters(four)
            equal &= all(torch.equal(ours[key], theirs[key]) for key in ours)
        results[name] = {"updates": updates, "bitwise": bool(equal)}
    return results


def compiled(updater) -> None:
    """The losses (forward and backward) under torch.compile, an agent's or a stack's vmapped ones; the optimisers'
    steps stay eager."""
    if isinstance(updater, StackedLearners):
        updater.losses = {name: torch.compile(loss) for name, loss in updater.losses.items()}
        return
    losses = updater.loss_module
    for name in ("value_loss", "actor_loss", "value_loss_high", "actor_loss_high"):
        if hasattr(losses, name):
            setattr(losses, name, torch.compile(getattr(losses, name)))


def graphed_update(update, batches: list[TensorDict], train_actor: bool):
    """One update of K learners (critic steps, actor steps, target updates) captured as a CUDA graph on static batch
    tensors; returns (replay, static batches). The optimisers must be capturable."""
    static = [batch.clone() for batch in batches]
    stream = torch.cuda.Stream()
    stream.wait_stream(torch.cuda.current_stream())
    with torch.cuda.stream(stream):
        for _ in range(3):  # warm-up on a side stream, as CUDA graph capture requires
            update(static, train_actor)
    torch.cuda.current_stream().wait_stream(stream)
    graph = torch.cuda.CUDAGraph()
    with torch.cuda.graph(graph):
        update(static, train_actor)
    return graph.replay, static


def capturable_adam(updater) -> None:
    """torch.optim.Adam(capturable=True) in place of each optimiser (an agent's, or a stack's over its stacked
    tensors): its step count lives on the device, so a graph replays it. (KerasAdam's bias-corrected step size is a
    host number, which a captured graph would freeze.)"""
    optimizers = (
        updater.optimizers
        if isinstance(updater, StackedLearners)
        else {name: getattr(updater, name) for name in updater.MODULES}
    )
    for name, optimizer in optimizers.items():
        if isinstance(optimizer, torch.optim.Optimizer):
            lr = optimizer.param_groups[0]["lr"]
            params = [p for group in optimizer.param_groups for p in group["params"]]
            replacement = torch.optim.Adam(params, lr=lr, capturable=True)
            if isinstance(updater, StackedLearners):
                updater.optimizers[name] = replacement
            else:
                setattr(updater, name, replacement)


def timed(step, device: str, count: int) -> float:
    synchronize(device)
    started = time.perf_counter()
    for i in range(count):
        step(i)
    synchronize(device)
    return count / (time.perf_counter() - started)


def learners(overrides: tuple[str, ...], device: str, k: int):
    """K learners of one config (seeds 0 .. K-1) with a filled buffer each, and their update of K batches: the
    agent's own for K = 1, the stacked one (`components.agents.stacked`, what `seeds_per_process=K` runs) above."""
    built = []
    for seed in range(k):
        cfg, agent, buffer = agent_and_buffer(list(overrides), device, seed)
        generator = torch.Generator().manual_seed(seed)
        buffer.extend(agent.make_items(episodes(40, agent.n_actions, generator, cfg.agent.bottleneck)))
        built.append((agent, buffer))
    agents, buffers = [a for a, _ in built], [b for _, b in built]
    if k == 1:
        return cfg, agents, buffers, agents[0], lambda batches, train_actor: agents[0].update(batches[0], train_actor)
    stack = StackedLearners(agents)
    return cfg, agents, buffers, stack, stack.update


def speed(device: str, modes: list[str], counts: tuple[int, int], ks: list[int], deadline: float) -> dict:
    """(c) updates/s per shape, precision, mode and K (in total: K learners' updates per second, and per seed); the
    actor trains on every other update."""
    warmup, count = counts
    results = {}
    # mode outermost: eager for every K first, then graphs, then the slow compilations, as the time budget allows
    for mode in modes:
        for name, overrides in SHAPES.items():
            for precision in PRECISIONS:
                for k in ks:
                    row = f"{name}/{precision}/{mode}/k{k}"
                    if time.monotonic() > deadline:
                        results[row] = {"skipped": "time budget spent"}
                        continue
                    optimizer = ["agent.optimizer=torch_adam"] if mode == "cuda_graph" else []
                    config = (*overrides, f"precision={precision}", *optimizer)
                    try:
                        results[row] = timed_updates(config, device, mode, k, warmup, count)
                    except Exception as error:  # one mode failing must not hide the others
                        results[row] = {"error": f"{type(error).__name__}: {str(error).splitlines()[0][:300]}"}
                    print(row, results[row], flush=True)
    return results


def timed_updates(config: tuple[str, ...], device: str, mode: str, k: int, warmup: int, count: int) -> dict:
    cfg, agents, buffers, updater, update = learners(config, device, k)
    batch_size = cfg.agent.batch_size
    if mode == "cuda_graph":
        return graph_speed(lambda: learners(config, device, k), batch_size, warmup, count, k)
    if mode == "compile":
        compiled(updater)

    def step(i: int) -> None:
        update([buffer.sample(batch_size) for buffer in buffers], i % 2 == 1)

    started = time.perf_counter()
    timed(step, device, warmup)
    warm_seconds = time.perf_counter() - started
    rate = timed(step, device, count)
    return {"updates_per_s": rate * k, "per_seed": rate, "warmup_s": warm_seconds}


def graph_speed(make, batch_size: int, warmup: int, count: int, k: int) -> dict:
    """Graphs of the critic-only and the critic+actor update of K learners, checked against the same updates taken
    eagerly by a second set built alike (the capture's warm-up updates included; a capture itself runs nothing)
    before they are timed on batches sampled from the device buffers."""
    started = time.perf_counter()
    _, agents, buffers, updater, update = make()
    _, eager_agents, _, eager_updater, eager_update = make()
    capturable_adam(updater)
    capturable_adam(eager_updater)
    replays = {}
    for train_actor in (False, True):
        batches = [buffer.sample(batch_size) for buffer in buffers]
        replays[train_actor] = graphed_update(update, batches, train_actor)
        for _ in range(3):
            eager_update(batches, train_actor)
    for i in range(6):
        batches = [buffer.sample(batch_size) for buffer in buffers]
        replay, static = replays[i % 2 == 1]
        for target, batch in zip(static, batches):
            target.update_(batch)
        replay()
        eager_update(batches, i % 2 == 1)
    torch.cuda.synchronize()
    difference = 0.0
    for eager, agent in zip(eager_agents, agents):
        ours, theirs = parameters(eager), parameters(agent)
        difference = max(
            difference,
            max(((ours[n] - theirs[n]).abs().max() / ours[n].abs().max().clamp_min(1e-30)).item() for n in ours),
        )
    capture_seconds = time.perf_counter() - started

    def step(i: int) -> None:
        replay, static = replays[i % 2 == 1]
        for target, buffer in zip(static, buffers):
            target.update_(buffer.sample(batch_size))
        replay()

    timed(step, "cuda", warmup)
    rate = timed(step, "cuda", count)
    return {
        "updates_per_s": rate * k,
        "per_seed": rate,
        "capture_and_check_s": capture_seconds,
        "optimizer": "torch.optim.Adam(capturable=True)",
        "max_relative_difference_to_eager_after_6_updates": difference,
        "reproduces_eager": difference < 1e-4,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cpu", action="store_true", help="check the script on the CPU with small counts")
    parser.add_argument("--k", default="1,4,10,20", help="seeds per process (seeds_per_process), comma-separated")
    parser.add_argument("--out", default=os.environ.get("OUT", str(ROOT / "bench" / "results")))
    parser.add_argument("--budget-s", type=float, default=420.0, help="skip speed rows once this many s have passed")
    parser.add_argument("--modes", default=None, help="speed modes, comma-separated (eager, compile, cuda_graph)")
    args = parser.parse_args()
    ks = [int(k) for k in args.k.split(",")]
    started = time.monotonic()
    device = "cpu" if args.cpu else "cuda"
    if device == "cuda" and not torch.cuda.is_available():
        parser.error("no CUDA device here; --cpu checks the script on the CPU")
    torch.set_num_threads(2 if args.cpu else 8)
    report: dict = {
        "device": torch.cuda.get_device_name() if device == "cuda" else "cpu",
        "torch": torch.__version__,
        "cuda": torch.version.cuda,
        "k": ks,
        "matmul_fp32_precision": torch.get_float32_matmul_precision(),
    }
    import tensordict
    import torchrl

    report.update(tensordict=tensordict.__version__, torchrl=torchrl.__version__)
    print(json.dumps(report), flush=True)
    sections = {
        "smoke": lambda: smoke(device, num_envs=4 if args.cpu else 40),
        # on the CPU: the CPU against itself, which checks the code path only
        "equivalence": lambda: equivalence(device, updates=10 if device == "cuda" else 2),
        "resume": lambda: resume(device),
        "stack_size": lambda: stack_size(device),
        "speed": lambda: speed(
            device,
            (args.modes or ("eager,compile" if args.cpu else "eager,cuda_graph,compile")).split(","),
            (2, 4) if args.cpu else (30, 200),
            ks,
            started + args.budget_s,
        ),
    }
    for name, section in sections.items():
        t0 = time.perf_counter()
        try:
            report[name] = section()
        except Exception as error:  # report and go on: the next section may still work
            report[name] = {"error": f"{type(error).__name__}: {str(error).splitlines()[0][:300]}"}
        report[f"{name}_s"] = time.perf_counter() - t0
        print(name, json.dumps(report[name])[:2000], flush=True)
    report["seconds"] = time.monotonic() - started
    report["imported_packages"] = sorted(
        {m.split(".")[0] for m in sys.modules if not m.startswith("_")} - set(sys.stdlib_module_names)
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / ("gpu_check_cpu.json" if args.cpu else "gpu_check.json")).write_text(json.dumps(report, indent=1))
    print(f"wrote {out}", flush=True)


if __name__ == "__main__":
    main()
