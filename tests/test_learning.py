"""A learning test with teeth: TD3 `default` on dm_control point_mass-easy beats a random policy by far.

Standard-TD3 options (preset=standard), 8 worlds, 100-step episodes with action repeat 2, and more critic
uses per item than the thesis's 8, so that about 9000 updates fit in a few minutes of CI time. Smaller
networks than the thesis's, for the same reason. Measured here: eval return ~80-90 after 256-288 episodes,
against ~0.7 for a uniform random policy (64 episodes).
"""

import json
import subprocess

import pytest
import torch
from tensordict import TensorDict

from components.registry import get
from conftest import ROOT

TASK = ["env=dmc", "env.task=point_mass-easy", "env.num_envs=8", "env.episode_steps=100", "env.action_repeat=2"]


def random_policy_return(episodes_per_world=2) -> float:
    env = get("env", "dmc").factory(task="point_mass-easy", num_envs=8, seed=123, action_repeat=2, episode_steps=100)
    generator = torch.Generator().manual_seed(0)
    total = 0.0
    for _ in range(episodes_per_world):
        env.reset()
        for _ in range(env.episode_steps):
            action = torch.rand(8, env.action_dim, generator=generator) * 2 - 1
            total += env.step(TensorDict(action=action, batch_size=[8]))["next", "reward"].sum().item()
    env.close()
    return total / (8 * episodes_per_world)


@pytest.mark.slow
@pytest.mark.e2e
def test_td3_default_learns_point_mass(tmp_path, cli):
    out = subprocess.run(
        cli(
            *TASK,
            "agent=td3",
            "preset=standard",
            "target=one_step",
            "exploration.p_explore=1.0",
            "agent.critic_uses_per_item=64",
            "agent.bottleneck=64",
            "network.policy_hidden_high=[64]",
            "network.policy_hidden_low=[64]",
            "network.critic_hidden=[256,256]",
            "budget.episodes=288",
            "budget.eval_every_rounds=4",
            "progress=false",
            "threads=1",  # on the suite's busy cores a second intra-op thread only waits (tests/conftest.py SMOKE)
            "seed=0",
        ),
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    (run_dir,) = (tmp_path / "runs" / "hrl-platform").iterdir()
    returns = [
        r["metrics"]["eval/return"]
        for r in map(json.loads, (run_dir / "metrics.jsonl").read_text().splitlines())
        if "eval/return" in r["metrics"]
    ]
    baseline = random_policy_return()
    print(f"eval returns {[round(r, 1) for r in returns]}, random policy {baseline:.2f}")
    assert returns[0] < 10  # the untrained policy is no better than chance
    assert max(returns[-3:]) > max(30.0, 10 * baseline)
