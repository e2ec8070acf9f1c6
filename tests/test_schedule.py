"""The training loop's schedules on the real world: when the learner steps, how often, and on which actions.

Hand counts: a smoke world batch is 4 envs; a `default` item is one control step, so after t control steps of
a round the buffer holds 4 t new items, and the replay ratio asks for ceil(8 * items / 256) critic steps.
"""

import math
from platform.build import build_agent, build_buffer, build_env
from platform.train import RoundUpdates, run_episodes, train_round

import pytest
import torch

from conftest import compose_config

SMOKE = ["budget=smoke", "progress=false", "threads=1"]


def composed(*overrides):
    return compose_config(*SMOKE, *overrides)


def parts(*overrides):
    cfg = composed(*overrides)
    torch.manual_seed(cfg.seed)
    env = build_env(cfg, seed=cfg.seed)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    agent.seed(cfg.seed)
    buffer = build_buffer(cfg)
    buffer.seed(cfg.seed + 3)
    return env, agent, buffer


def record_update_steps(agent, env) -> list[int]:
    """The env's control-step counter at every learner step."""
    steps, update = [], agent.update

    def recording(batch, train_actor):
        steps.append(env._t)
        return update(batch, train_actor)

    agent.update = recording
    return steps


@pytest.mark.parametrize("every", [1, 4])
def test_interleaved_schedule_steps_every_s_control_steps_at_the_replay_ratio(every):
    env, agent, buffer = parts(
        "preset=reference", "target=one_step", "agent.random_warmup_steps=0", f"agent.update_every_steps={every}"
    )
    assert agent.schedule == "interleaved" and agent.update_every_steps == every
    counters = {"items": 0, "updates": 0}
    steps = record_update_steps(agent, env)
    train_round([env], [agent], RoundUpdates([agent], [buffer], counters, learning_start_items=0), round_index=0)[0]
    expected = []  # by hand: after control step t (a multiple of S), the updates due for the 4 t items stored
    for t in range(every, env.episode_steps + 1, every):
        expected += [t] * (math.ceil(8 * 4 * t / 256) - len(expected))
    assert steps == expected
    assert counters == {"items": 4 * env.episode_steps, "updates": math.ceil(8 * 4 * env.episode_steps / 256)}
    env.close()


def test_rounds_schedule_steps_only_after_the_round():
    env, agent, buffer = parts("agent.actor_first_round=0")
    counters = {"items": 0, "updates": 0}
    steps = record_update_steps(agent, env)
    train_round([env], [agent], RoundUpdates([agent], [buffer], counters, learning_start_items=0), round_index=0)[0]
    assert steps == [env.episode_steps] * math.ceil(8 * 600 / 256)
    env.close()


def test_warmup_acts_uniformly_at_random_then_with_the_policy():
    env, agent, buffer = parts("preset=reference", "exploration.p_explore=0.0")
    warmup_movements = 10
    episode, _ = run_episodes(env, agent, explore=True, warmup_movements=warmup_movements)
    early, late = episode["action"][:, :warmup_movements], episode["action"][:, warmup_movements:]
    assert bool(episode["explored"][:, :warmup_movements].all()) and not bool(
        episode["explored"][:, warmup_movements:].any()
    )
    # uniform on [-1, 1]: mean |a| near 1/2 over 10 x 4 x 7 draws; the greedy policy's actions are small at
    # initialisation
    assert abs(early.abs().mean().item() - 0.5) < 0.1 and late.abs().mean().item() < 0.3
    env.close()


def test_warmup_items_do_not_count_towards_the_replay_ratio():
    env, agent, buffer = parts("preset=reference", "target=one_step", "agent.random_warmup_steps=100")
    counters = {"items": 0, "updates": 0}
    train_round([env], [agent], RoundUpdates([agent], [buffer], counters, learning_start_items=100 * 4), round_index=0)[
        0
    ]
    assert counters["updates"] == math.ceil(8 * 4 * (env.episode_steps - 100) / 256)
    env.close()


@pytest.mark.parametrize("actor_schedule", ["every_other_round", "every_other_update"])
def test_with_the_original_schedule_the_actor_takes_no_step_in_round_0(actor_schedule):
    env, agent, buffer = parts("agent.actor_first_round=1", f"agent.actor_schedule={actor_schedule}")
    policy_before = {k: v.clone() for k, v in agent.policy.state_dict().items()}
    critic_before = {k: v.clone() for k, v in agent.critic.state_dict().items()}
    counters = {"items": 0, "updates": 0}
    metrics = train_round(
        [env], [agent], RoundUpdates([agent], [buffer], counters, learning_start_items=0), round_index=0
    )[0]
    assert counters["updates"] > 0 and "train/actor_loss" not in metrics
    assert all(torch.equal(policy_before[k], v) for k, v in agent.policy.state_dict().items())
    assert not all(torch.equal(critic_before[k], v) for k, v in agent.critic.state_dict().items())
    metrics = train_round(
        [env], [agent], RoundUpdates([agent], [buffer], counters, learning_start_items=0), round_index=1
    )[0]
    assert "train/actor_loss" in metrics
    env.close()


def test_evaluation_reports_dead_tanh_outputs_and_pre_activations():
    env, agent, _ = parts()
    _, fresh = run_episodes(env, agent, explore=False)
    with torch.no_grad():  # push the output layer's pre-activations far past float32 tanh's exact +-1 (|x| > ~9.1)
        agent.policy.low[-2].bias.fill_(50.0)
    _, dead = run_episodes(env, agent, explore=False)
    assert fresh["dead_tanh_fraction"] == 0.0 and fresh["median_abs_pre_tanh"] < 1.0
    assert dead["dead_tanh_fraction"] == 1.0 and dead["median_abs_pre_tanh"] > 40.0
    env.close()
