"""preset=reference is TD3 (Fujimoto et al. 2018): two updates of the platform's agent, built by build_agent from the
real composed config, equal a TD3 update written out below in plain PyTorch, on the same data and weights.

The hand-written update follows the TD3 paper's algorithm and its authors' code: MSE critics (summed over the two) on
y = r + gamma * min_j Q'_j(s', clip(pi'(s') + clip(N(0, 0.2), -0.5, 0.5), -1, 1)), every step; on the delay step
the actor loss -Q1(s, pi(s)) averaged over the batch and the soft target updates (tau 0.005). Episodes end by time
limit only, so every step bootstraps. The state given to the networks is (observation, goal).
"""

import copy
from platform.build import build_agent

import pytest
import torch
from tensordict import TensorDict
from torch import nn
from torch.nn import functional as F

from components.networks import EnsembleLinear, PlainPolicy
from conftest import compose_config

OBS, GOAL, ACTION = 4, 1, 2
STEPS, BATCH = 16, 8  # one episode of 16 steps: two batches of 8 items


composed = compose_config


def plain_copies(agent):
    """The agent's policy and its two critics as separate nn.Sequential networks with the same weights."""
    actor = nn.Sequential(
        nn.Linear(OBS + GOAL, 400), nn.ReLU(), nn.Linear(400, 300), nn.ReLU(), nn.Linear(300, ACTION), nn.Tanh()
    )
    mine = [m for m in agent.policy.modules() if isinstance(m, nn.Linear)]
    for theirs, ours in zip([m for m in actor if isinstance(m, nn.Linear)], mine, strict=True):
        theirs.load_state_dict(ours.state_dict())
    critics = []
    for j in range(2):
        critic = nn.Sequential(
            nn.Linear(OBS + GOAL + ACTION, 400), nn.ReLU(), nn.Linear(400, 300), nn.ReLU(), nn.Linear(300, 1)
        )
        with torch.no_grad():
            for theirs, ours in zip([m for m in critic if isinstance(m, nn.Linear)], agent.critic.layers, strict=True):
                theirs.weight.copy_(ours.weight[j].T)
                theirs.bias.copy_(ours.bias[j, 0])
        critics.append(critic)
    return actor, critics


def td3_update(nets, optimizers, s, a, r, s2, noise, train_actor, gamma=0.99, tau=0.005):
    """TD3 (Fujimoto et al. 2018, Algorithm 1), one iteration."""
    actor, (q1, q2), actor_t, (q1_t, q2_t) = nets
    actor_opt, critic_opt = optimizers
    with torch.no_grad():
        next_action = (actor_t(s2) + noise.clamp(-0.5, 0.5)).clamp(-1.0, 1.0)
        next_sa = torch.cat([s2, next_action], -1)
        y = r + gamma * torch.min(q1_t(next_sa), q2_t(next_sa))
    sa = torch.cat([s, a], -1)
    critic_loss = F.mse_loss(q1(sa), y) + F.mse_loss(q2(sa), y)
    critic_opt.zero_grad()
    critic_loss.backward()
    critic_opt.step()
    losses = {"critic_loss": critic_loss.item()}
    if train_actor:
        actor_loss = -q1(torch.cat([s, actor(s)], -1)).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        losses["actor_loss"] = actor_loss.item()
        with torch.no_grad():
            for net, target in ((q1, q1_t), (q2, q2_t), (actor, actor_t)):
                for p, p_t in zip(net.parameters(), target.parameters()):
                    p_t.copy_(tau * p + (1 - tau) * p_t)
    return losses


def episode():
    g = torch.Generator().manual_seed(7)
    states = torch.randn(1, STEPS + 1, OBS, generator=g)
    return TensorDict(
        {
            "observation": states[:, :-1],
            "next_observation": states[:, 1:],
            "action": torch.rand(1, STEPS, ACTION, generator=g) * 2 - 1,
            "reward": torch.randn(1, STEPS, generator=g),
            "goal": torch.ones(1, STEPS, GOAL),
            "explored": torch.ones(1, STEPS, dtype=torch.bool),
            "on_z": torch.zeros(1, STEPS, dtype=torch.bool),
            "noise_norm": torch.full((1, STEPS), 0.1),
            "z": torch.zeros(1, STEPS, 300),
        },
        batch_size=[1, STEPS],
    )


def assert_same(module_params, plain_params):
    for ours, theirs in zip(module_params, plain_params, strict=True):
        assert torch.allclose(ours, theirs, atol=1e-6, rtol=0), (ours - theirs).abs().max()


def critic_params(ensemble, j):
    return [t for layer in ensemble.layers for t in (layer.weight[j].T, layer.bias[j, 0])]


