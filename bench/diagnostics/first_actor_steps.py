"""Why the new default saturates: the first rounds of a run, seen from its actor steps.

    .venv/bin/python bench/diagnostics/first_actor_steps.py [--seeds 0-3] [--rounds 10] [-- overrides...]

Runs the training step itself (`platform.train.train_round`, the run's components from `build_run`) for the
first `--rounds` rounds of the saturation study's new default (sweeps/studies/saturation.yaml: thesis preset,
`default`, ada-step, arm_buttons) and records, at every actor step, on that step's batch:

- the critic's action-gradient: d(actor objective)/d(action) at a = pi(s), the direction the step pushes each
  action component. `sign_agreement` is, per action component, the share of the batch's states pushed the same
  way as the batch's mean push, averaged over the components (1.0: every state pushed the same way, 0.5: no
  common direction); `grad_norm` is the gradient's mean norm per state;
- the policy's output pre-activations on the batch's states before and after the step: their median |pre-tanh|,
  the share beyond 9 (where float32 tanh is exactly +-1 and the actor's gradient exactly zero), and their mean
  move along the pushing direction (per actor step; Adam moves each weight by about the learning rate);

and per round the exploring episodes' toggles and return (`train/*`, as a run logs them). Results:
`bench/results/first_actor_steps/` (`steps.json`, one record per actor step; `README.md`, the table per round).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
from platform.sweep import compose_run, load_sweep  # noqa: E402
from platform.train import RoundUpdates, build_run, train_round  # noqa: E402

import torch  # noqa: E402

from components.agents.losses import inputs  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "first_actor_steps"
DEAD = 9.0  # float32 tanh(x) == +-1 exactly for |x| > about 9.01


def composed(seed: int, overrides: list[str]):
    """The saturation study's new default (its first row), at this seed."""
    study = load_sweep("studies/saturation")
    default = [f"budget={study['budget']}", *study["rows"][0]["overrides"]]
    return compose_run([*default, f"seed={seed}", *overrides])


def pre_activations(agent, batch) -> torch.Tensor:
    """The greedy plan's output-layer pre-activations [B, n, A] at the batch's first states."""
    with torch.no_grad():
        return agent.act(batch["observation"][:, 0], batch["goal"], explore=False)["pre_tanh"]


def action_gradient(agent, batch) -> torch.Tensor:
    """-d(actor objective)/d(plan) [B, n, A] at plan = pi(s): the way the actor step pushes each action."""
    loss_module = agent.loss_module
    with torch.no_grad():
        plan = loss_module.actor_network(inputs(batch["observation"][:, 0], batch["goal"]))
    plan.requires_grad_(True)
    q = loss_module.qvalue_network(inputs(batch["observation"], batch["goal"], plan))
    (gradient,) = torch.autograd.grad(agent.config.actor_objective(q), plan)
    return -gradient


def step_record(agent, batch, update) -> tuple[dict, dict]:
    """One actor step's view (the push, the pre-activations before, the update itself, and after) and the
    update's own metrics. The push is read with the critic as it is before this update's critic step."""
    push = action_gradient(agent, batch)
    before = pre_activations(agent, batch)
    metrics = update(batch, True)
    after = pre_activations(agent, batch)
    direction = push.sign()
    mean_direction = push.mean(0, keepdim=True).sign()
    return {
        "grad_norm": push.flatten(1).norm(dim=1).mean().item(),
        "sign_agreement": (direction == mean_direction).float().mean().item(),
        "median_abs_pre_before": before.abs().median().item(),
        "median_abs_pre_after": after.abs().median().item(),
        "dead_share_after": (after.abs() > DEAD).float().mean().item(),
        "pre_move_along_push": ((after - before) * direction).mean().item(),
        "actor_loss": metrics["actor_loss"].item(),
    }, metrics


