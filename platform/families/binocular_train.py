"""One Chapter 5 online run, top to bottom (section 5.4.2): N binocular worlds, two pathways' autoencoders and one
DQN critic per joint (components/agents/aec.py), rewarded by the improvement of the reconstruction (eq. 5.15).

An episode: all N worlds reset together and run `env.episode_steps` (10) iterations of the epsilon-greedy policy;
its N x 10 transitions (previous images, images, action, next images) go into the replay buffer (1000), then the
learner takes `updates_per_episode` Adam steps on batches of 200 drawn uniformly from it. The thesis: "each time an
episode is simulated, all its transitions are placed in a replay buffer ... and a batch of data is then sampled",
so one update per episode (`updates_per_episode: 1`); more is a budget choice of a sweep.

The magnocellular pathway reads the frame before as well: within an episode the previous iteration's images; at a
reset, which has no frame before, the reset frame itself (a still scene), as the world's first step has no motion
to see yet. The rewards are computed at update time from the buffer's images (components/agents/aec.py).

Every `eval_every` episodes (and before the first) the training pauses for the two test sets of section 5.4.2,
each on `evaluation.stimuli` textures with the screen `evaluation.distance` m away, one joint at a time with the
other errors 0 (components/envs/binocular/controlled.py):
- the behaviour set: the greedy policy for `evaluation.iterations` iterations from initial errors evenly spaced
  in [-4, 4] px (pan, tilt: px/iteration; vergence: px) and [-5, 5] deg (cyclovergence); the absolute error after
  `env.episode_steps` iterations is Fig. 5.7's, the whole trajectories Fig. 5.8's (the evaluations between the
  first and the last run only the `env.episode_steps` iterations Fig. 5.7 needs);
- the controlled-error set: the reconstruction error l (eq. 5.12) per stimulus and the greedy action at errors
  evenly spaced over the same ranges (Figs. 5.5, 5.6).
Each evaluation's quantiles of the episode-end errors are logged as metrics; the whole test sets of the first
evaluation (untrained: the random-weights control) and of the last are saved beside the run.

The run checkpoints at episode ends and resumes from there exactly: the checkpoint holds torch's generator (the
exploration draws from it), the buffer's and the world's.
"""

from __future__ import annotations

import dataclasses
from platform.build import build
from platform.config import ConfigError

import numpy as np
import torch
from omegaconf import DictConfig
from tensordict import TensorDict
from torchrl.envs.utils import ExplorationType, set_exploration_type

from components.agents.aec import JOINT_PATHWAY, JOINTS, AECLearner
from components.envs.binocular import BinocularEnv
from components.envs.binocular.controlled import controlled_start, controlled_views

# the initial errors of the behaviour set and the errors of the controlled set (section 5.4.2, Figs. 5.5-5.8)
ERROR_RANGE = {"pan": 4.0, "tilt": 4.0, "vergence": 4.0, "cyclovergence": 5.0}
QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)  # of the episode-end |error|: Fig. 5.7's median and shaded spread


@dataclasses.dataclass(frozen=True)
class EvaluationConfig:
    """The test sets of section 5.4.2: 20 stimuli on a screen 2 m away (the thesis's), `starts` initial errors
    and `points` controlled errors per joint (not in the thesis), `iterations` of behaviour (Fig. 5.8: 20)."""

    stimuli: int = 20
    distance: float = 2.0
    starts: int = 9
    points: int = 17
    iterations: int = 20

    def __post_init__(self):
        for key, low in (("stimuli", 1), ("starts", 2), ("points", 2), ("iterations", 1)):
            value = getattr(self, key)
            if not isinstance(value, int) or isinstance(value, bool) or value < low:
                raise ConfigError(f"evaluation.{key}: expected an int >= {low}, got {value!r}")
        if not isinstance(self.distance, (int, float)) or isinstance(self.distance, bool) or self.distance <= 0:
            raise ConfigError(f"evaluation.distance: expected a number > 0 (m), got {self.distance!r}")


