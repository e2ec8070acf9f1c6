"""Whether a saturated policy can still recover: its actor gradient over everything it can train on.

    .venv/bin/python bench/diagnostics/dead_actor.py runs/<experiment>/<run key> [...]
        [--out bench/results/dead_actor.json]

For each run directory, from its last checkpoint (its agent and its replay buffer):
- the share of the buffer's states whose greedy plan has float32 tanh exactly +-1 in every component, and the
  smallest |pre-tanh| over the buffer: where every state is dead, the actor's gradient is exactly zero and no
  update can move it again (TD3's policy update passes through tanh'(pre-tanh) = 0);
- the norm of the actor loss's gradient over the whole buffer as one batch;
- the share of states where the critic's dQ1/da points away from the policy's action (it asks for the other
  side): a dead actor does not follow the critic, however the critic changes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from platform.build import build_agent, build_buffer, build_env  # noqa: E402
from platform.checkpoint import CHECKPOINT, load_checkpoint  # noqa: E402

import torch  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from components.agents.losses import inputs  # noqa: E402


def diagnose(run_dir: Path) -> dict:
    cfg = OmegaConf.load(run_dir / "config.yaml")
    env = build_env(cfg, seed=cfg.seed)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    buffer = build_buffer(cfg)
    counters = load_checkpoint(run_dir / CHECKPOINT, agent, buffer, env)
    env.close()
    items = buffer.storage.get(torch.arange(len(buffer)))
    with torch.no_grad():
        pre_tanh = agent.policy.pre_tanh(agent.policy.high(inputs(items["observation"][:, 0], items["goal"])))
    dead = (torch.tanh(pre_tanh).abs() == 1.0).flatten(1).all(1)
    actor_loss, _ = agent.loss_module.actor_loss(items)
    gradient = torch.autograd.grad(actor_loss, list(agent.policy.parameters()))
    action = torch.tanh(pre_tanh).detach().requires_grad_(True)
    q1 = agent.critic(inputs(items["observation"], items["goal"], action))[0]
    (dq_da,) = torch.autograd.grad(q1.sum(), action)
    return {
        "run": str(run_dir),
        "episodes": counters["episodes"],
        "updates": counters["updates"],
        "buffer_states": len(buffer),
        "dead_state_share": dead.float().mean().item(),
        "min_abs_pre_tanh": pre_tanh.abs().min().item(),
        "median_abs_pre_tanh": pre_tanh.abs().median().item(),
        "actor_gradient_norm": torch.sqrt(sum(g.square().sum() for g in gradient)).item(),
        "critic_asks_other_side_share": (dq_da * action.detach() < 0).float().mean().item(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "dead_actor.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    results = [diagnose(run) for run in args.runs]
    for result in results:
        print(json.dumps(result))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
