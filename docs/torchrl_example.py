"""The thesis's default agent with ada-step targets, from its TorchRL parts, trained by a plain TorchRL loop (no
platform): python docs/torchrl_example.py"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import torch  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402
from torchrl.data import LazyTensorStorage, ReplayBuffer  # noqa: E402
from torchrl.envs.utils import ExplorationType, set_exploration_type  # noqa: E402
from torchrl.objectives import SoftUpdate  # noqa: E402

from components.agents.config import TD3Config  # noqa: E402
from components.agents.learner import movement_items  # noqa: E402
from components.agents.losses import SequenceTD3Loss  # noqa: E402
from components.exploration import BernoulliGaussianNoise  # noqa: E402
from components.registry import get  # noqa: E402
from components.targets import CriticTarget  # noqa: E402


def main(episodes: int = 2, updates: int = 8, num_envs: int = 4) -> dict[str, float]:
    torch.manual_seed(0)
    env = get("env", "arm_buttons").factory(num_envs=num_envs, seed=0)  # a TorchRL EnvBase over num_envs worlds
    keys = {k: v for k, v in OmegaConf.load(ROOT / "conf/agent/td3.yaml").items() if k not in ("name", "bottleneck")}
    config = TD3Config(**keys)  # the YAML's keys are the config's fields
    net_keys = {k: v for k, v in OmegaConf.load(ROOT / "conf/network/mlp.yaml").items() if k != "name"}
    nets = get("network", "mlp").factory(env.obs_dim, env.goal_dim, env.action_dim, 1, 200, **net_keys)
    policy, critic = nets.policy, nets.critic  # TensorDictModules: (observation, goal) -> z, plan; Q values
    actor = BernoulliGaussianNoise(p_explore=0.1).explorative(policy, policy.decode)  # TensorDictSequential
    target_rule = CriticTarget("ada_step", alpha="soft")  # eq. 6.20: TD(lambda) with lambda_i = 1 - alpha_i
    loss = SequenceTD3Loss(policy, critic, config, target_rule, torch.Generator().manual_seed(2))
    updater = SoftUpdate(loss, tau=config.tau)
    critic_optimizer = config.make_optimizer(critic.parameters(), nets.critic_lr)
    policy_optimizer = config.make_optimizer(policy.parameters(), nets.policy_lr)
    buffer = ReplayBuffer(storage=LazyTensorStorage(100000), batch_size=config.batch_size)
    for _ in range(episodes):
        td, steps = env.reset(), []
        for _ in range(env.episode_steps):
            with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
                plan = actor(td.select("observation", "goal"))
            plan["action"], plan["noise_norm"] = plan["action"][:, 0], plan["noise_norm"][:, 0]  # n = 1
            nxt = env.step(td.set("action", plan["action"]))["next"]
            steps.append(plan.update(reward=nxt["reward"][:, 0], next_observation=nxt["observation"]))
            td = nxt.select("observation", "goal")
        with torch.no_grad():  # store, with the critic targets computed now by the target networks (insertion)
            buffer.extend(movement_items(torch.stack(steps, 1), 1, target_rule, config.gamma, loss))
        for _ in range(updates):  # critic step, actor step, soft update
            batch = buffer.sample()
            critic_loss = loss.value_loss(batch)[0]
            critic_optimizer.zero_grad()
            critic_loss.backward()
            critic_optimizer.step()
            actor_loss = loss.actor_loss(batch)[0]
            policy_optimizer.zero_grad()
            actor_loss.backward()
            policy_optimizer.step()
            updater.step()
    return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(), "items": len(buffer)}


if __name__ == "__main__":
    print(main())
