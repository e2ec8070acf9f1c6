"""The agents' parts as TorchRL objects: modules on tensordicts, TD3Loss's losses where ours are TD3's, SoftUpdate,
and checkpoints written before these parts were TorchRL objects."""

from pathlib import Path
from platform.build import build_agent, build_env
from platform.paths import CONFIG_DIR
from platform.train import Agent, Env, run_episodes

import pytest
import torch
from hydra import compose, initialize_config_dir
from tensordict import TensorDict
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn
from torchrl.collectors import Collector
from torchrl.data import Bounded
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import ValueOperator
from torchrl.objectives import LossModule, SoftUpdate, TD3Loss, ValueEstimators

from components.networks import TwinCritic

FIXTURES = Path(__file__).resolve().parent / "fixtures"
OBS, GOAL, ACTION = 4, 1, 2


def composed(*overrides):
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        return compose("config", overrides=list(overrides))


def built(*overrides, seed=0):
    cfg = composed(*overrides)
    torch.manual_seed(seed)
    agent = build_agent(cfg, OBS, GOAL, ACTION)
    agent.seed(seed)
    return agent


def test_policy_critic_and_exploration_work_on_tensordicts():
    agent = built("agent=bn")
    assert isinstance(agent.policy, TensorDictModuleBase) and isinstance(agent.critic, TensorDictModuleBase)
    assert isinstance(agent.actor, TensorDictSequential) and isinstance(agent.loss_module, LossModule)
    td = TensorDict(observation=torch.randn(8, OBS), goal=torch.ones(8, GOAL), batch_size=[8])
    with torch.no_grad():
        greedy = agent.policy(td.clone())
        assert greedy["action"].shape == (8, 5, ACTION) and greedy["z"].shape == (8, 5)
        assert torch.equal(greedy["action"], agent.policy(torch.cat([td["observation"], td["goal"]], -1)))
        valued = agent.critic(greedy.clone().set("action", greedy["action"][:, 0]))
        q = agent.critic(torch.cat([td["observation"], td["goal"], greedy["action"][:, 0]], -1))  # [2, 8]
        assert torch.equal(valued["state_action_value"], q.movedim(0, -1))
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            quiet = agent.actor(td.clone())
        assert torch.equal(quiet["action"], greedy["action"]) and not quiet["explored"].any()
        with set_exploration_type(ExplorationType.RANDOM):
            noisy = agent.actor(td.clone())
    assert noisy["explored"].any() or not agent.exploration.p_explore  # p 0.1 over 8 envs: drawn until one explores
    assert set(noisy.keys()) >= {"z", "action", "pre_tanh", "explored", "on_z", "on_actions", "noise_norm"}


@pytest.mark.parametrize("agent_name", ["td3", "htd3"])
def test_the_loss_modules_forward_returns_every_loss_and_the_agents_meet_the_loops_contract(agent_name):
    cfg = composed(f"agent={agent_name}", "agent.n=3", "env.num_envs=1")
    env = build_env(cfg, seed=0)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    assert isinstance(env, Env) and isinstance(agent, Agent)
    episode, _ = run_episodes(env, agent, explore=True)
    env.close()
    losses = agent.loss_module(agent.make_items(episode)[:8])
    expected = {"loss_qvalue", "loss_actor", "mean_q"} | (
        {"loss_qvalue_high", "loss_actor_high", "mean_q_high"} if agent_name == "htd3" else set()
    )
    assert set(losses.keys()) == expected and all(torch.isfinite(value) for value in losses.values())


def test_htd3_policy_is_two_chained_halves_with_the_policys_parameters():
    agent = built("agent=htd3")
    halves = agent.actor[0]
    assert isinstance(halves, TensorDictSequential) and len(halves.module) == 2
    assert halves.module[0].out_keys == ["z"] and halves.module[1].in_keys == ["z"]
    assert {id(p) for p in halves.module[0].parameters()} == {id(p) for p in agent.policy.high.parameters()}
    assert {id(p) for p in halves.module[1].parameters()} == {id(p) for p in agent.policy.low.parameters()}
    td = TensorDict(observation=torch.randn(8, OBS), goal=torch.ones(8, GOAL), batch_size=[8])
    with torch.no_grad():
        assert torch.equal(halves(td.clone())["action"], agent.policy(td.clone())["action"])


