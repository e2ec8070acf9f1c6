"""One Chapter 4 run, top to bottom (section 4.2.2): a goal-free learner in the two-arms-and-cubes world, rewarded
by a forward model's prediction error (components/intrinsic.py), with the contacts of every control step logged.

An iteration is one control step of the N worlds: act (uniform-random for the first `learner.random_steps`), step
the worlds, reward the N transitions with the model's error on their true next states and train the model on
them, store them, then `learner.updates_per_step` learner updates on replay batches. An episode (200 iterations,
all worlds reset together) is one point of Fig. 4.1's curves: the fraction of its N x 200 control steps with an
arm-cube and with an arm-arm contact. The run checkpoints at episode ends (every `checkpoint_every` episodes) and
resumes from there exactly: the checkpoint holds torch's generator, which the policies' noise and the replay
sampling draw from, and the world's, which its resets draw from.
"""

from __future__ import annotations

import dataclasses
from platform.build import build

import torch
from omegaconf import DictConfig
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from components.agents.online import OnlineLearner
from components.intrinsic import ERROR, PredictionErrorReward

TRANSITION_KEYS = ("observation", "action", ("next", "observation"), ("next", "reward"), ("next", "terminated"))
# the arm joints' velocities in the world's observation (cos q, sin q, then q' / top speed, 4 joints each)
ARM_SPEED = slice(8, 12)


@dataclasses.dataclass
class Curious:
    """What a checkpoint saves of the learning side: the learner and the forward model with its optimiser."""

    learner: OnlineLearner
    reward: PredictionErrorReward
    device: torch.device = torch.device("cpu")

    def state_dict(self) -> dict:
        return {
            "learner": self.learner.state_dict(),
            "model": self.reward.state_dict(),
            "model_optimizer": self.reward.optimizer.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.learner.load_state_dict(state["learner"])
        self.reward.load_state_dict(state["model"])
        self.reward.optimizer.load_state_dict(state["model_optimizer"])


def build_run(cfg: DictConfig):
    """The world, the reward and the learner of a run from their groups (each bad key: one ConfigError line)."""
    torch.manual_seed(cfg.seed)  # the networks' initialisation
    env = build("env", "env", cfg.env, seed=cfg.seed)
    reward = build("intrinsic", "intrinsic", cfg.intrinsic, observation_dim=env.obs_dim, action_dim=env.action_dim)
    learner = build("learner", "learner", cfg.learner, observation_dim=env.obs_dim, action_dim=env.action_dim)
    buffer = TensorDictReplayBuffer(
        storage=LazyTensorStorage(learner.config.buffer_size), batch_size=learner.config.batch_size
    )
    return env, Curious(learner, reward), buffer


def run_episode(env, curious: Curious, buffer, iteration: int) -> tuple[dict[str, float], int]:
    """One episode of N worlds with learning after every control step; its Fig. 4.1 statistics and the
    iteration count after it."""
    learner, config = curious.learner, curious.learner.config
    state = env.reset()
    sums = {"cube_contact": 0.0, "self_contact": 0.0, "reward": 0.0, "arm_speed": 0.0}
    errors, updates = [], {}
    for _ in range(env.episode_steps):
        observation = state["observation"]
        if iteration < config.random_steps:
            action = torch.rand(env.num_envs, env.action_dim) * 2 - 1
        else:
            action = learner.act(observation, explore=True)
        step = env.step(TensorDict(observation=observation, action=action, batch_size=env.batch_size))
        curious.reward(step)  # ("next", "reward") := the intrinsic reward; the model learns from these N steps
        buffer.extend(step.select(*TRANSITION_KEYS).clone())
        after = step["next"]
        errors.append(after[ERROR[1]].squeeze(-1))
        sums["cube_contact"] += after["cube_contact"].float().mean().item()
        sums["self_contact"] += after["self_contact"].float().mean().item()
        sums["reward"] += after["reward"].mean().item()
        sums["arm_speed"] += after["observation"][:, ARM_SPEED].abs().mean().item()
        iteration += 1
        if iteration > config.random_steps:
            for _ in range(config.updates_per_step):
                for name, value in learner.update(buffer.sample()).items():
                    updates[name] = updates.get(name, 0.0) + value
        state = after
    statistics = {name: total / env.episode_steps for name, total in sums.items()}
    error = torch.stack(errors)
    statistics |= {"prediction_error": error.mean().item(), "prediction_error_std": error.std().item()}
    steps_updated = max(1, min(env.episode_steps, iteration - config.random_steps) * config.updates_per_step)
    statistics |= {name: total / steps_updated for name, total in updates.items()}
    return statistics, iteration


@dataclasses.dataclass
class GreedyActor:
    """A trained run's learner as `platform.render` films it: its noiseless actions, one per control step."""

    learner: OnlineLearner
    n_actions: int = 1

    @classmethod
    def of(cls, cfg: DictConfig, env, state: dict) -> GreedyActor:
        learner = build("learner", "learner", cfg.learner, observation_dim=env.obs_dim, action_dim=env.action_dim)
        learner.load_state_dict(state["learner"])
        return cls(learner)

    def act(self, observation: torch.Tensor, goal: torch.Tensor, explore: bool) -> dict[str, torch.Tensor]:
        return {"action": self.learner.act(observation, explore)[:, None]}
