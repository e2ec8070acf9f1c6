"""A/B speed of this tree against a baseline commit, interleaved, as ratios (this machine is noisy).

    .venv/bin/python bench/speed/ab_speed.py --baseline e60455c [--pairs 4] [--reps 20]
        [--out bench/results/ab_speed.json]

Checks the baseline out into a temporary git worktree (with this tree's .venv), then alternates one timing process
in each tree, `--pairs` times. Each process times, with one torch thread, the minimum over `--reps` repetitions
(the minimum is what other jobs' load disturbs least) of: a critic update and a critic+actor update of the thesis's
`default` agent (n = 1) and a critic update of AS n = 5 on a batch of 256, the agent acting for 40 worlds (exploring
and greedy), one step of 40 arm-and-buttons worlds, and one whole exploring episode of 40 worlds. The result is
the per-operation ratio of speeds (baseline time / new time: above 1 is faster) from the minima over all pairs.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# Runs inside each tree (its own code on sys.path), through the API both trees share.
TIMER = r"""
import json, sys, time
from pathlib import Path
sys.path.insert(0, str(Path.cwd()))
import platform  # noqa: F401  (this tree's package, which keeps the stdlib API)
import torch
from hydra import compose, initialize_config_dir
from tensordict import TensorDict
from platform.build import build_agent
from platform.train import run_episodes
from components.registry import get

torch.set_num_threads(1)
reps = int(sys.argv[1])


def agent_of(n, obs=25, goal=4, act=7):
    with initialize_config_dir(config_dir=str(Path.cwd() / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["agent=td3", f"agent.n={n}"])
    torch.manual_seed(0)
    agent = build_agent(cfg, obs, goal, act)
    agent.seed(0)
    return agent


def fastest(fn, count):
    best = float("inf")
    for _ in range(count):
        started = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - started)
    return best


out = {}
for n, actor in ((1, False), (1, True), (5, False)):
    agent = agent_of(n)
    batch = TensorDict({"observation": torch.randn(256, n, 25), "action": torch.rand(256, n, 7) * 2 - 1,
                        "goal": torch.randint(0, 2, (256, 4)).float(), "target": torch.randn(256, n)}, [256])
    agent.update(batch, actor)
    out[f"update_n{n}{'_with_actor' if actor else ''}"] = fastest(lambda: agent.update(batch, actor), reps)
env = get("env", "arm_buttons").factory(num_envs=40, seed=0)
agent = agent_of(1, env.obs_dim, env.goal_dim, env.action_dim)
observation, goal = torch.randn(40, env.obs_dim), torch.ones(40, env.goal_dim)
out["act_exploring_40"] = fastest(lambda: agent.act(observation, goal, True), 10 * reps)
out["act_greedy_40"] = fastest(lambda: agent.act(observation, goal, False), 10 * reps)
env.reset()
action = torch.rand(40, env.action_dim) * 2 - 1
out["env_step_40"] = fastest(lambda: env.step(TensorDict(action=action, batch_size=[40])), 5 * reps)
out["episode_40"] = fastest(lambda: run_episodes(env, agent, explore=True), 3)
env.close()
print(json.dumps(out))
"""


def timed(tree: Path, reps: int) -> dict[str, float]:
    proc = subprocess.run(
        [str(ROOT / ".venv" / "bin" / "python"), "-c", TIMER, str(reps)],
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", required=True, help="the commit to compare against")
    parser.add_argument("--pairs", type=int, default=4)
    parser.add_argument("--reps", type=int, default=20)
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "ab_speed.json")
    args = parser.parse_args()
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout
    with tempfile.TemporaryDirectory() as scratch:
        baseline = Path(scratch) / "baseline"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(baseline), args.baseline], cwd=ROOT, check=True)
        (baseline / ".venv").symlink_to(ROOT / ".venv")
        try:
            runs = {"baseline": [], "new": []}
            for _ in range(args.pairs):
                runs["baseline"].append(timed(baseline, args.reps))
                runs["new"].append(timed(ROOT, args.reps))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(baseline)], cwd=ROOT, check=True)
    fastest = {side: {op: min(r[op] for r in rs) for op in rs[0]} for side, rs in runs.items()}
    result = {
        "command": f"bench/speed/ab_speed.py --baseline {args.baseline} --pairs {args.pairs} --reps {args.reps}",
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "baseline": args.baseline,
        "new": head.strip(),
        "speed_ratio_new_over_baseline": {op: fastest["baseline"][op] / fastest["new"][op] for op in fastest["new"]},
        "fastest_seconds": fastest,
        "runs": runs,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result["speed_ratio_new_over_baseline"], indent=1))


if __name__ == "__main__":
    main()
