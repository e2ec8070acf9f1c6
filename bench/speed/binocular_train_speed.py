"""Training speed of Chapter 5's online agent (platform/families/binocular_train.py) at the thesis's settings: 20
worlds, episodes of 10 iterations, batches of 200. Measures apart the acting (policy and world, per iteration of
the 20 worlds), one learner update, a whole episode with its update(s), and one evaluation of the test sets.
Run on demand, not in CI:

    .venv/bin/python bench/speed/binocular_train_speed.py [--episodes 3] [--stimuli 10] [--out FILE]

FILE defaults to bench/results/binocular_train_speed.json. One torch thread, as the runs use. The load average is
recorded beside the numbers: the machine is shared, and a loaded one gives lower numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402
from platform.config import compose_run  # noqa: E402
from platform.families.binocular_train import build_run, evaluate, make_eval_env, run_episode  # noqa: E402

import torch  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=3, help="episodes (each with one update) timed")
    parser.add_argument("--stimuli", type=int, default=10, help="stimuli of the timed evaluation")
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "binocular_train_speed.json"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = compose_run([f"evaluation.stimuli={args.stimuli}"], "binocular")
    env, agent, buffer, evaluation = build_run(cfg)
    result = {
        "host": platform.node(),
        "cores": os.cpu_count(),
        "load_average_before": os.getloadavg(),
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "setting": f"{env.num_envs} worlds x {env.spec.episode_steps} iterations, batch "
        f"{agent.learner.config.batch_size}, buffer {agent.learner.config.buffer_size}, 1 torch thread",
    }
    run_episode(env, agent.learner, buffer, updates=1)  # fills the buffer past a batch; warms the kernels up
    started = time.perf_counter()
    for _ in range(args.episodes):
        run_episode(env, agent.learner, buffer, updates=1)
    episode = (time.perf_counter() - started) / args.episodes
    started = time.perf_counter()
    for _ in range(args.episodes):
        agent.learner.update(buffer.sample(agent.learner.config.batch_size))
    update = (time.perf_counter() - started) / args.episodes
    result |= {
        "episode_with_one_update_s": episode,
        "update_s": update,
        "acting_iterations_per_s": env.spec.episode_steps / (episode - update),
        "training_iterations_per_s": env.spec.episode_steps / episode,
        "transitions_per_s": env.num_envs * env.spec.episode_steps / episode,
    }
    eval_env = make_eval_env(cfg, env, evaluation)
    started = time.perf_counter()
    evaluate(eval_env, agent.learner, evaluation, env.spec.episode_steps, whole=False)
    result[f"evaluation_{args.stimuli}_stimuli_s"] = time.perf_counter() - started
    result["load_average_after"] = os.getloadavg()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
