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
from platform.build import build_agent, build_buffer

import pytest
import torch
from episodes import synthetic_episode

from components.agents.htd3 import HTD3Agent
from components.agents.td3 import TD3Agent
from components.targets import NextStates
from conftest import compose_config

pytestmark = pytest.mark.usefixtures("one_thread")

ROOT = Path(__file__).resolve().parents[1]
OBS, GOAL, ACTION = 4, 1, 2  # tiny env dims; the networks keep the configured layer sizes
# A smoke budget that still trains: one round of 2 episodes, evaluated before and after.
# The actor starts in round 0 (agent.actor_first_round=0, not the thesis code's 1) so that the one round trains it.
SMOKE = [
    "budget=smoke",
    "budget.episodes=2",
    "env.num_envs=2",
    "budget.eval_every_rounds=1",
    "progress=false",
    "threads=1",
    "agent.actor_first_round=0",
]
DEFAULT_AGENT_KEYS = (
    "eval/success",
    "eval/success_final",
    "eval/return",
    "eval/saturated_actions",
    "train/critic_loss",
    "train/actor_loss",
    "train/mean_q",
    "train/explore_fraction",
    "speed/env_steps_per_s",
    "speed/updates_per_s",
)
HTD3_LEVEL_KEYS = tuple(
    f"train/{name}_{level}" for name in ("critic_loss", "actor_loss", "mean_q") for level in ("high", "low")
)


composed = compose_config


def built(*overrides, seed=0):
    cfg = composed(*overrides)
    torch.manual_seed(seed)
    agent = build_agent(cfg, OBS, GOAL, ACTION)
    agent.seed(seed)
    return cfg, agent


def hand_episode(n, explored, on_z, reward):
    """One env, len(explored) movements of n steps: the given per-movement noise flags and per-step rewards."""
    return synthetic_episode(
        torch.tensor([explored]),
        n,
        (OBS, GOAL, ACTION),
        torch.Generator().manual_seed(42),
        on_z=torch.tensor([on_z]),
        reward=torch.tensor([reward], dtype=torch.float32),
    )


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

    assert (len(linear(agent.policy.high)), len(linear(agent.policy.low))) == (
        high,
        low,
    )  # thesis: 3 + 3 (section 6.5.3)
    assert linear(agent.policy.high)[-1].out_features == 5
    assert agent.critic_high.layers[0].weight.shape[1] == OBS + GOAL + 5  # Q_H(s, g, z)
    assert agent.critic_low.layers[0].weight.shape[1] == OBS + GOAL + ACTION  # Q_L(s_i, g, v_i)
    for optimizer in (agent.policy_high_optimizer, agent.policy_low_optimizer):
        assert optimizer.param_groups[0]["lr"] == cfg.network.policy_lr  # 1e-4 for low_lr
    assert {id(p) for p in agent.policy_high_optimizer.param_groups[0]["params"]} == {
        id(p) for p in agent.policy.high.parameters()
    }
    assert {id(p) for p in agent.policy_low_optimizer.param_groups[0]["params"]} == {
        id(p) for p in agent.policy.low.parameters()
    }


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
        assert all(torch.equal(out_as[k], out_bn[k]) for k in out_as.keys())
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
    q = agent.loss_module.bootstrap_values(NextStates(s[1:][None], episode["goal"], plan_state[None], position[None]))[
        0
    ]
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
    q_own_plan = agent.loss_module.bootstrap_values(
        NextStates(s[1:][None], episode["goal"], s[1:][None], torch.zeros(1, 6, dtype=torch.long))
    )[0]
    assert not torch.allclose(q_own_plan[:2], q[:2], atol=1e-4)


