"""Why a trained arm_buttons agent does or does not press: its greedy behaviour and its critic's view of presses.

    .venv/bin/python bench/diagnostics/policy_diagnostics.py runs/local-budget/<run key> [...] [--rounds 2]
        [--out bench/results/policy_diagnostics.json]

For each run directory (its final agent, or its last checkpoint if it has not finished):
- greedy episodes: success, toggles, the fraction of action components at the tanh limits (|a| >= 0.99),
  the policy's output pre-activations and the mean tanh derivative there, the mean joint speed (fraction of
  each joint's limit) and the fraction of steps with a joint at the end of its range. A saturated policy drives the
  arm into its joint limits and then holds it there, as still as a zero policy.
- exploring episodes (the training behaviour): the step critic's mean value (over the twins) of the steps that
  made a right toggle (reward about +1), a wrong one (about -1) or none, and Q(greedy action) - Q(zero action) in
  the greedy episodes' states. A critic that values right presses above the rest has seen what pressing is worth.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from platform.build import build_agent, build_env  # noqa: E402
from platform.train import CHECKPOINT, run_episodes  # noqa: E402

import torch  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from components.agents.common import inputs  # noqa: E402


def load_agent(run_dir: Path, seed: int):
    cfg = OmegaConf.load(run_dir / "config.yaml")
    env = build_env(cfg, seed=seed)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    agent.seed(seed)
    final = run_dir / "final_agent.pt"
    if final.exists():
        agent.load_state_dict(torch.load(final, weights_only=False))
        source = "final_agent.pt"
    else:
        state = torch.load(run_dir / CHECKPOINT, weights_only=False)
        agent.load_state_dict(state["agent"])
        source = f"{CHECKPOINT} at {state['counters']['episodes']} episodes"
    return cfg, env, agent, source


@torch.no_grad()
def step_values(agent, observation, goal, action) -> torch.Tensor:
    """Mean of the twin step critics' Q(s, g, a) for [N, T] steps (H-TD3: its low-level critic)."""
    critic = agent.critic_low if hasattr(agent, "critic_low") else agent.critic
    return critic(inputs(observation, goal, action)).mean(0)


@torch.no_grad()
def output_preactivations(agent, observation, goal) -> torch.Tensor:
    """The policy's output layer before its tanh, at the given states: where tanh' = 1 - tanh^2 is about 0,
    the actor's gradient cannot move the action, whatever the critic says."""
    policy = agent.policy
    return policy.low[:-1](policy.high(inputs(observation, goal)))


def mean_statistic(runs: list, key: str) -> float:
    """Mean over rounds of one of run_episodes' episode statistics (every round has the same number of episodes)."""
    return sum(stats[key] for _, stats in runs) / len(runs)


def diagnose(run_dir: Path, rounds: int, seed: int) -> dict:
    cfg, env, agent, source = load_agent(run_dir, seed)
    result = {"run_dir": str(run_dir), "agent": cfg.agent.name, "n": cfg.agent.n, "weights": source}
    greedy = [run_episodes(env, agent, explore=False) for _ in range(rounds)]
    exploring = [run_episodes(env, agent, explore=True) for _ in range(rounds)]
    env.close()

    episodes = torch.cat([episode for episode, _ in greedy])
    action, observation = episodes["action"], episodes["observation"]
    joints = env.action_dim
    preactivation = output_preactivations(agent, observation, episodes["goal"])
    result["greedy"] = {
        "success": mean_statistic(greedy, "success"),
        "success_final": mean_statistic(greedy, "success_final"),
        "toggles_per_episode": mean_statistic(greedy, "toggles_per_episode"),
        "saturated_action_fraction": mean_statistic(greedy, "saturated_actions"),
        "mean_abs_action": action.abs().mean().item(),
        "mean_joint_speed": observation[..., joints : 2 * joints].abs().mean().item(),
        "steps_with_a_joint_at_its_limit": (observation[..., :joints].abs() >= 0.98).any(-1).float().mean().item(),
        "output_preactivation_mean_abs": preactivation.abs().mean().item(),
        "output_tanh_gradient_mean": (1 - torch.tanh(preactivation) ** 2).mean().item(),
        "q_greedy_minus_q_zero_action": (
            step_values(agent, observation, episodes["goal"], action)
            - step_values(agent, observation, episodes["goal"], torch.zeros_like(action))
        )
        .mean()
        .item(),
    }

    episodes = torch.cat([episode for episode, _ in exploring])
    q = step_values(agent, episodes["observation"], episodes["goal"], episodes["action"])
    reward = episodes["reward"]
    classes = {"right_toggle": reward > 0.5, "wrong_toggle": reward < -0.5, "no_toggle": reward.abs() <= 0.5}
    result["exploring"] = {
        "toggles_per_episode": mean_statistic(exploring, "toggles_per_episode"),
        **{f"steps_{name}": int(mask.sum()) for name, mask in classes.items()},
        **{f"mean_q_{name}": (q[mask].mean().item() if mask.any() else None) for name, mask in classes.items()},
    }
    return result


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("run_dirs", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=2, help="greedy and exploring episodes per world (40 worlds)")
    parser.add_argument("--seed", type=int, default=123, help="env and noise seed of the diagnostic episodes")
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "policy_diagnostics.json"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    report = {
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "command": " ".join(sys.argv),
        "runs": [diagnose(run_dir, args.rounds, args.seed) for run_dir in args.run_dirs],
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=1))
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