def run_seed(seed: int, rounds: int, overrides: list[str]) -> tuple[list[dict], list[dict]]:
    cfg = composed(seed, overrides)
    env, agent, buffer = build_run(cfg)
    counters = {"round": 0, "episodes": 0, "items": 0, "updates": 0, "evaluated_round": -1}
    steps, per_round = [], []
    update = agent.update
    round_index = 0

    def instrumented(batch, train_actor: bool):
        if not train_actor:
            return update(batch, train_actor)
        record, metrics = step_record(agent, batch, update)
        steps.append({"seed": seed, "round": round_index, "update": counters["updates"], **record})
        return metrics

    agent.update = instrumented  # the bench's view of each actor step; the step itself is the agent's
    warmup = math.ceil(agent.random_warmup_steps / agent.n_actions) * env.num_envs  # as run_lockstep counts it
    for round_index in range(rounds):
        learner = RoundUpdates([agent], [buffer], counters, warmup)
        (metrics,) = train_round([env], [agent], learner, round_index)
        counters["episodes"] += env.num_envs
        mine = [s for s in steps if s["round"] == round_index]
        per_round.append(
            {
                "seed": seed,
                "round": round_index,
                "episodes": counters["episodes"],
                "toggles_per_episode": metrics["train/toggles_per_episode"],
                "return": metrics["train/return"],
                "actor_steps": len(mine),
                **{
                    key: statistics.fmean(s[key] for s in mine) if mine else None
                    for key in ("sign_agreement", "grad_norm", "pre_move_along_push")
                },
                "median_abs_pre_start": mine[0]["median_abs_pre_before"] if mine else None,
                "median_abs_pre_end": mine[-1]["median_abs_pre_after"] if mine else None,
                "dead_share_end": mine[-1]["dead_share_after"] if mine else None,
            }
        )
        print(json.dumps(per_round[-1]), flush=True)
    env.close()
    return steps, per_round


def table(per_round: list[dict], command: str) -> str:
    def cell(value, form):
        return "-" if value is None else format(value, form)

    lines = [
        "# The first actor steps of the new default (why it saturates)",
        "",
        f"`{command}` on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} "
        "(`bench/diagnostics/first_actor_steps.py` says what each column is). Per seed and round: the exploring "
        "episodes' toggles and return, and over the round's "
        "actor steps the mean sign agreement of the critic's action-gradient, its mean norm, the mean move of the "
        "pre-activations along it per step, the median |pre-tanh| before the round's first actor step and after "
        f"its last, and the share beyond {DEAD:g} after its last.",
        "",
        "| seed | round | episodes | toggles/episode | return | actor steps | sign agreement | grad norm "
        "| pre move/step | median abs pre: start / end | dead share |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in per_round:
        lines.append(
            f"| {r['seed']} | {r['round']} | {r['episodes']} | {r['toggles_per_episode']:.3f} | {r['return']:.2f} "
            f"| {r['actor_steps']} | {cell(r['sign_agreement'], '.3f')} | {cell(r['grad_norm'], '.3g')} "
            f"| {cell(r['pre_move_along_push'], '.4f')} | {cell(r['median_abs_pre_start'], '.2f')} / "
            f"{cell(r['median_abs_pre_end'], '.2f')} "
            f"| {cell(r['dead_share_end'], '.3f')} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0-3")
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("overrides", nargs="*", help="after --: overrides on top of the new default")
    args = parser.parse_args()
    command = "python bench/diagnostics/first_actor_steps.py " + " ".join(sys.argv[1:])
    steps, per_round = [], []
    first, _, last = args.seeds.partition("-")
    for seed in range(int(first), int(last or first) + 1):
        seed_steps, seed_rounds = run_seed(seed, args.rounds, args.overrides)
        steps += seed_steps
        per_round += seed_rounds
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "steps.json").write_text(json.dumps({"command": command, "steps": steps, "rounds": per_round}))
    (args.out / "README.md").write_text(table(per_round, command))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