# -- H-TD3 ---------------------------------------------------------------------------------------------
def test_htd3_high_level_discount_reward_and_alpha_by_hand():
    _, agent = built("agent=htd3", "agent.n=3", "target=ada_step", "target.alpha=binary")
    assert agent.gamma_high == pytest.approx(0.965**3)
    reward = [0.5, -1.0, 2.0, 1.0, 3.0, -2.0, 4.0, 0.25, 1.0]
    # Movement 0 explores on the actions, movement 1 on z, movement 2 is greedy.
    episode = hand_episode(3, explored=[True, True, False], on_z=[False, True, False], reward=reward)
    noise_state = agent.smoothing_generator.get_state()
    items = agent.make_items(episode)
    agent.smoothing_generator.set_state(noise_state)
    # make_items draws the low level's smoothing noise (one [1, 9, A] draw) before the high level's.
    agent.loss_module.bootstrap_values(
        NextStates(
            episode["next_observation"], episode["goal"], episode["observation"], torch.zeros(1, 9, dtype=torch.long)
        )
    )
    after_movement = episode["next_observation"][:, [2, 5, 8]]  # s_3, s_6, s_9
    q = agent.loss_module.bootstrap_values_high(NextStates(after_movement, episode["goal"][:, ::3]))[0]

    gamma_h = 0.965**3
    r_h = [sum(reward[0:3]), sum(reward[3:6]), sum(reward[6:9])]  # undiscounted sums
    t2 = r_h[2] + gamma_h * q[2]  # episode end
    t1 = r_h[1] + gamma_h * q[1]  # noise on z: the high level explored, bootstrap
    t0 = r_h[0] + gamma_h * t1  # noise on the actions: greedy for the high level, accumulate
    assert torch.allclose(items["high", "target"], torch.stack([t0, t1, t2]), atol=1e-6)
    assert torch.equal(items["z"], episode["z"][0, ::3])
    assert torch.equal(items["goal"], episode["goal"][0, ::3])


def test_htd3_low_level_is_the_as_critic():
    """Same weights and noise: H-TD3's low-level items are AS's items (eqs. 6.28-6.31 = eqs. 6.15-6.17, 6.20)."""
    _, as_ = built("agent=as", "agent.n=3", "agent.bottleneck=5")
    _, htd3 = built("agent=htd3", "agent.n=3")
    assert all(
        torch.equal(a, b) for a, b in zip(as_.critic.state_dict().values(), htd3.critic_low.state_dict().values())
    )
    episode = hand_episode(
        3, explored=[True, False, True], on_z=[True, False, False], reward=[0.1 * i for i in range(9)]
    )
    a, h = as_.make_items(episode), htd3.make_items(episode)
    for key in ("observation", "action", "goal", "target"):
        assert torch.equal(a[key], h[key]), key


def test_htd3_actor_objectives_move_their_own_half_only():
    cfg, agent = built("agent=htd3", "agent.n=3")
    buffer = build_buffer(cfg)
    buffer.seed(0)
    buffer.extend(
        agent.make_items(hand_episode(3, explored=[True, True, False], on_z=[False, True, False], reward=[1.0] * 9))
    )
    batch = buffer.sample(3)
    agent.loss_module.actor_loss_high(batch)[0].backward()  # eq. 6.32
    assert all(p.grad is not None for p in agent.policy.high.parameters())
    assert all(p.grad is None for p in agent.policy.low.parameters())
    agent.policy.zero_grad(set_to_none=True)
    agent.loss_module.actor_loss(batch)[0].backward()  # eq. 6.34, on the stored z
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
    buffer.extend(
        agent.make_items(hand_episode(3, explored=[True, True, False], on_z=[False, True, False], reward=[1.0] * 9))
    )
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
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "platform",
            *mode,
            *SMOKE,
            f"output_dir={tmp_path}/runs",
            f"tracking.uri=sqlite:///{tmp_path}/mlflow.db",
            *overrides,
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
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
    return [
        (r["step"], {k: v for k, v in r["metrics"].items() if not k.startswith("speed/")})
        for r in metric_records(run_dir)
    ]


@pytest.mark.e2e
def test_as_with_n_1_is_the_default_agent(sweep, tmp_path):
    """`agent=as agent.n=1` in its own process against `agent=td3`, the first job of the sweep's process."""
    _, dirs = sweep
    (as_n1,) = run_dirs(cli(tmp_path, "agent=as", "agent.n=1").stdout)
    curve = learning_curve(dirs["td3"])
    assert any("train/critic_loss" in metrics for _, metrics in curve) and any(
        "eval/return" in metrics for _, metrics in curve[1:]
    )
    assert learning_curve(as_n1) == curve


@pytest.mark.e2e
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
    from platform.train import run_episodes

    from components.envs.arm_buttons import make_arm_buttons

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