@dataclasses.dataclass
class Agent:
    """What a checkpoint saves of the learning side: the learner and its optimiser."""

    learner: AECLearner
    device: torch.device = torch.device("cpu")

    def state_dict(self) -> dict:
        return {"learner": self.learner.state_dict(), "optimizer": self.learner.optimizer.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.learner.load_state_dict(state["learner"])
        self.learner.optimizer.load_state_dict(state["optimizer"])


def build_learner(cfg: DictConfig) -> AECLearner:
    parvo = build("aec_encoder", "parvo", cfg.parvo).module.config
    magno = build("aec_encoder", "magno", cfg.magno).module.config
    return build("aec_learner", "aec_learner", cfg.aec_learner, parvo=parvo, magno=magno)


def build_run(cfg: DictConfig):
    """The world, the learner, its buffer and the test sets' config from their groups (each bad key: one
    ConfigError line)."""
    torch.manual_seed(cfg.seed)  # the networks' initialisation
    env = build("env", "env", cfg.env, seed=cfg.seed)
    learner = build_learner(cfg)
    for name in ("parvo", "magno"):
        if cfg[name].resolution != env.spec.resolution:
            raise ConfigError(
                f"{name}.resolution: {cfg[name].resolution} px, but the world's images are {env.spec.resolution} px"
            )
    if env.num_envs * env.spec.episode_steps > learner.config.buffer_size:
        raise ConfigError(
            f"aec_learner.buffer_size: an episode's {env.num_envs} x {env.spec.episode_steps} transitions do not "
            f"fit in {learner.config.buffer_size}"
        )
    unknown = sorted(set(cfg.evaluation) - {field.name for field in dataclasses.fields(EvaluationConfig)})
    if unknown:
        raise ConfigError(
            f"evaluation.{unknown[0]}: not a key of evaluation (stimuli, distance, starts, points, iterations)"
        )
    evaluation = EvaluationConfig(**cfg.evaluation)
    if evaluation.stimuli > env.bank.shape[0]:
        raise ConfigError(f"evaluation.stimuli: the world has {env.bank.shape[0]} textures, got {evaluation.stimuli}")
    if evaluation.iterations < env.spec.episode_steps:
        raise ConfigError(
            f"evaluation.iterations: at least an episode ({env.spec.episode_steps}), got {evaluation.iterations}"
        )
    buffer = learner.make_buffer()
    buffer.seed(cfg.seed)
    return env, Agent(learner), buffer, evaluation


def run_episode(env: BinocularEnv, learner: AECLearner, buffer, updates: int) -> dict[str, float]:
    """One episode of N worlds, then `updates` learner updates; the episode's training statistics."""
    state = env.reset()
    previous = state["images"]  # a reset has no frame before: the magnocellular pathway sees a still scene
    for _ in range(env.spec.episode_steps):
        observation = TensorDict(previous_images=previous, images=state["images"], batch_size=env.batch_size)
        with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
            action = learner.policy(observation.clone(False))["action"]  # the policy writes its codes into its input
        after = env.step(TensorDict(action=action, batch_size=env.batch_size))["next"]
        buffer.extend(observation.set("action", action).set(("next", "images"), after["images"]))
        previous, state = state["images"], after
    end = state["joint_errors"].abs()
    statistics = {f"train_{joint}_abs_error": end[:, j].mean().item() for j, joint in enumerate(JOINTS)}
    sums: dict[str, float] = {}
    for _ in range(updates):
        for name, value in learner.update(buffer.sample(learner.config.batch_size)).items():
            sums[name] = sums.get(name, 0.0) + value.item()
    return statistics | {name: total / updates for name, total in sums.items()}


def evenly_spaced(joint: str, count: int) -> torch.Tensor:
    return torch.linspace(-ERROR_RANGE[joint], ERROR_RANGE[joint], count, dtype=torch.float64)


def greedy(learner: AECLearner, previous: torch.Tensor, images: torch.Tensor) -> TensorDict:
    """The learner's codes, losses and greedy action [N, 4] on a batch of views."""
    observation = TensorDict(previous_images=previous, images=images, batch_size=images.shape[:1])
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        return learner.policy(observation)


def behaviour(
    eval_env: BinocularEnv, learner: AECLearner, evaluation: EvaluationConfig, joint: str, iterations: int
) -> np.ndarray:
    """The behaviour set of one joint: its error [starts x stimuli, 1 + iterations] along the greedy episodes
    from each initial error (start-major) on each stimulus."""
    starts = evenly_spaced(joint, evaluation.starts).repeat_interleave(evaluation.stimuli)
    textures = torch.arange(evaluation.stimuli).repeat(evaluation.starts)
    previous, state = controlled_start(eval_env, joint, starts, evaluation.distance, textures)
    j = JOINTS.index(joint)
    errors = [state["joint_errors"][:, j]]
    for _ in range(iterations):
        action = greedy(learner, previous, state["images"])["action"]
        after = eval_env.step(TensorDict(action=action, batch_size=eval_env.batch_size))["next"]
        previous, state = state["images"], after
        errors.append(state["joint_errors"][:, j])
    return torch.stack(errors, 1).double().numpy()


def controlled(eval_env: BinocularEnv, learner: AECLearner, evaluation: EvaluationConfig, joint: str) -> dict:
    """The controlled-error set of one joint: l [points, stimuli] (eq. 5.12, its pathway's) and the greedy action
    index [points, stimuli] at each error (point-major) on each stimulus."""
    errors = evenly_spaced(joint, evaluation.points)
    repeated = errors.repeat_interleave(evaluation.stimuli)
    textures = torch.arange(evaluation.stimuli).repeat(evaluation.points)
    distance = torch.full_like(repeated, evaluation.distance)
    previous, images = controlled_views(eval_env.renderer, eval_env.spec, joint, repeated, distance, textures)
    out = greedy(learner, previous.to(eval_env.device), images.to(eval_env.device))
    shape = (evaluation.points, evaluation.stimuli)
    return {
        "errors": errors.tolist(),
        "loss": out[JOINT_PATHWAY[joint], "loss"].reshape(shape).tolist(),
        "action": out["action"][:, JOINTS.index(joint)].reshape(shape).tolist(),
    }


def make_eval_env(cfg: DictConfig, env: BinocularEnv, evaluation: EvaluationConfig) -> BinocularEnv:
    """The test sets' worlds: one per (initial error, stimulus), as long as `evaluation.iterations`, with the
    training world's spec otherwise."""
    spec = dataclasses.replace(env.spec, episode_steps=evaluation.iterations)
    return BinocularEnv(evaluation.starts * evaluation.stimuli, cfg.seed, spec, env.device)


def evaluate(
    eval_env: BinocularEnv, learner: AECLearner, evaluation: EvaluationConfig, episode_steps: int, whole: bool
):
    """Both test sets for every joint: Fig. 5.7's quantiles of the |error| after `episode_steps` iterations (the
    metrics) and the sets themselves (Figs. 5.5, 5.6, 5.8). The behaviour runs `evaluation.iterations` iterations
    if `whole` (the first and the last evaluation, whose sets are kept), else the `episode_steps` Fig. 5.7 needs."""
    metrics, sets = {}, {}
    for joint in JOINTS:
        iterations = evaluation.iterations if whole else episode_steps
        trajectory = behaviour(eval_env, learner, evaluation, joint, iterations)
        end = np.abs(trajectory[:, episode_steps])
        for q in QUANTILES:
            metrics[f"{joint}_abs_error_q{int(q * 100):02d}"] = float(np.quantile(end, q))
        sets[joint] = {"behaviour": trajectory.tolist(), **controlled(eval_env, learner, evaluation, joint)}
    return metrics, sets
