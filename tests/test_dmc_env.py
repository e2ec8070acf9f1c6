"""DMCBatchEnv: specs, seeding, action scaling, time limits, action repeat, random-policy baselines."""

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

# dm_control through the env module, which sets MUJOCO_GL=egl before dm_control picks its GL backend
from components.envs.dmc import DMCBatchEnv, make_dmc, suite


def random_actions(env: DMCBatchEnv, steps: int, seed: int = 0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.rand(steps, env.num_envs, env.action_dim, generator=g) * 2 - 1


def run(env: DMCBatchEnv, actions: torch.Tensor):
    """Reset, apply the given actions, return stacked (observation, reward) of each step."""
    td = env.reset()
    obs, rew = [td["observation"]], []
    for a in actions:
        td["action"] = a
        nxt = env.step(td)["next"]
        obs.append(nxt["observation"])
        rew.append(nxt["reward"])
        td = nxt
    return torch.stack(obs), torch.stack(rew)


def mean_random_return(task: str, episode_steps: int, action_repeat: int = 1, n: int = 8, episodes: int = 2):
    env = DMCBatchEnv(task, num_envs=n, seed=0, action_repeat=action_repeat, episode_steps=episode_steps)
    returns = [run(env, random_actions(env, episode_steps, seed=ep))[1].sum(0) for ep in range(episodes)]
    env.close()
    return torch.cat(returns).mean().item()


def test_specs_and_interface():
    env = DMCBatchEnv("point_mass-easy", num_envs=3, seed=0)
    check_env_specs(env)
    check_env_specs(env, seed=1, break_when_any_done="both")
    assert (env.num_envs, env.obs_dim, env.goal_dim, env.action_dim) == (3, 4, 0, 2)
    assert env.episode_steps == 1000 and env.control_period == pytest.approx(0.02)
    td = env.reset()
    assert td["observation"].shape == (3, 4) and td["observation"].dtype == torch.float32
    assert td["goal"].shape == (3, 0) and td["goal"].dtype == torch.float32
    assert td["success"].dtype == torch.bool and not td["success"].any()
    assert td["toggles"].shape == (3, 1) and not td["toggles"].any()
    td["action"] = env.action_spec.rand()
    nxt = env.step(td)["next"]
    assert nxt["reward"].shape == (3, 1) and nxt["reward"].dtype == torch.float32
    for key in ("done", "terminated", "truncated"):
        assert nxt[key].shape == (3, 1) and nxt[key].dtype == torch.bool


def test_observation_is_flattened_dm_control_observation():
    env = DMCBatchEnv("reacher-easy", num_envs=2, seed=5)
    ref = suite.load("reacher", "easy", task_kwargs={"random": 6})  # world 1 uses seed + 1
    obs = ref.reset().observation
    flat = np.concatenate([obs[k].ravel() for k in ("position", "to_target", "velocity")])
    torch.testing.assert_close(env.reset()["observation"][1], torch.tensor(flat, dtype=torch.float32))


def test_determinism_and_set_seed():
    a, b = DMCBatchEnv("point_mass-easy", 4, seed=7), DMCBatchEnv("point_mass-easy", 4, seed=7)
    actions = random_actions(a, 30)
    obs_a, rew_a = run(a, actions)
    obs_b, rew_b = run(b, actions)
    assert torch.equal(obs_a, obs_b) and torch.equal(rew_a, rew_b)
    obs_p, rew_p = run(DMCBatchEnv("point_mass-easy", 4, seed=7, num_threads=2), actions)  # thread pool path
    assert torch.equal(obs_p, obs_a) and torch.equal(rew_p, rew_a)
    assert not torch.equal(obs_a[0, 0], obs_a[0, 1]), "worlds must get different seeds"
    c = DMCBatchEnv("point_mass-easy", 4, seed=0)
    assert not torch.equal(run(c, actions)[0], obs_a)
    c.set_seed(7)
    obs_c, rew_c = run(c, actions)
    assert torch.equal(obs_c, obs_a) and torch.equal(rew_c, rew_a)


def test_action_scaling_to_bounds():
    env = DMCBatchEnv("quadruped-walk", num_envs=1, episode_steps=10)  # asymmetric bounds
    spec = env._envs[0].action_spec()
    assert not np.allclose(spec.minimum, -1) or not np.allclose(spec.maximum, 1)
    td = env.reset()
    ctrl = env._envs[0].physics.data.ctrl
    for a, expected in (
        (1.0, spec.maximum),
        (-1.0, spec.minimum),
        (0.0, (spec.minimum + spec.maximum) / 2),
        (5.0, spec.maximum),
    ):  # out of range is clipped
        td["action"] = torch.full((1, env.action_dim), a)
        env.step(td)
        np.testing.assert_allclose(ctrl, expected, atol=1e-6)


def test_truncation_at_episode_steps():
    env = DMCBatchEnv("point_mass-easy", num_envs=2, episode_steps=5)
    td = env.reset()
    td["action"] = torch.zeros(2, 2)
    for t in range(1, 6):
        nxt = env.step(td)["next"]
        assert nxt["done"].all() == nxt["truncated"].all() == (t == 5)
        assert not nxt["terminated"].any()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(td)
    roll = env.rollout(12, break_when_any_done=False)  # auto-reset keeps going
    assert roll["next", "done"].squeeze(-1).sum(-1).tolist() == [2, 2]
    with pytest.raises(ValueError, match="episode_steps"):
        DMCBatchEnv("point_mass-easy", num_envs=1, episode_steps=1001)


def test_partial_reset_rejected():
    env = DMCBatchEnv("point_mass-easy", num_envs=2)
    td = env.reset()
    td["_reset"] = torch.tensor([[True], [False]])
    with pytest.raises(RuntimeError, match="full resets only"):
        env.reset(td)


def test_action_repeat_sums_rewards():
    env = DMCBatchEnv("cartpole-balance", num_envs=2, seed=3, action_repeat=3)  # dense reward
    assert env.episode_steps == 333 and env.control_period == pytest.approx(3 * 0.01)
    actions = random_actions(env, 10)
    obs, rew = run(env, actions)
    ref = suite.load("cartpole", "balance", task_kwargs={"random": 4})  # world 1
    ref.reset()
    for t, a in enumerate(actions[:, 1].double().numpy()):
        total = sum(ref.step(a).reward for _ in range(3))
        assert rew[t, 1, 0].item() == pytest.approx(total, abs=1e-6)
    assert (rew > 1).all(), "cartpole-balance earns about 1 per physics step early on"


def test_make_dmc_and_unknown_task():
    from components.registry import _REGISTRY

    assert _REGISTRY["env"]["dmc"].factory is make_dmc
    env = make_dmc("cartpole-balance", num_envs=2, seed=1, action_repeat=2, episode_steps=50)
    assert (env.num_envs, env.episode_steps, env.action_repeat) == (2, 50, 2)
    with pytest.raises(ValueError, match=r"'cheetah-fly'.*cheetah-run"):
        make_dmc("cheetah-fly")


def test_render():
    env = DMCBatchEnv("point_mass-easy", num_envs=2)
    env.reset()
    try:
        frame = env.render(index=1, width=64, height=48)
    except Exception as e:  # noqa: BLE001 - any GL failure means no headless rendering here
        pytest.skip(f"EGL rendering unavailable: {e!r}")
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.any()


@pytest.mark.parametrize("task", ["point_mass-easy", "reacher-easy"])
def test_random_policy_return(task):
    """Random-policy baseline for learning tests: an agent must beat this clearly."""
    ret = mean_random_return(task, episode_steps=100)
    print(f"\nrandom policy {task} episode_steps=100: mean return {ret:.3f}")
    assert 0.0 <= ret <= 100.0


@pytest.mark.slow
@pytest.mark.parametrize("action_repeat", [1, 2])
@pytest.mark.parametrize("task", ["point_mass-easy", "reacher-easy"])
def test_random_policy_return_full_episode(task, action_repeat):
    steps = 1000 // action_repeat
    ret = mean_random_return(task, episode_steps=steps, action_repeat=action_repeat)
    print(f"\nrandom policy {task} episode_steps={steps} action_repeat={action_repeat}: mean return {ret:.3f}")
    assert 0.0 <= ret <= 1000.0
