"""The thesis's agents beyond `default`: AS (6.4.2), BN (6.4.4) and H-TD3 (6.4.5), from the real configs.

Agents are built by `build_agent` from Hydra compositions; whole runs go through the real CLI on arm_buttons.
Hand computations replay the target-smoothing noise by restoring the agent's smoothing generator.
"""
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from tensordict import TensorDict

from components.agents.htd3 import HTD3Agent
from components.agents.td3 import TD3Agent
from platform.build import build_agent, build_buffer
from platform.cli import CONFIG_DIR

ROOT = Path(__file__).resolve().parents[1]
OBS, GOAL, ACTION = 4, 1, 2  # tiny env dims; the networks keep the configured layer sizes
# A smoke budget that still trains: one round of 2 episodes, evaluated before and after.
SMOKE = ["budget=smoke", "budget.episodes=2", "env.num_envs=2", "budget.eval_every_rounds=1", "progress=false", "threads=1"]
DEFAULT_AGENT_KEYS = ("eval/success", "eval/success_final", "eval/return", "eval/saturated_actions",
                      "train/critic_loss", "train/actor_loss", "train/mean_q", "train/explore_fraction", "speed/env_steps_per_s", "speed/updates_per_s")
HTD3_LEVEL_KEYS = tuple(f"train/{name}_{level}" for name in ("critic_loss", "actor_loss", "mean_q") for level in ("high", "low"))


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """Small batches: one intra-op thread is faster than two that wait for each other on a busy machine."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def composed(*overrides):
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        return compose("config", overrides=list(overrides))


def built(*overrides, seed=0):
    cfg = composed(*overrides)
    torch.manual_seed(seed)
    agent = build_agent(cfg, OBS, GOAL, ACTION)
    agent.seed(seed)
    return cfg, agent


def hand_episode(n, explored, on_z, reward, d_z=5):
    """One env, len(explored) movements of n steps: random states, the given per-movement noise flags."""
    g = torch.Generator().manual_seed(42)
    steps = n * len(explored)
    states = torch.randn(1, steps + 1, OBS, generator=g)

    def per_step(flags):
        return torch.tensor(flags).repeat_interleave(n)[None]

    return TensorDict({
        "observation": states[:, :-1],
        "next_observation": states[:, 1:],
        "action": torch.rand(1, steps, ACTION, generator=g) * 2 - 1,
        "reward": torch.tensor(reward, dtype=torch.float32)[None],
        "goal": torch.ones(1, steps, GOAL),
        "explored": per_step(explored),
        "on_z": per_step(on_z),
        "noise_norm": per_step(explored).float() * 0.5,
        "z": torch.rand(1, len(explored), d_z, generator=g).repeat_interleave(n, 1) * 2 - 1,
    }, batch_size=[1, steps])


# -- configs ---------------------------------------------------------------------------------------------
def test_agent_configs_compose_as_the_thesis_describes():
    as_, bn, htd3 = composed("agent=as"), composed("agent=bn"), composed("agent=htd3")
    assert (as_.agent.name, as_.agent.n, as_.agent.bottleneck, as_.exploration.p_noise_on_z) == ("td3", 5, 200, 0.0)
    assert (bn.agent.name, bn.agent.n, bn.agent.bottleneck, bn.exploration.p_noise_on_z) == ("td3", 5, 5, 0.5)
    assert (htd3.agent.name, htd3.agent.n, htd3.agent.bottleneck, htd3.exploration.p_noise_on_z) == ("htd3", 5, 5, 0.5)
    assert (htd3.exploration.z_std, htd3.exploration.action_std) == (0.2, 0.5)  # sigma_H, sigma_L (section 6.5.3)
    # The command line still wins over the agent's choice of exploration.
    assert composed("agent=bn", "exploration=bernoulli_gaussian").exploration.p_noise_on_z == 0.0
    assert composed("agent=htd3", "exploration.p_noise_on_z=0.8").exploration.p_noise_on_z == 0.8


@pytest.mark.parametrize("network,high,low", [("mlp", 3, 3), ("shallow_bottleneck", 2, 1), ("low_lr", 3, 3)])
def test_htd3_composes_with_every_network(network, high, low):
    cfg, agent = built("agent=htd3", f"network={network}")
    assert isinstance(agent, HTD3Agent)

    def linear(layers):
        return [m for m in layers if isinstance(m, torch.nn.Linear)]

    assert (len(linear(agent.policy.high)), len(linear(agent.policy.low))) == (high, low)  # thesis: 3 + 3 (section 6.5.3)
    assert linear(agent.policy.high)[-1].out_features == 5
    assert agent.critic_high.layers[0].weight.shape[1] == OBS + GOAL + 5  # Q_H(s, g, z)
    assert agent.critic_low.layers[0].weight.shape[1] == OBS + GOAL + ACTION  # Q_L(s_i, g, v_i)
    for optimizer in (agent.policy_high_optimizer, agent.policy_low_optimizer):
        assert optimizer.param_groups[0]["lr"] == cfg.network.policy_lr  # 1e-4 for low_lr
    assert {id(p) for p in agent.policy_high_optimizer.param_groups[0]["params"]} == {id(p) for p in agent.policy.high.parameters()}
    assert {id(p) for p in agent.policy_low_optimizer.param_groups[0]["params"]} == {id(p) for p in agent.policy.low.parameters()}


# -- BN is AS -------------------------------------------------------------------------------------------
def test_bn_without_bottleneck_or_z_noise_is_the_as_network():
    _, as_ = built("agent=as")
    _, bn = built("agent=bn", "agent.bottleneck=200", "exploration.p_noise_on_z=0")
    for name in ("policy", "critic"):
        a, b = getattr(as_, name).state_dict(), getattr(bn, name).state_dict()
        assert {k: v.shape for k, v in a.items()} == {k: v.shape for k, v in b.items()}, name
        assert all(torch.equal(a[k], b[k]) for k in a), name
    observation, goal = torch.randn(16, OBS), torch.ones(16, GOAL)
    for explore in (False, True, True, True):
        out_as, out_bn = as_.act(observation, goal, explore), bn.act(observation, goal, explore)
        assert out_as.keys() == out_bn.keys()
        assert all(torch.equal(out_as[k], out_bn[k]) for k in out_as)
    # With its own bottleneck, BN's policy differs from AS's exactly at z.
    _, bn5 = built("agent=bn")
    assert bn5.policy.high[-2].out_features == 5 and bn5.policy.low[0].in_features == 5


# -- noise placement (eqs. 6.23-6.24) -------------------------------------------------------------------
@pytest.mark.parametrize("agent_name", ["bn", "htd3"])
def test_noise_goes_on_z_or_on_the_actions_with_the_configured_frequencies(agent_name):
    p_explore, p_on_z = 0.5, 0.2  # asymmetric, so swapping z and actions would fail
    _, agent = built(f"agent={agent_name}", f"exploration.p_explore={p_explore}", f"exploration.p_noise_on_z={p_on_z}")
    envs, calls = 256, 50
    observation, goal = torch.randn(envs, OBS), torch.ones(envs, GOAL)
    greedy = agent.act(observation, goal, explore=False)
    counts = {"on_z": 0, "on_actions": 0}
    for _ in range(calls):
        out = agent.act(observation, goal, explore=True)
        on_z, on_actions = out["on_z"], out["on_actions"]
        assert not (on_z & on_actions).any() and torch.equal(on_z | on_actions, out["explored"])
        # The flags tell where the noise really is.
        assert (out["z"][on_z] != greedy["z"][on_z]).any(-1).all()
        with torch.no_grad():
            assert torch.allclose(out["action"][on_z], agent.policy.decode(out["z"][on_z]), atol=1e-6)
        assert torch.equal(out["z"][~on_z], greedy["z"][~on_z])
        assert (out["action"][on_actions] != greedy["action"][on_actions]).any(-1).any(-1).all()
        assert torch.equal(out["action"][~out["explored"]], greedy["action"][~out["explored"]])
        counts["on_z"] += on_z.sum().item()
        counts["on_actions"] += on_actions.sum().item()
    draws = calls * envs
    for key, p in (("on_z", p_explore * p_on_z), ("on_actions", p_explore * (1 - p_on_z))):
        assert abs(counts[key] / draws - p) < 4 * math.sqrt(p * (1 - p) / draws), key


# -- AS targets (eqs. 6.15-6.17, 6.20) -----------------------------------------------------------------
def test_as_target_recursion_by_hand():
    _, agent = built("agent=as", "agent.n=3", "target=ada_step", "target.alpha=binary")
    assert isinstance(agent, TD3Agent) and agent.n_actions == 3
    reward = [1.0, -2.0, 0.5, 3.0, 0.25, -1.0]
    episode = hand_episode(3, explored=[True, False], on_z=[False, False], reward=reward)
    noise_state = agent.smoothing_generator.get_state()
    items = agent.make_items(episode)
    agent.smoothing_generator.set_state(noise_state)

    s = torch.cat([episode["observation"][0], episode["next_observation"][0, -1:]])  # s_0 .. s_6
    # After step t: the next state s_{t+1}, the state its plan comes from, and its position in that plan.
    plan_state = s[[0, 0, 3, 3, 3, 6]]  # the movement's FIRST state; a boundary starts a new plan
    position = torch.tensor([1, 2, 0, 1, 2, 0])
    q = agent.bootstrap_values(s[1:][None], torch.ones(1, 6, GOAL), plan_state[None], position[None])[0]
    gamma, r = agent.gamma, reward
    t5 = r[5] + gamma * q[5]  # episode end: always bootstrap
    t4 = r[4] + gamma * t5  # greedy movement: Monte-Carlo accumulation
    t3 = r[3] + gamma * t4
    t2 = r[2] + gamma * q[2]  # exploring movement: bootstrap at every step; s_3 starts a new plan
    t1 = r[1] + gamma * q[1]  # element 2 of pi'(s_0) at s_2
    t0 = r[0] + gamma * q[0]  # element 1 of pi'(s_0) at s_1
    assert items.batch_size == torch.Size([2])
    assert torch.allclose(items["target"], torch.stack([t0, t1, t2, t3, t4, t5]).view(2, 3), atol=1e-6)
    assert torch.equal(items["observation"], episode["observation"].view(2, 3, OBS))
    # Planning from the intermediate state instead would give other values: the check above can fail.
    q_own_plan = agent.bootstrap_values(s[1:][None], torch.ones(1, 6, GOAL), s[1:][None], torch.zeros(1, 6, dtype=torch.long))[0]
    assert not torch.allclose(q_own_plan[:2], q[:2], atol=1e-4)


# -- H-TD3 ---------------------------------------------------------------------------------------------
def test_htd3_high_level_discount_reward_and_alpha_by_hand():
    _, agent = built("agent=htd3", "agent.n=3", "target=ada_step", "target.alpha=binary")
    assert agent.gamma_high == pytest.approx(0.965 ** 3)
    reward = [0.5, -1.0, 2.0, 1.0, 3.0, -2.0, 4.0, 0.25, 1.0]
    # Movement 0 explores on the actions, movement 1 on z, movement 2 is greedy.
    episode = hand_episode(3, explored=[True, True, False], on_z=[False, True, False], reward=reward)
    noise_state = agent.smoothing_generator.get_state()
    items = agent.make_items(episode)
    agent.smoothing_generator.set_state(noise_state)
    # make_items draws the low level's smoothing noise (one [1, 9, A] draw) before the high level's.
    agent.bootstrap_values(episode["next_observation"], episode["goal"], episode["observation"], torch.zeros(1, 9, dtype=torch.long))
    after_movement = episode["next_observation"][:, [2, 5, 8]]  # s_3, s_6, s_9
    q = agent.bootstrap_values_high(after_movement, torch.ones(1, 3, GOAL))[0]

    gamma_h = 0.965 ** 3
    r_h = [sum(reward[0:3]), sum(reward[3:6]), sum(reward[6:9])]  # undiscounted sums
    t2 = r_h[2] + gamma_h * q[2]  # episode end
    t1 = r_h[1] + gamma_h * q[1]  # noise on z: the high level explored, bootstrap
    t0 = r_h[0] + gamma_h * t1  # noise on the actions: greedy for the high level, accumulate
    assert torch.allclose(items["high", "target"], torch.stack([t0, t1, t2]), atol=1e-6)
    assert torch.equal(items["z"], episode["z"][0, ::3])
    assert torch.equal(items["goal"], torch.ones(3, GOAL))


def test_htd3_low_level_is_the_as_critic():
    """Same weights and noise: H-TD3's low-level items are AS's items (eqs. 6.28-6.31 = eqs. 6.15-6.17, 6.20)."""
    _, as_ = built("agent=as", "agent.n=3", "agent.bottleneck=5")
    _, htd3 = built("agent=htd3", "agent.n=3")
    assert all(torch.equal(a, b) for a, b in zip(as_.critic.state_dict().values(), htd3.critic_low.state_dict().values()))
    episode = hand_episode(3, explored=[True, False, True], on_z=[True, False, False], reward=[0.1 * i for i in range(9)])
    a, h = as_.make_items(episode), htd3.make_items(episode)
    for key in ("observation", "action", "goal", "target"):
        assert torch.equal(a[key], h[key]), key


def test_htd3_actor_objectives_move_their_own_half_only():
    cfg, agent = built("agent=htd3", "agent.n=3")
    buffer = build_buffer(cfg)
    buffer.seed(0)
    buffer.extend(agent.make_items(hand_episode(3, explored=[True, True, False], on_z=[False, True, False], reward=[1.0] * 9)))
    batch = buffer.sample(3)
    agent.actor_loss_high(batch).backward()  # eq. 6.32
    assert all(p.grad is not None for p in agent.policy.high.parameters())
    assert all(p.grad is None for p in agent.policy.low.parameters())
    agent.policy.zero_grad(set_to_none=True)
    agent.actor_loss_low(batch).backward()  # eq. 6.34, on the stored z
    assert all(p.grad is None for p in agent.policy.high.parameters())
    assert all(p.grad is not None for p in agent.policy.low.parameters())

    before = {k: v.clone() for k, v in agent.policy.state_dict().items()}
    metrics = agent.update(batch, train_actor=False)
    assert all(torch.equal(before[k], v) for k, v in agent.policy.state_dict().items())
    assert {"critic_loss_high", "critic_loss_low", "mean_q_high", "mean_q_low", "critic_loss", "mean_q"} == set(metrics)
    metrics = agent.update(batch, train_actor=True)
    changed = {k.split(".")[0] for k, v in agent.policy.state_dict().items() if not torch.equal(before[k], v)}
    assert changed == {"high", "low"}
    assert metrics["actor_loss"] == metrics["actor_loss_low"] and metrics["critic_loss"] == metrics["critic_loss_low"]


def test_htd3_checkpoint_round_trip_continues_identically():
    cfg, agent = built("agent=htd3", "agent.n=3", "preset=standard")  # sample-time targets: nested boot_* fields
    buffer = build_buffer(cfg)
    buffer.seed(0)
    buffer.extend(agent.make_items(hand_episode(3, explored=[True, True, False], on_z=[False, True, False], reward=[1.0] * 9)))
    agent.update(buffer.sample(4), train_actor=True)
    _, restored = built("agent=htd3", "agent.n=3", "preset=standard", seed=1)
    checkpoint = io.BytesIO()  # through bytes, as checkpoints are: state_dict() holds live tensors
    torch.save(agent.state_dict(), checkpoint)
    checkpoint.seek(0)
    restored.load_state_dict(torch.load(checkpoint))
    batch = buffer.sample(4)
    assert agent.update(batch, train_actor=True) == restored.update(batch, train_actor=True)


# -- whole runs through the CLI --------------------------------------------------------------------------
SWEEP = ("td3", "as", "bn", "htd3")


def cli(tmp_path, *overrides, multirun=False) -> subprocess.CompletedProcess:
    mode = ["--multirun", f"hydra.sweep.dir={tmp_path}/multirun"] if multirun else []
    out = subprocess.run([sys.executable, "-m", "platform", *mode, *SMOKE, f"output_dir={tmp_path}/runs",
                          f"tracking.uri=sqlite:///{tmp_path}/mlflow.db", *overrides], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    return out


def run_dirs(stdout: str) -> list[Path]:
    """The run directories in the order the CLI announced them ("run <key>: <dir>  (MLflow run ...)")."""
    return [Path(line.split()[2]) for line in stdout.splitlines() if line.startswith("run ") and "(MLflow run" in line]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """One Hydra multirun of the smoke budget for every agent: one process start instead of four."""
    tmp_path = tmp_path_factory.mktemp("sweep")
    out = cli(tmp_path, f"agent={','.join(SWEEP)}", multirun=True)
    dirs = run_dirs(out.stdout)
    assert len(dirs) == len(SWEEP), out.stdout[-3000:]
    return tmp_path, dict(zip(SWEEP, dirs))


def metric_records(run_dir: Path):
    return [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]


def learning_curve(run_dir: Path):
    """metrics.jsonl without wall-clock quantities (speed/*, time)."""
    return [(r["step"], {k: v for k, v in r["metrics"].items() if not k.startswith("speed/")}) for r in metric_records(run_dir)]


def test_as_with_n_1_is_the_default_agent(sweep, tmp_path):
    """`agent=as agent.n=1` in its own process against `agent=td3`, the first job of the sweep's process."""
    _, dirs = sweep
    (as_n1,) = run_dirs(cli(tmp_path, "agent=as", "agent.n=1").stdout)
    curve = learning_curve(dirs["td3"])
    assert any("train/critic_loss" in metrics for _, metrics in curve) and any("eval/return" in metrics for _, metrics in curve[1:])
    assert learning_curve(as_n1) == curve


@pytest.mark.parametrize("agent_name", ["as", "bn", "htd3"])
def test_smoke_run_logs_what_the_default_agent_logs(sweep, agent_name):
    from mlflow import MlflowClient

    tmp_path, dirs = sweep
    run_dir = dirs[agent_name]
    records = metric_records(run_dir)
    logged = {key for r in records for key in r["metrics"]}
    expected = set(DEFAULT_AGENT_KEYS) | {"train/noise_on_z_fraction", "train/noise_on_actions_fraction"}
    if agent_name == "htd3":
        expected |= set(HTD3_LEVEL_KEYS)
    assert expected <= logged, expected - logged
    assert all(math.isfinite(v) for r in records for v in r["metrics"].values())
    on_z = [r["metrics"]["train/noise_on_z_fraction"] for r in records if "train/noise_on_z_fraction" in r["metrics"]]
    assert (max(on_z) > 0) == (agent_name != "as")  # AS explores on the actions only

    summary = json.loads((run_dir / "finished.json").read_text())
    run = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db").get_run(summary["mlflow_run_id"])
    assert run.info.status == "FINISHED"
    assert expected <= set(run.data.metrics), expected - set(run.data.metrics)
    assert run.data.params["agent.n"] == "5"
    assert run.data.params["agent.bottleneck"] == ("200" if agent_name == "as" else "5")


def test_evaluation_reports_the_fraction_of_saturated_actions():
    """A policy with a huge output bias commands +1 on every joint (all saturated); a zeroed output layer commands 0."""
    from components.envs.arm_buttons import make_arm_buttons
    from platform.train import run_episodes

    env = make_arm_buttons(num_envs=2, seed=0, num_threads=1)
    agent = build_agent(composed(), env.obs_dim, env.goal_dim, env.action_dim)
    output = agent.policy.low[-2]
    with torch.no_grad():
        output.weight.zero_()
        output.bias.fill_(100.0)
        _, saturated = run_episodes(env, agent, explore=False)
        output.bias[: env.action_dim // 2].zero_()  # 3 of the 7 joints commanded 0, the other 4 still +1
        _, partly = run_episodes(env, agent, explore=False)
    env.close()
    assert saturated["saturated_actions"] == 1.0
    assert partly["saturated_actions"] == pytest.approx(4 / 7)


def test_demo_experiment_runs_through_the_cli(tmp_path):
    """experiment=demo (dm_control cartpole-balance, low-LR policy) is a real run: trains, evaluates, draws both panels."""
    (run_dir,) = run_dirs(cli(tmp_path, "experiment=demo", "env.num_envs=2", "env.episode_steps=20").stdout)
    evaluations = [row["metrics"] for row in map(json.loads, (run_dir / "metrics.jsonl").read_text().splitlines())
                   if "eval/return" in row["metrics"]]
    assert len(evaluations) == 2 and all(e["eval/return"] > 0 for e in evaluations)  # cartpole pays every upright step
    assert (run_dir / "learning_curve.png").stat().st_size > 0 and run_dir.parent.name == "demo"