def test_target_networks_are_torchrl_target_parameters_updated_by_soft_update():
    agent = built("agent=td3")
    assert isinstance(agent.target_updater, SoftUpdate)
    target = agent.loss_module.target_qvalue_network_params
    first_layer = target["layers", "0", "weight"]
    assert first_layer.data_ptr() == agent.critic_target.layers[0].weight.data_ptr()  # the module is a view
    with torch.no_grad():
        for p in agent.critic.parameters():
            p.add_(1.0)
    before = first_layer.clone()
    agent.target_updater.step()
    expected = torch.lerp(before, agent.critic.layers[0].weight.detach(), agent.tau)
    assert torch.equal(first_layer, expected) and torch.equal(agent.critic_target.layers[0].weight, expected)


class FlatActor(nn.Module):
    """Our policy with n = 1 as TD3Loss's actor: (observation, goal) -> action [B, A]."""

    def __init__(self, policy):
        super().__init__()
        self.policy = policy

    def forward(self, observation, goal):
        return self.policy(torch.cat([observation, goal], -1))[:, 0]


class OneCritic(nn.Module):
    """One member of our critic layout, which TD3Loss stacks into twins itself."""

    def __init__(self, input_dim, hidden):
        super().__init__()
        self.critic = TwinCritic(input_dim, hidden, "torch_default", members=1)

    def forward(self, observation, goal, action):
        return self.critic(torch.cat([observation, goal, action], -1))[0][..., None]


def test_reference_losses_and_gradients_equal_torchrls_td3loss(float64):
    """preset=reference with n = 1 is TD3 as TorchRL's TD3Loss computes it: losses and gradients to 1e-6."""
    agent = built("preset=reference", "network.policy_hidden=[16,16]", "network.critic_hidden=[32,32]")
    with torch.no_grad():  # targets apart from the online networks, and actions near +-1 so that clipping acts
        agent.policy.low[0].bias.copy_(torch.tensor([1.5, -1.5]))
        for p in (*agent.policy_target.parameters(), *agent.critic_target.parameters()):
            p.add_(0.01 * torch.randn_like(p))
    actor = TensorDictModule(FlatActor(agent.policy), in_keys=["observation", "goal"], out_keys=["action"])
    critic = ValueOperator(OneCritic(OBS + GOAL + ACTION, [32, 32]), in_keys=["observation", "goal", "action"])
    theirs = TD3Loss(
        actor,
        critic,
        action_spec=Bounded(-1.0, 1.0, shape=(ACTION,)),
        num_qvalue_nets=2,
        policy_noise=0.2,
        noise_clip=0.5,
        loss_function="l2",
    )
    theirs.make_value_estimator(ValueEstimators.TD0, gamma=agent.gamma)
    with torch.no_grad():  # the same weights: our twins' members are TD3Loss's stacked critics
        for _name, ours_params, their_params in (
            ("online", agent.critic, theirs.qvalue_network_params),
            ("target", agent.critic_target, theirs.target_qvalue_network_params),
        ):
            for i, layer in enumerate(ours_params.layers):
                their_params["module", "critic", "layers", str(i), "weight"].copy_(layer.weight[:, None])
                their_params["module", "critic", "layers", str(i), "bias"].copy_(layer.bias[:, None])
        for key, value in agent.policy_target.state_dict().items():
            theirs.target_actor_network_params["module", "policy", *key.split(".")].copy_(value)

    g = torch.Generator().manual_seed(5)
    batch = 16
    obs, nxt = torch.randn(batch, OBS, generator=g), torch.randn(batch, OBS, generator=g)
    action, reward = torch.rand(batch, ACTION, generator=g) * 2 - 1, torch.randn(batch, generator=g)
    goal = torch.ones(batch, GOAL)
    # Our sample-time item of a 1-step target: bootstrap at the next state, G = r, gamma^m = gamma.
    item = TensorDict(
        {
            "observation": obs[:, None],
            "action": action[:, None],
            "goal": goal,
            "boot_observation": nxt[:, None],
            "boot_plan_observation": nxt[:, None],
            "boot_position": torch.zeros(batch, 1, dtype=torch.long),
            "boot_return": reward[:, None],
            "boot_discount": torch.full((batch, 1), agent.gamma),
        },
        batch_size=[batch],
    )
    transition = TensorDict(
        {
            "observation": obs,
            "goal": goal,
            "action": action,
            "next": {
                "observation": nxt,
                "goal": goal,
                "reward": reward[:, None],
                "done": torch.zeros(batch, 1, dtype=torch.bool),
                "terminated": torch.zeros(batch, 1, dtype=torch.bool),
            },
        },
        batch_size=[batch],
    )
    torch.random.set_rng_state(agent.smoothing_generator.get_state())  # the same smoothing noise on both sides
    our_value, _ = agent.loss_module.value_loss(item)
    their_value, _ = theirs.value_loss(transition)
    our_actor, _ = agent.loss_module.actor_loss(item)
    their_actor, _ = theirs.actor_loss(transition)
    assert our_value.item() == pytest.approx(their_value.item(), rel=1e-6)
    assert our_actor.item() == pytest.approx(their_actor.item(), rel=1e-6)

    our_critic_grads = torch.autograd.grad(our_value, list(agent.critic.parameters()))
    their_critic = [theirs.qvalue_network_params["module", "critic", "layers", str(i)] for i in range(3)]
    their_critic_grads = torch.autograd.grad(
        their_value, [layer[name] for layer in their_critic for name in ("weight", "bias")]
    )
    for ours, their in zip(our_critic_grads, their_critic_grads):
        assert torch.allclose(ours, their[:, 0], rtol=1e-6, atol=1e-9)
    our_actor_grads = torch.autograd.grad(our_actor, list(agent.policy.parameters()))
    their_actor_grads = torch.autograd.grad(their_actor, list(theirs.actor_network_params.values(True, True)))
    assert len(our_actor_grads) == len(their_actor_grads)
    for ours, their in zip(our_actor_grads, their_actor_grads):
        assert torch.allclose(ours, their, rtol=1e-6, atol=1e-9)
    assert our_value.item() > 1e-3 and our_actor_grads[0].abs().max() > 1e-6  # a comparison that can fail