@pytest.mark.e2e
def test_demo_experiment_runs_through_the_cli(tmp_path):
    """experiment=demo (reference TD3 on dm_control cartpole-balance) is a real run: trains, evaluates, draws both
    panels."""
    (run_dir,) = run_dirs(cli(tmp_path, "experiment=demo", "env.num_envs=2", "env.episode_steps=20").stdout)
    evaluations = [
        row["metrics"]
        for row in map(json.loads, (run_dir / "metrics.jsonl").read_text().splitlines())
        if "eval/return" in row["metrics"]
    ]
    assert len(evaluations) == 2 and all(e["eval/return"] > 0 for e in evaluations)  # cartpole pays every upright step
    assert (run_dir / "learning_curve.png").stat().st_size > 0 and run_dir.parent.name == "demo"


# -- learner options (conf/agent/td3.yaml): the thesis code's and TD3's -----------------------------------------------
def items_of(agent, cfg, n, batch_size=4):
    buffer = build_buffer(cfg)
    buffer.seed(0)
    movements = 3
    buffer.extend(
        agent.make_items(
            hand_episode(
                n, explored=[True, True, False][:movements], on_z=[False, True, False], reward=[0.5] * (n * movements)
            )
        )
    )
    return buffer.sample(batch_size)


@pytest.mark.parametrize("agent_name", ["td3", "htd3"])
def test_the_actor_starts_in_round_actor_first_round_under_both_schedules(agent_name):
    _, thesis = built(f"agent={agent_name}")  # the thesis code: rounds 1, 3, 5, ... (its 1-based rounds 2, 4, 6)
    assert thesis.config.actor_first_round == 1
    assert [thesis.trains_actor(r, 0) for r in range(6)] == [False, True, False, True, False, True]
    _, delayed = built(f"agent={agent_name}", "agent.actor_schedule=every_other_update")
    assert not any(delayed.trains_actor(0, u) for u in range(8))
    assert [delayed.trains_actor(1, u) for u in range(8, 12)] == [True, False, True, False]
    _, td3 = built(f"agent={agent_name}", "agent.actor_schedule=td3_policy_delay")
    assert [td3.trains_actor(1, u) for u in range(8, 12)] == [False, True, False, True]
    _, previous = built(f"agent={agent_name}", "agent.actor_first_round=0")
    assert [previous.trains_actor(r, 0) for r in range(4)] == [True, False, True, False]
    _, later = built(f"agent={agent_name}", "agent.actor_first_round=3")
    assert [later.trains_actor(r, 0) for r in range(6)] == [False, False, False, True, False, True]


def test_schedule_values_are_what_the_training_loop_reads():
    _, agent = built("agent.schedule=interleaved", "agent.update_every_steps=3", "agent.random_warmup_steps=250")
    assert (agent.schedule, agent.update_every_steps, agent.random_warmup_steps, agent.batch_size) == (
        "interleaved",
        3,
        250,
        256,
    )
    _, thesis = built()
    assert (thesis.schedule, thesis.update_every_steps, thesis.random_warmup_steps) == ("rounds", 1, 0)


@pytest.mark.parametrize("agent_name", ["td3", "as", "htd3"])
def test_summed_actor_loss_is_batch_size_times_the_mean(agent_name):
    """The thesis code: -sum over the batch of (Q1 + Q2)/2 (summed over the n planned steps); TD3: the batch mean."""
    n = 1 if agent_name == "td3" else 3
    cfg, summed = built(f"agent={agent_name}", f"agent.n={n}", "agent.actor_loss_reduction=sum")
    _, mean = built(f"agent={agent_name}", f"agent.n={n}", "agent.actor_loss_reduction=mean")
    batch = items_of(summed, cfg, n, batch_size=6)
    losses = ("actor_loss_high", "actor_loss") if agent_name == "htd3" else ("actor_loss",)  # H-TD3: high, low
    for loss in losses:
        s, m = getattr(summed.loss_module, loss)(batch)[0], getattr(mean.loss_module, loss)(batch)[0]
        assert s.item() == pytest.approx(6 * m.item(), rel=1e-5) and abs(m.item()) > 1e-6, loss


