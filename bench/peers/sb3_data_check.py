"""Is it the data? One learner, trained on what the platform collects and on what SB3 collects, arm world.

    .venv/bin/python bench/peers/sb3_data_check.py [--seeds 0-7] [--updates 188]

Per seed, from the same initial weights (the platform's `preset=reference` agent; SB3's actor gets a copy): the
platform collects 3 rounds of 40 worlds (2 rounds of uniform-random warm-up, `agent.random_warmup_steps=300`, then
one with the initial policy and N(0, 0.1) noise), and SB3 collects its 120 one-world episodes the same way
(learning_starts 12000 env steps, no updates). Then the platform's learner, rebuilt from the same weights, makes the
first round's updates on each side's 18000 items with the same batch indices and smoothing noise, and the greedy
policy's dead-tanh fraction (float32 tanh exactly +-1) is measured on both sides' third-round states together and
in 40 greedy episodes (the platform's eval measure, the same starts for both).
The learners are the same (bench/peers/sb3_learner_check.py), so a difference here is the data's.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from platform.build import build_agent, build_env  # noqa: E402
from platform.sweep import compose_run  # noqa: E402
from platform.train import run_episodes  # noqa: E402

import torch  # noqa: E402
from tensordict import TensorDict, cat  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sb3 import PlatformWorld, sb3_model, seeds_from  # noqa: E402
from sb3_learner_check import copy_weights  # noqa: E402

CONFIG = ["preset=reference", "env=arm_buttons", "agent=td3", "target=one_step", "agent.schedule=rounds"]
WARMUP, ROUNDS, WORLDS, STEPS = 300, 3, 40, 150


def platform_data(cfg, seed: int):
    env = build_env(cfg, seed=seed)
    torch.manual_seed(seed)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    agent.seed(seed)
    episodes = [
        run_episodes(env, agent, explore=True, warmup_movements=max(0, WARMUP - r * STEPS))[0] for r in range(ROUNDS)
    ]
    env.close()
    return agent, cat(episodes, 0)  # [3 x 40 episodes, 150 steps]


def sb3_data(cfg, seed: int, agent, like: TensorDict) -> TensorDict:
    world = PlatformWorld(build_env(cfg, seed=seed))
    model = sb3_model(world, seed, learning_starts=WARMUP * WORLDS, train_freq=(WORLDS, "episode"), gradient_steps=0)
    copy_weights(agent, model)
    model.learn(total_timesteps=ROUNDS * WORLDS * STEPS)
    world.close()
    rb, items, obs_dim = model.replay_buffer, ROUNDS * WORLDS * STEPS, like["observation"].shape[-1]

    def steps(array):
        return torch.as_tensor(array[:items, 0]).reshape(ROUNDS * WORLDS, STEPS, -1)

    observation, next_observation = steps(rb.observations), steps(rb.next_observations)
    data = like.clone()  # the platform's layout; every field the 1-step items read is replaced
    data["observation"], data["goal"] = observation[..., :obs_dim], observation[..., obs_dim:]
    data["next_observation"] = next_observation[..., :obs_dim]
    data["action"], data["reward"] = steps(rb.actions), steps(rb.rewards)[..., 0]
    return data


def dead_fraction(agent, states: torch.Tensor, goals: torch.Tensor) -> float:
    with torch.no_grad():
        action = agent.act(states, goals, explore=False)["action"].float()
    return float((action.abs() == 1.0).float().mean())


def greedy_dead_fraction(cfg, seed: int, agent) -> float:
    """The platform's eval measure: 40 noiseless episodes (an env seeded apart, the same for both learners)."""
    env = build_env(cfg, seed=20_000 + seed)
    dead = run_episodes(env, agent, explore=False)[1]["dead_tanh_fraction"]
    env.close()
    return dead


def trained(cfg, seed: int, episodes: TensorDict, updates: int, dims):
    torch.manual_seed(seed)
    agent = build_agent(cfg, *dims)
    agent.seed(seed)
    items = agent.make_items(episodes)
    generator = torch.Generator().manual_seed(seed)
    for update in range(updates):
        index = torch.randint(0, len(items), (agent.batch_size,), generator=generator)
        agent.update(items[index], train_actor=agent.trains_actor(0, update))
    return agent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0-7", type=seeds_from)
    parser.add_argument("--updates", type=int, default=188)  # the first update round: 6000 items x 8 / 256
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = compose_run([*CONFIG, f"agent.random_warmup_steps={WARMUP}"])
    one_world = compose_run([*CONFIG, f"agent.random_warmup_steps={WARMUP}", "env.num_envs=1"])
    rows = []
    for seed in args.seeds:
        agent, ours = platform_data(cfg, seed)
        theirs = sb3_data(one_world, seed, agent, ours)
        last = slice((ROUNDS - 1) * WORLDS, None)  # the third round: the initial policy's episodes
        probe = cat([ours[last], theirs[last]], 0).flatten(0, 1)
        dims = (ours["observation"].shape[-1], ours["goal"].shape[-1], ours["action"].shape[-1])
        learners = [trained(cfg, seed, data, args.updates, dims) for data in (ours, theirs)]
        dead = [dead_fraction(agent, probe["observation"], probe["goal"]) for agent in learners]
        dead += [greedy_dead_fraction(cfg, seed, agent) for agent in learners]
        stats = [
            (float(data[last]["action"].abs().mean()), float(data["reward"].mean()), float(data[last]["reward"].mean()))
            for data in (ours, theirs)
        ]
        rows.append((seed, *dead))
        print(
            f"seed {seed}: dead after {args.updates} updates, on round-3 states / in greedy episodes: the platform's "
            f"data {dead[0]:.3f} / {dead[2]:.3f}, SB3's {dead[1]:.3f} / {dead[3]:.3f}; round-3 mean |action| "
            f"{stats[0][0]:.3f} / {stats[1][0]:.3f}, mean reward all {stats[0][1]:.4f} / {stats[1][1]:.4f}, "
            f"round 3 {stats[0][2]:.4f} / {stats[1][2]:.4f}",
            flush=True,
        )
    means = [statistics.mean(r[k] for r in rows) for k in range(1, 5)]
    print(
        f"mean dead fraction on round-3 states / in greedy episodes: the platform's data {means[0]:.3f} / "
        f"{means[2]:.3f}, SB3's {means[1]:.3f} / {means[3]:.3f} ({len(rows)} seeds)"
    )


if __name__ == "__main__":
    main()