@pytest.mark.parametrize("agent_name", ["td3", "htd3"])
def test_an_agent_checkpoint_written_before_the_torchrl_modules_loads_and_continues(agent_name):
    """tests/fixtures/agent_checkpoints_e60455c.pt: agents' state_dicts as the code of commit e60455c saved them in
    checkpoint.pt ("agent"), the replay items it trained on, and what its next update gave."""
    saved = torch.load(FIXTURES / "agent_checkpoints_e60455c.pt", weights_only=False)[agent_name]
    agent = built(*saved["overrides"], seed=1)
    agent.load_state_dict(saved["agent"])
    items = TensorDict.from_dict(saved["items"])
    # To float32 rounding, not bitwise: the fixture was written on an Intel CPU with AVX-512, and on an AMD EPYC the
    # summed actor loss comes out 1 ulp apart (8e-8 relative), its parameters after the step 1.5e-8 apart.
    update = {name: float(value) for name, value in agent.update(items, train_actor=True).items()}
    assert update == pytest.approx(saved["next_update"], rel=1e-6, abs=0)
    for module, expected in (
        (agent.policy, saved["policy_after"]),
        (agent.policy_target, saved["policy_target_after"]),
    ):
        state = module.state_dict()
        assert state.keys() == expected.keys()
        assert all(torch.allclose(value, expected[key], rtol=1e-6, atol=1e-7) for key, value in state.items())


def test_the_exploring_policy_collects_with_torchrls_collector():
    """The default agent's exploring policy (n = 1; the collector steps the plan's one action) in a `Collector`."""
    cfg = composed("env.num_envs=2", "exploration.p_explore=0.5")
    env = build_env(cfg, seed=0)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    first_action = TensorDictModule(lambda plan: plan[:, 0], in_keys=["action"], out_keys=["action"])
    collector = Collector(
        env,
        TensorDictSequential(agent.actor, first_action),
        frames_per_batch=2 * 20,
        total_frames=2 * 20,
        auto_register_policy_transforms=False,
    )
    (batch,) = list(collector)
    collector.shutdown()
    assert batch.batch_size == (2, 20) and batch["action"].shape == (2, 20, env.action_dim)
    assert 0 < batch["explored"].float().mean() < 1 and torch.equal(batch["explored"], batch["on_actions"])
    assert torch.equal(batch["noise_norm"][..., 0] > 0, batch["explored"])  # eq. 6.19's noise where it explored