def test_actor_objective_on_q1_or_on_the_mean_of_both_critics():
    cfg, q1 = built("agent=as", "agent.n=3", "agent.actor_critics=q1", "agent.actor_loss_reduction=mean")
    _, both = built("agent=as", "agent.n=3", "agent.actor_critics=mean", "agent.actor_loss_reduction=mean")
    batch = items_of(q1, cfg, 3)
    with torch.no_grad():
        plan = q1.policy(torch.cat([batch["observation"][:, 0], batch["goal"]], -1))  # [B, 3, A]
        q = q1.critic(
            torch.cat([batch["observation"], batch["goal"][:, None].expand(-1, 3, -1), plan], -1)
        )  # [2, B, 3]
    assert q1.loss_module.actor_loss(batch)[0].item() == pytest.approx(-q[0].sum(-1).mean().item(), rel=1e-6)
    assert both.loss_module.actor_loss(batch)[0].item() == pytest.approx(
        -(q[0] + q[1]).div(2).sum(-1).mean().item(), rel=1e-6
    )
    assert abs(q[0] - q[1]).max() > 1e-3  # the two critics differ, so the two objectives do


def test_critic_loss_mse_or_huber_by_hand():
    """q [2, B, n] against y [B, n]: MSE summed over the n steps, batch-averaged, summed over the two critics (TD3);
    Huber (delta 1) averaged over the batch and both critics (the thesis code)."""
    from components.agents.config import TD3Options
    from components.agents.losses import critic_objective

    q = torch.tensor([[[0.0, 2.0], [1.0, -1.0]], [[3.0, 0.5], [1.0, 1.0]]])  # critic, item, step
    y = torch.tensor([[1.0, 0.0], [0.5, 1.0]])
    # errors: critic 0: [[-1, 2], [0.5, -2]], critic 1: [[2, 0.5], [0.5, 0]]
    mse = (1 + 4 + 0.25 + 4) / 2 + (4 + 0.25 + 0.25 + 0) / 2
    huber = ((0.5 + 1.5) + (0.125 + 1.5) + (1.5 + 0.125) + (0.125 + 0)) / 4  # 0.5 e^2 if |e| <= 1, else |e| - 0.5
    options = dict(
        gamma=0.99,
        tau=0.005,
        target_smoothing_std=0.2,
        target_smoothing_noise="clipped_normal",
        target_smoothing_clip=0.5,
        clip_smoothed_action=True,
        huber_delta=1.0,
        actor_critics="q1",
        actor_loss_reduction="mean",
        target_update="actor_steps",
        optimizer="torch_adam",
    )
    assert critic_objective(TD3Options(critic_loss="mse", **options), q, y)[0].item() == pytest.approx(mse)
    assert critic_objective(TD3Options(critic_loss="huber", **options), q, y)[0].item() == pytest.approx(huber)
    _, agent = built("agent.critic_loss=mse")
    assert agent.config.critic_loss == "mse"


@pytest.mark.parametrize(
    "noise,clip_action",
    [("truncated_normal", False), ("truncated_normal", True), ("clipped_normal", True), ("clipped_normal", False)],
)
def test_target_smoothing_noise_and_its_clip_by_hand(noise, clip_action):
    _, agent = built(
        f"agent.target_smoothing_noise={noise}",
        f"agent.clip_smoothed_action={str(clip_action).lower()}",
        "agent.target_smoothing_std=0.4",
        "agent.target_smoothing_clip=0.3",
    )
    action = torch.full((2000, 1, ACTION), 0.9)
    state = agent.smoothing_generator.get_state()
    smoothed = agent.loss_module.smoothed(action, agent.loss_module.smoothing_noise(action.shape))
    replay = torch.Generator()
    replay.set_state(state)
    if noise == "truncated_normal":  # truncated at 2 std = 0.8
        drawn = torch.nn.init.trunc_normal_(torch.empty(action.shape), 0.0, 0.4, -0.8, 0.8, generator=replay)
    else:  # N(0, 0.4) clipped at +-0.3
        drawn = (torch.randn(action.shape, generator=replay) * 0.4).clamp(-0.3, 0.3)
    expected = (0.9 + drawn).clamp(-1, 1) if clip_action else 0.9 + drawn
    assert torch.allclose(smoothed, expected, atol=1e-7)
    assert (smoothed.max() <= 1.0) == clip_action  # 0.9 + noise passes 1 unless clipped
    assert (smoothed - 0.9).abs().max() <= (0.8 if noise == "truncated_normal" else 0.3) + 1e-6


