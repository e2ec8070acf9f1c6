"""SB3's TD3 learner and the platform's `preset=reference` learner, update by update, for many updates.

    .venv/bin/python bench/peers/sb3_learner_check.py [--updates 250] [--dtype float64|float32] [override ...]

From the same weights, on the same batches (drawn from one fixed set of items) and the same target smoothing
noise, it makes the platform's `agent.update` and SB3 2.9.2's `TD3.train(1)` side by side, with the arm world's
dimensions, and records after each update the largest difference of any parameter (policy, twin critics and their
targets) and of the losses. tests/test_reference_td3.py checks two updates against a hand-written TD3; this checks
SB3's own code, its policy-delay counter across calls included, over as many updates as the bridge's first rounds.
The table goes to bench/results/peer_td3/learner_check_<dtype>.md; with config overrides on the platform's side
(`agent.tau=0.006`, say: a check that the check can fail) it is only printed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from platform.build import build_agent, build_env  # noqa: E402
from platform.sweep import compose_run  # noqa: E402

import torch  # noqa: E402
from torch import nn  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT / "tests"))
from episodes import synthetic_episode  # noqa: E402
from sb3 import PlatformWorld, sb3_model  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "peer_td3"
WORLD = ["preset=reference", "env=arm_buttons", "agent=td3", "target=one_step", "env.num_envs=1"]
WORLDS, STEPS, BATCH = 40, 150, 256  # one round of the arm world: 6000 items
REPORT_AT = (1, 2, 10, 63, 100, 250, 500, 1000)


def linear_layers(module: nn.Module) -> list[nn.Linear]:
    return [m for m in module.modules() if isinstance(m, nn.Linear)]


def paired_parameters(agent, model) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """(platform tensor, SB3 parameter) for every weight and bias of the policy, the twin critics and their
    targets; the platform's critic layers hold both members ([2, in, out] weights), SB3's one nn.Linear each."""
    pairs = [
        (p, q)
        for ours, theirs in ((agent.policy, model.actor), (agent.policy_target, model.actor_target))
        for src, dst in zip(linear_layers(ours), linear_layers(theirs), strict=True)
        for p, q in ((src.weight, dst.weight), (src.bias, dst.bias))
    ]
    for ours, theirs in ((agent.critic, model.critic), (agent.critic_target, model.critic_target)):
        for j, q in enumerate(theirs.q_networks):
            for src, dst in zip(ours.layers, linear_layers(q), strict=True):
                pairs += [(src.weight[j].T, dst.weight), (src.bias[j, 0], dst.bias)]
    return pairs


@torch.no_grad()
def copy_weights(agent, model) -> None:
    """The platform's policy and critics (and targets) into SB3's actor and critics (and targets)."""
    for ours, theirs in paired_parameters(agent, model):
        theirs.copy_(ours)


def largest_difference(agent, model) -> float:
    return max((p - q).abs().max().item() for p, q in paired_parameters(agent, model))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--updates", type=int, default=250)
    parser.add_argument("--dtype", choices=["float64", "float32"], default="float64")
    parser.add_argument("overrides", nargs="*", help="config overrides on the platform's side only")
    args = parser.parse_args()
    torch.set_default_dtype(getattr(torch, args.dtype))
    torch.set_num_threads(1)

    from stable_baselines3.common import policies
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.type_aliases import ReplayBufferSamples

    if args.dtype == "float64":  # SB3 casts Box observations to float32 (`preprocess_obs`); keep them as given
        policies.preprocess_obs = lambda obs, space, normalize_images=True: obs
    cfg = compose_run([*WORLD, *args.overrides])
    world = PlatformWorld(build_env(cfg, seed=0))  # SB3 needs the spaces; the data below is fixed
    dims = (world.world.obs_dim, world.world.goal_dim, world.world.action_dim)
    torch.manual_seed(0)
    agent = build_agent(cfg, *dims)
    agent.seed(0)
    model = sb3_model(world, seed=0)
    model.policy.to(torch.get_default_dtype())
    model.set_logger(Logger(folder=None, output_formats=[]))
    copy_weights(agent, model)
    assert largest_difference(agent, model) == 0.0

    generator = torch.Generator().manual_seed(1)
    episode = synthetic_episode(torch.ones(WORLDS, STEPS, dtype=torch.bool), 1, dims, generator)
    episode = episode.to(torch.get_default_dtype())
    items = agent.make_items(episode)
    flat = episode.flatten(0, 1)  # the items' order: world by world
    assert torch.equal(items["observation"][:, 0], flat["observation"])
    state = torch.cat([flat["observation"], flat["goal"]], -1)
    next_state = torch.cat([flat["next_observation"], flat["goal"]], -1)

    rows, started = [], time.perf_counter()
    for update in range(args.updates):
        index = torch.randint(0, len(items), (BATCH,), generator=generator)
        noise_state = agent.smoothing_generator.get_state()
        ours = agent.update(items[index], train_actor=agent.trains_actor(0, update))
        sample = ReplayBufferSamples(
            state[index], flat["action"][index], next_state[index], torch.zeros(BATCH, 1), flat["reward"][index, None]
        )
        model.replay_buffer.sample = lambda batch_size, env=None, sample=sample: sample
        torch.set_rng_state(noise_state)  # SB3 draws its smoothing noise from torch's global generator
        model.train(gradient_steps=1, batch_size=BATCH)
        if update + 1 in REPORT_AT or update + 1 == args.updates:
            theirs = model.logger.name_to_value
            loss_gap = abs(ours["critic_loss"].item() - theirs["train/critic_loss"])
            rows.append((update + 1, "actor_loss" in ours, largest_difference(agent, model), loss_gap))
    wall = time.perf_counter() - started

    lines = [
        f"# SB3's TD3 learner beside `preset=reference`'s, update by update ({args.dtype})",
        "",
        "Built by `.venv/bin/python bench/peers/sb3_learner_check.py "
        f"{' '.join(['--updates', str(args.updates), '--dtype', args.dtype, *args.overrides])}` on "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} ({wall:.0f} s): the arm world's dimensions "
        f"(observation {dims[0]}, goal {dims[1]}, action {dims[2]}), {WORLDS * STEPS} fixed random items, batches "
        f"of {BATCH}, the same smoothing noise; SB3 2.9.2 `TD3.train(1)` per update, the platform's `agent.update`.",
        "",
        "| updates | this one trained the actor | largest parameter difference | critic loss difference |",
        "|---|---|---|---|",
        *(f"| {n} | {'yes' if actor else 'no'} | {gap:.2e} | {loss:.2e} |" for n, actor, gap, loss in rows),
    ]
    print("\n".join(lines))
    if not args.overrides:
        RESULTS.mkdir(parents=True, exist_ok=True)
        (RESULTS / f"learner_check_{args.dtype}.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
