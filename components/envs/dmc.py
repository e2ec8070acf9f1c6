"""dm_control suite tasks as one batched TorchRL env, a standard benchmark for checking every agent.

The TensorDict interface matches the platform's arm-and-buttons env ("observation", "goal", "success",
"toggles", "reward", done/terminated/truncated, all with batch size [N]) so one training loop drives
both; dmc has no goals or buttons, so "goal" is zero-width, "success" is always False and "toggles"
is zero.

All N worlds start and end their episodes together (fixed-length episodes, no terminal states), so
only full resets are supported and a partial reset mask is an error rather than a silent full reset.

Stepping is sequential by default: for the small suite models the per-step cost is dm_control's
Python-side work (observation dicts, reward shaping), which holds the GIL, so a thread pool only adds
overhead. Measured on 2 shared CPU cores, N=8, batched steps/s sequential vs 2 threads:
point_mass-easy 840 vs 420, cheetah-run 1120 vs 830. `num_threads > 0` enables a pool anyway, for
heavier models or more cores.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the dm_control import

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import torch
from dm_control import suite
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Binary, Bounded, Composite, Unbounded
from torchrl.envs import EnvBase

from components.registry import register


def parse_task(task: str) -> tuple[str, str]:
    """'cheetah-run' -> ('cheetah', 'run'); domains use underscores, so the first '-' splits."""
    domain, _, name = task.partition("-")
    if (domain, name) not in suite.ALL_TASKS:
        examples = ", ".join(f"{d}-{t}" for d, t in suite.BENCHMARKING[:8])
        raise ValueError(f"unknown dm_control task {task!r}; expected domain-task, e.g. {examples}, ...")
    return domain, name


class DMCBatchEnv(EnvBase):
    """N independent dm_control suite worlds (world i seeded with seed + i) stepped as batch [N].

    Actions in [-1, 1] are rescaled to the task's action bounds; each action is applied
    `action_repeat` times and the rewards summed. Episodes are truncated after `episode_steps`
    control steps (default: the task's own time limit / action_repeat); dm_control suite tasks
    never terminate, so done == truncated.
    """

    def __init__(
        self,
        task: str = "cheetah-run",
        num_envs: int = 40,
        seed: int = 0,
        action_repeat: int = 1,
        episode_steps: int | None = None,
        num_threads: int = 0,
    ):
        super().__init__(batch_size=torch.Size([num_envs]), device="cpu")
        domain, name = parse_task(task)
        if action_repeat < 1:
            raise ValueError(f"action_repeat must be >= 1, got {action_repeat}")
        self.task_name = task
        self.num_envs = num_envs
        self.action_repeat = action_repeat
        self._envs = [suite.load(domain, name, task_kwargs={"random": seed + i}) for i in range(num_envs)]
        env0 = self._envs[0]

        # dm_control marks the last step of its own time limit LAST and auto-resets on the next
        # call, so our episodes must fit inside it for the worlds to stay under our control.
        task_limit = int(env0._step_limit) // action_repeat
        self.episode_steps = task_limit if episode_steps is None else int(episode_steps)
        if not 1 <= self.episode_steps <= task_limit:
            raise ValueError(
                f"episode_steps must be in [1, {task_limit}] for {task} "
                f"with action_repeat={action_repeat}, got {episode_steps}"
            )
        self.control_period = env0.control_timestep() * action_repeat

        self._obs_keys = list(env0.observation_spec())  # fixed (dm_control's OrderedDict) order
        self.obs_dim = sum(int(np.prod(s.shape)) for s in env0.observation_spec().values())
        self.goal_dim = 0
        aspec = env0.action_spec()
        self.action_dim = int(np.prod(aspec.shape))
        self._act_low = np.asarray(aspec.minimum, dtype=np.float64).reshape(-1)
        self._act_high = np.asarray(aspec.maximum, dtype=np.float64).reshape(-1)
        self._act_shape = aspec.shape
        if np.max(np.abs([self._act_low, self._act_high])) > 1e3:  # lqr-*: bounds of +-1e10
            raise ValueError(f"{task} has effectively unbounded actions; rescaling [-1, 1] is meaningless")

        self._pool = ThreadPoolExecutor(num_threads) if num_threads > 0 else None
        self._obs = np.zeros((num_envs, self.obs_dim), dtype=np.float32)
        self._rew = np.zeros((num_envs, 1), dtype=np.float32)
        self._t = 0
        self._make_specs()

    def _make_specs(self) -> None:
        n = self.num_envs
        self.observation_spec = Composite(
            observation=Unbounded((n, self.obs_dim), dtype=torch.float32),
            goal=Unbounded((n, 0), dtype=torch.float32),
            success=Binary(n=1, shape=(n, 1), dtype=torch.bool),
            toggles=Unbounded((n, 1), dtype=torch.float32),
            shape=(n,),
        )
        self.action_spec = Bounded(-1.0, 1.0, (n, self.action_dim), dtype=torch.float32)
        self.reward_spec = Unbounded((n, 1), dtype=torch.float32)
        done = Binary(n=1, shape=(n, 1), dtype=torch.bool)
        self.done_spec = Composite(done=done, terminated=done.clone(), truncated=done.clone(), shape=(n,))

    def _flatten(self, i: int, obs) -> None:
        self._obs[i] = np.concatenate([np.asarray(obs[k], dtype=np.float64).ravel() for k in self._obs_keys])

    def _output(self, reward: bool) -> TensorDict:
        n = self.num_envs
        truncated = torch.full((n, 1), self._t >= self.episode_steps, dtype=torch.bool)
        out = {
            "observation": torch.from_numpy(self._obs.copy()),
            "goal": torch.zeros(n, 0),
            "success": torch.zeros(n, 1, dtype=torch.bool),
            "toggles": torch.zeros(n, 1),
            "done": truncated,
            "terminated": torch.zeros(n, 1, dtype=torch.bool),
            "truncated": truncated.clone(),
        }
        if reward:
            out["reward"] = torch.from_numpy(self._rew.copy())
        return TensorDict(out, batch_size=self.batch_size)

    def _map(self, fn, *args) -> None:
        if self._pool is None:
            for a in zip(*args):
                fn(*a)
        else:
            list(self._pool.map(fn, *args))

    def _reset_world(self, i: int) -> None:
        self._flatten(i, self._envs[i].reset().observation)

    def _step_world(self, i: int, action: np.ndarray) -> None:
        total = 0.0
        for _ in range(self.action_repeat):
            ts = self._envs[i].step(action)
            total += ts.reward
        self._rew[i, 0] = total
        self._flatten(i, ts.observation)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDict:
        if tensordict is not None and "_reset" in tensordict.keys():
            if not tensordict["_reset"].all():
                raise RuntimeError(
                    "DMCBatchEnv supports full resets only (all worlds share one episode "
                    "clock); got a partial '_reset' mask"
                )
        self._t = 0
        self._map(self._reset_world, range(self.num_envs))
        return self._output(reward=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDict:
        if self._t >= self.episode_steps:
            raise RuntimeError(f"episode over after {self.episode_steps} steps: call reset()")
        a = tensordict["action"].detach().to(torch.float64).clamp(-1.0, 1.0).numpy()
        a = self._act_low + (a + 1.0) * 0.5 * (self._act_high - self._act_low)
        self._map(self._step_world, range(self.num_envs), list(a.reshape(self.num_envs, *self._act_shape)))
        self._t += 1
        return self._output(reward=True)

    def _set_seed(self, seed: int | None) -> None:
        """Reseed each task's RandomState in place (world i -> seed + i); equivalent to a fresh load,
        because every episode starts from physics reset + task.initialize_episode(random)."""
        if seed is None:
            return
        for i, env in enumerate(self._envs):
            env.task.random.seed(seed + i)
        self._t = self.episode_steps  # a new seed starts a new episode: force a reset before stepping

    def rng_state(self) -> list:
        """The worlds' random states, for checkpoints (episodes start from a full physics reset)."""
        return [env.task.random.get_state() for env in self._envs]

    def set_rng_state(self, state: list) -> None:
        for env, world_state in zip(self._envs, state):
            env.task.random.set_state(world_state)
        self._t = self.episode_steps  # force a reset before stepping

    def render(self, index: int = 0, width: int = 320, height: int = 240, camera_id: int = 0) -> np.ndarray:
        """uint8 [height, width, 3] frame of world `index` from dm_control's physics renderer."""
        return self._envs[index].physics.render(height=height, width=width, camera_id=camera_id)

    def close(self, *, raise_if_closed: bool = True) -> None:
        if getattr(self, "_pool", None) is not None:
            self._pool.shutdown()
            self._pool = None
        for env in getattr(self, "_envs", []):
            env.close()
        super().close(raise_if_closed=raise_if_closed)


@register("env", "dmc", "dm_control suite task (env.task=domain-task, e.g. cheetah-run), N worlds batched")
def make_dmc(
    task: str = "cheetah-run",
    num_envs: int = 40,
    seed: int = 0,
    action_repeat: int = 1,
    episode_steps: int | None = None,
) -> DMCBatchEnv:
    return DMCBatchEnv(task, num_envs=num_envs, seed=seed, action_repeat=action_repeat, episode_steps=episode_steps)