@pytest.mark.parametrize("agent_name", ["td3", "htd3"])
def test_target_updates_on_actor_steps_only(agent_name):
    n = 1 if agent_name == "td3" else 3
    targets = (
        ("policy_target", "critic_target")
        if agent_name == "td3"
        else ("policy_target", "critic_low_target", "critic_high_target")
    )
    for target_update, moves_on_critic_steps in (("actor_steps", False), ("every_step", True)):
        cfg, agent = built(f"agent={agent_name}", f"agent.n={n}", f"agent.target_update={target_update}")
        batch = items_of(agent, cfg, n)

        def snapshot():
            return {name: [p.clone() for p in getattr(agent, name).parameters()] for name in targets}

        agent.update(batch, train_actor=True)  # so the policy and its target differ
        before = snapshot()
        agent.update(batch, train_actor=False)
        after_critic_step = snapshot()
        for name in targets:
            unchanged = all(torch.equal(a, b) for a, b in zip(before[name], after_critic_step[name]))
            assert unchanged != moves_on_critic_steps, (target_update, name)
        agent.update(batch, train_actor=True)
        for name in targets:
            assert not all(torch.equal(a, b) for a, b in zip(after_critic_step[name], snapshot()[name])), (
                target_update,
                name,
            )


@pytest.mark.parametrize(
    "overrides", [("agent=td3",), ("agent=bn",), ("agent=htd3",), ("preset=reference",), ("network=shallow",)]
)
def test_act_returns_the_greedy_plans_pre_tanh(overrides):
    _, agent = built(*overrides)
    observation, goal = torch.randn(64, OBS) * 3, torch.ones(64, GOAL)
    greedy = agent.act(observation, goal, explore=False)
    assert greedy["pre_tanh"].shape == greedy["action"].shape == (64, agent.n_actions, ACTION)
    unsaturated = greedy["action"].abs() < 0.999
    assert unsaturated.any()
    assert torch.allclose(greedy["pre_tanh"][unsaturated], torch.atanh(greedy["action"][unsaturated]), atol=1e-3)
    exploring = agent.act(observation, goal, explore=True)
    assert torch.equal(exploring["pre_tanh"], greedy["pre_tanh"])  # of the greedy plan, whatever the noise did


def test_keras_adam_agent_checkpoint_round_trip_continues_identically():
    cfg, agent = built("agent=as", "agent.n=3")
    assert agent.config.optimizer == "keras_adam" and type(agent.policy_optimizer).__name__ == "KerasAdam"
    batch = items_of(agent, cfg, 3)
    agent.update(batch, train_actor=True)
    _, restored = built("agent=as", "agent.n=3", seed=1)
    checkpoint = io.BytesIO()
    torch.save(agent.state_dict(), checkpoint)
    checkpoint.seek(0)
    restored.load_state_dict(torch.load(checkpoint))
    assert agent.update(batch, train_actor=True) == restored.update(batch, train_actor=True)
    assert all(torch.equal(a, b) for a, b in zip(agent.policy.parameters(), restored.policy.parameters()))


@pytest.mark.parametrize(
    "overrides, key",
    [
        (("agent=bn", "network=plain"), "agent.bottleneck"),
        (("agent=htd3", "network=plain"), "agent.bottleneck"),
        (("agent=htd3", "network=plain", "agent.bottleneck=200"), "network.name"),
        (("network=shallow", "exploration=bottleneck_noise"), "exploration.p_noise_on_z"),
    ],
)
def test_a_policy_without_a_bottleneck_refuses_what_needs_one(overrides, key):
    from platform.build import ConfigError

    with pytest.raises(ConfigError) as error:
        built(*overrides)
    assert str(error.value).startswith(f"{key}:") and "\n" not in str(error.value)


@pytest.mark.parametrize("agent_name", ["td3", "htd3"])
def test_every_reference_option_runs_on_every_agent(agent_name):
    """TD3's options with the thesis's bottleneck network (H-TD3 needs one), through one actor and one critic update."""
    n = 1 if agent_name == "td3" else 3
    cfg, agent = built("preset=reference", f"agent={agent_name}", f"agent.n={n}", "network=mlp", "agent.bottleneck=5")
    assert (agent.config.critic_loss, agent.config.actor_critics, agent.config.target_update) == (
        "mse",
        "q1",
        "actor_steps",
    )
    batch = items_of(agent, cfg, n)
    for train_actor in (True, False):
        assert all(math.isfinite(v) for v in agent.update(batch, train_actor).values())