def test_the_reference_preset_composes_td3():
    cfg = composed("preset=reference")
    assert (cfg.network.name, cfg.network.policy_hidden, cfg.network.critic_hidden, cfg.network.init) == (
        "plain",
        [400, 300],
        [400, 300],
        "torch_default",
    )
    assert (cfg.target.name, cfg.target.timing, cfg.buffer.name) == ("one_step", "sample", "uniform")
    assert (cfg.exploration.p_explore, cfg.exploration.action_std, cfg.exploration.noise) == (1.0, 0.1, "normal")
    a = cfg.agent
    assert (
        a.gamma,
        a.tau,
        a.target_smoothing_std,
        a.target_smoothing_noise,
        a.target_smoothing_clip,
        a.clip_smoothed_action,
    ) == (0.99, 0.005, 0.2, "clipped_normal", 0.5, True)
    assert (a.actor_schedule, a.target_update, a.actor_critics, a.actor_loss_reduction, a.critic_loss, a.optimizer) == (
        "td3_policy_delay",
        "actor_steps",
        "q1",
        "mean",
        "mse",
        "torch_adam",
    )
    assert (a.schedule, a.update_every_steps, a.random_warmup_steps, a.actor_first_round) == ("interleaved", 1, 250, 0)
    # At least everything preset=standard sets.
    standard = composed("preset=standard")
    for group in ("target", "agent"):
        for key in (
            ("alpha", "flag", "timing")
            if group == "target"
            else ("actor_first_round", "actor_loss_reduction", "optimizer", "clip_smoothed_action")
        ):
            assert cfg[group][key] == standard[group][key], (group, key)


def test_reference_updates_equal_a_hand_written_td3(float64):
    # in float32, Adam's first step lr * g / (|g| + eps) turns the last-bit differences of two ways of summing a
    # gradient into differences near 1e-5 wherever |g| is near eps
    cfg = composed("preset=reference")
    torch.manual_seed(0)
    agent = build_agent(cfg, OBS, GOAL, ACTION)
    agent.seed(0)
    assert isinstance(agent.policy, PlainPolicy) and isinstance(agent.critic.layers[0], EnsembleLinear)
    # policy delay 2, counted as TD3's code does: iteration 1 (0-based 0) trains the critic only
    assert [agent.trains_actor(0, i) for i in range(4)] == [False, True, False, True]
    with torch.no_grad():  # actions near +-0.9, so that the smoothed target actions get clipped at +-1 too
        for policy in (agent.policy, agent.policy_target):
            policy.low[0].bias.copy_(torch.tensor([1.5, -1.5]))
    actor, critics = plain_copies(agent)
    initial = [copy.deepcopy(actor), copy.deepcopy(critics[0])]
    nets = (actor, critics, copy.deepcopy(actor), [copy.deepcopy(c) for c in critics])
    optimizers = (
        torch.optim.Adam(actor.parameters(), lr=1e-3),
        torch.optim.Adam([p for c in critics for p in c.parameters()], lr=1e-3),
    )

    ep = episode()
    items = agent.make_items(ep)
    state = torch.cat([ep["observation"][0], ep["goal"][0]], -1)
    next_state = torch.cat([ep["next_observation"][0], ep["goal"][0]], -1)
    # Fujimoto's order: a critic-only iteration, then the delay step (critic, actor, targets).
    for step in range(2):
        train_actor = agent.trains_actor(0, step)
        rows = slice(step * BATCH, (step + 1) * BATCH)
        noise_state = agent.smoothing_generator.get_state()
        ours = agent.update(items[rows], train_actor=train_actor)
        generator = torch.Generator()
        generator.set_state(noise_state)
        noise = torch.randn(BATCH, ACTION, generator=generator) * 0.2
        theirs = td3_update(
            nets,
            optimizers,
            state[rows],
            ep["action"][0, rows],
            ep["reward"][0, rows, None],
            next_state[rows],
            noise,
            train_actor,
        )
        assert set(ours) == {*theirs, "mean_q"}
        for key in theirs:
            assert ours[key] == pytest.approx(theirs[key], abs=1e-6), key

        assert_same(agent.policy.parameters(), actor.parameters())
        assert_same(agent.policy_target.parameters(), nets[2].parameters())
        for j in range(2):
            assert_same(critic_params(agent.critic, j), critics[j].parameters())
            assert_same(critic_params(agent.critic_target, j), nets[3][j].parameters())
    # The updates moved the networks and their targets, so the comparisons above could fail.
    for moved, start in (
        (actor, initial[0]),
        (nets[2], initial[0]),
        (critics[0], initial[1]),
        (nets[3][0], initial[1]),
    ):
        assert not torch.allclose(moved[0].weight, start[0].weight, atol=1e-6)
