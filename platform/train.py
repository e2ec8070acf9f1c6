"""One training run, top to bottom: the thesis's schedule (facts file, "Training schedule") or TD3's.

Rounds of N parallel episodes. Every `eval_every_rounds` rounds, before that round's collection, one
noiseless episode per env is evaluated and the run checkpoints. The episodes become replay items and the
learner takes critic steps until every item collected so far was used `critic_uses_per_item` times on
average: all of them after the round (`agent.schedule=rounds`, the thesis code), or a few after every
`agent.update_every_steps` control steps (`interleaved`, TD3 as in Fujimoto et al. 2018). Metrics go to
`metrics.jsonl` in the run directory and to MLflow.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from pathlib import Path
from platform.build import ConfigError, build_agent, build_buffer, build_env, resolve_seed_updates
from platform.checkpoint import (
    CHECKPOINT,
    computation,
    load_checkpoint,
    loadable_checkpoint,
    previous_of,
    save_checkpoint,
)
from platform.run import claimed_runs
from platform.tracking import RunTracker
from typing import Protocol, runtime_checkable

import torch
from omegaconf import DictConfig
from tensordict import TensorDict
from tqdm import tqdm

from components.agents.stacked import StackedLearners
from components.exploration import BernoulliGaussianNoise
from components.targets import CriticTarget

EVAL_METRICS = (
    "success",
    "success_final",
    "return",
    "toggles_per_episode",
    "saturated_actions",
    "dead_tanh_fraction",
    "median_abs_pre_tanh",
)
# |a| at which an action counts as at its limit in `saturated_actions` (the tanh output, not yet exactly 1)
NEAR_LIMIT = 0.99
# The run's seed s initialises the networks and the env; the agent's streams take s + 1 (exploration) and s + 2
# (target smoothing; `components.agents.learner`), the replay buffer's s + 3, so no two streams draw alike.
BUFFER_SEED_OFFSET = 3


@runtime_checkable
class Env(Protocol):
    """What the loop needs from an environment (a TorchRL `EnvBase` over N worlds): N synchronous episodes of
    `episode_steps` control steps; reset() and step() give "observation", "goal", "reward", "success", "toggles"."""

    num_envs: int
    episode_steps: int
    obs_dim: int
    goal_dim: int
    action_dim: int
    batch_size: torch.Size

    def reset(self) -> TensorDict: ...
    def step(self, tensordict: TensorDict) -> TensorDict: ...
    def rng_state(self): ...
    def set_rng_state(self, state) -> None: ...
    def close(self) -> None: ...


@runtime_checkable
class Agent(Protocol):
    """What the loop needs from an agent (`components.agents`): its schedule (`agent.*` keys), acting, turning
    episodes into replay items, and one update (critic step, actor step, soft target update)."""

    n_actions: int
    batch_size: int
    device: torch.device
    schedule: str
    update_every_steps: int
    random_warmup_steps: int
    target_rule: CriticTarget
    exploration: BernoulliGaussianNoise

    def seed(self, seed: int) -> None: ...
    def act(self, observation: torch.Tensor, goal: torch.Tensor, explore: bool) -> TensorDict: ...
    def make_items(self, episode: TensorDict) -> TensorDict: ...
    def updates_due(self, items_collected: int, updates_done: int) -> int: ...
    def trains_actor(self, round_index: int, update_index: int) -> bool: ...
    def update(self, batch: TensorDict, train_actor: bool) -> dict[str, torch.Tensor]: ...
    def state_dict(self) -> dict: ...
    def load_state_dict(self, state: dict) -> None: ...


class EpisodeRecord:
    """The steps and movements of one synchronous episode in each of the N envs, as they happen."""

    def __init__(self, goal: torch.Tensor, n_actions: int):
        self.goal, self.n_actions = goal, n_actions
        self.steps: list[dict[str, torch.Tensor]] = []
        self.movements: list[dict[str, torch.Tensor]] = []

    def episode(self, first_movement: int = 0, end_movement: int | None = None) -> TensorDict:
        """Movements [first, end) as steps [N, T]: what `agent.make_items` turns into replay items."""
        n = self.n_actions
        movements = self.movements[first_movement:end_movement]
        steps = self.steps[first_movement * n : (first_movement + len(movements)) * n]
        episode = TensorDict(
            {key: torch.stack([s[key] for s in steps], dim=1) for key in steps[0]},
            batch_size=[self.goal.shape[0], len(steps)],
        )
        episode["goal"] = self.goal[:, None].expand(-1, len(steps), -1)
        # Movement-level facts (the noise, the executed z), repeated over the movement's steps.
        episode["explored"] = torch.stack([m["explored"] for m in movements], 1).repeat_interleave(n, 1)
        episode["noise_norm"] = torch.cat([m["noise_norm"] for m in movements], 1)
        episode["on_z"] = torch.stack([m["on_z"] for m in movements], 1).repeat_interleave(n, 1)
        episode["z"] = torch.stack([m["z"] for m in movements], 1).repeat_interleave(n, 1)
        return episode


def uniform_random_plan(plan: dict[str, torch.Tensor], generator: torch.Generator) -> dict[str, torch.Tensor]:
    """TD3's warm-up: uniform-random actions in [-1, 1] instead of the policy's, marked as explored on the actions
    with the deviation from the greedy plan as the noise (so ada-step bootstraps there)."""
    greedy = plan["action"]
    action = torch.rand(greedy.shape, generator=generator) * 2.0 - 1.0
    explored = torch.ones(greedy.shape[0], dtype=torch.bool)
    return {
        **plan,
        "action": action,
        "explored": explored,
        "on_z": ~explored,
        "on_actions": explored,
        "noise_norm": (action - greedy).norm(dim=-1),
    }


@torch.no_grad()
def run_episodes(
    env,
    agent,
    explore: bool,
    warmup_movements: int = 0,
    after_movement: Callable[[EpisodeRecord, int], None] | None = None,
) -> tuple[TensorDict, dict[str, float]]:
    """One synchronous episode in each of the N envs; returns the steps [N, T] and episode statistics.

    The first `warmup_movements` movements act uniformly at random; `after_movement(record, m)` is called after
    each movement's steps (the interleaved schedule stores and updates there)."""
    each_movement = None if after_movement is None else lambda records, m: after_movement(records[0], m)
    return run_lockstep_episodes([env], [agent], explore, warmup_movements, each_movement)[0]


@torch.no_grad()
def run_lockstep_episodes(
    envs: list,
    agents: list,
    explore: bool,
    warmup_movements: int = 0,
    after_movement: Callable[[list[EpisodeRecord], int], None] | None = None,
) -> list[tuple[TensorDict, dict[str, float]]]:
    """`run_episodes` for K runs in lock-step (`seeds_per_process=K`), each its own env and agent: every run
    makes movement m before `after_movement(records, m)`, so the K learners' updates can run as one."""
    starts = [env.reset() for env in envs]
    goals = [td["goal"] for td in starts]
    success_any = [td["success"].squeeze(-1).clone() for td in starts]  # the thesis code counts the first one too
    records = [EpisodeRecord(goal, agent.n_actions) for goal, agent in zip(goals, agents)]
    observations = [td["observation"] for td in starts]
    last = [None] * len(envs)
    for m in range(envs[0].episode_steps // agents[0].n_actions):
        for k, (env, agent, record) in enumerate(zip(envs, agents, records)):
            plan = agent.act(observations[k], goals[k], explore)
            if m < warmup_movements:
                plan = uniform_random_plan(plan, agent.exploration.generator)
            record.movements.append(plan)
            for i in range(agent.n_actions):
                nxt = env.step(TensorDict(action=plan["action"][:, i], batch_size=env.batch_size))["next"]
                record.steps.append(
                    {
                        "observation": observations[k],
                        "action": plan["action"][:, i],
                        "reward": nxt["reward"].squeeze(-1),
                        "next_observation": nxt["observation"],
                        "toggles": nxt["toggles"].squeeze(-1),
                    }
                )
                success_any[k] |= nxt["success"].squeeze(-1)
                observations[k] = nxt["observation"]
            last[k] = nxt
        if after_movement is not None:
            after_movement(records, m)
    return [episode_statistics(record, success, nxt) for record, success, nxt in zip(records, success_any, last)]


def episode_statistics(record: EpisodeRecord, success_any: torch.Tensor, last: TensorDict):
    episode = record.episode()
    on_z = torch.stack([m["on_z"] for m in record.movements], 1)
    on_actions = torch.stack([m["on_actions"] for m in record.movements], 1)
    # The greedy plan's pre-activations: where float32 tanh is exactly +-1, the actor's gradient is exactly zero.
    pre_tanh = torch.stack([m["pre_tanh"] for m in record.movements], 1)
    stats = {
        "success": success_any.float().mean().item(),
        "success_final": last["success"].float().mean().item(),
        "return": episode["reward"].sum(1).mean().item(),
        "toggles_per_episode": episode["toggles"].sum(1).mean().item(),
        "saturated_actions": (episode["action"].abs() >= NEAR_LIMIT).float().mean().item(),
        "dead_tanh_fraction": (torch.tanh(pre_tanh).abs() == 1.0).float().mean().item(),
        "median_abs_pre_tanh": pre_tanh.abs().median().item(),
        "explore_fraction": (on_z | on_actions).float().mean().item(),
        "noise_on_z_fraction": on_z.float().mean().item(),
        "noise_on_actions_fraction": on_actions.float().mean().item(),
    }
    return episode, stats


class RoundUpdates:
    """The replay buffers and the learners' steps of a round, with the counters they advance and what they
    logged: one run's, or K runs' in lock-step (`seeds_per_process=K`, their steps stacked in `stack`).

    The replay ratio counts the items stored after the warm-up (`learning_start_items`), so steps start with the
    first item past it, as in SB3; a batch drawn from fewer items repeats them. (The thesis code starts once the
    buffer holds a batch, which its first round always does.) Waiting for a full batch instead would make the
    interleaved schedule catch up on every step due so far in one burst on the same few items.
    """

    def __init__(self, agents: list, buffers: list, counters: dict, learning_start_items: int, stack=None):
        self.agents, self.buffers, self.counters = agents, buffers, counters
        self.learning_start_items, self.stack = learning_start_items, stack
        # per run, on the agents' device, read once per round (`means`)
        self.losses: list[dict[str, list[torch.Tensor]]] = [{} for _ in agents]
        self.seconds = 0.0

    def store(self, episodes: list[TensorDict]) -> None:
        """Episodes become replay items. Under `target.timing=insertion` (the thesis code) their critic targets are
        computed here, once, with the target networks of this moment; under `sample` each item keeps where its
        target bootstraps, and the critic step recomputes it. Each episode goes to its agent's device in one copy."""
        for agent, buffer, episode in zip(self.agents, self.buffers, episodes):
            items = agent.make_items(episode.to(agent.device))
            buffer.extend(items)
        self.counters["items"] += items.batch_size[0]

    def update(self, round_index: int) -> None:
        """The critic steps due now, each on one sampled batch per run: `agent.update` (or the stack's, for K runs)
        takes the critic step (on the stored targets, or on targets recomputed with today's target networks), the
        actor step where `trains_actor` says, and the soft target update."""
        agent, counters = self.agents[0], self.counters
        if not len(self.buffers[0]):
            return
        started = time.perf_counter()
        with torch.enable_grad():  # the interleaved schedule steps from inside the no-grad collection
            for _ in range(
                agent.updates_due(max(0, counters["items"] - self.learning_start_items), counters["updates"])
            ):
                train_actor = agent.trains_actor(round_index, counters["updates"])
                batches = [buffer.sample(agent.batch_size) for buffer in self.buffers]
                if self.stack is not None:
                    metrics = self.stack.update(batches, train_actor)
                else:  # a loop, not a comprehension, whose frame would stand between the loop and each step
                    metrics = []
                    for own_agent, batch in zip(self.agents, batches):
                        metrics.append(own_agent.update(batch, train_actor))
                for losses, values in zip(self.losses, metrics):
                    for key, value in values.items():
                        losses.setdefault(key, []).append(value)
                counters["updates"] += 1
        if agent.device.type == "cuda":
            torch.cuda.synchronize(agent.device)  # once per call, so that the seconds hold the device's work
        self.seconds += time.perf_counter() - started

    def means(self) -> list[dict[str, float]]:
        """Per run, each logged value's mean over the round's updates, read from the device in one transfer."""
        logged = [value for losses in self.losses for values in losses.values() for value in values]
        numbers = iter(torch.stack(logged).tolist() if logged else [])
        return [
            {key: sum(next(numbers) for _ in values) / len(values) for key, values in losses.items()}
            for losses in self.losses
        ]


def stores_each_movement(agent) -> bool:
    """A 1-step target needs only the movement's own next state, so its items can be stored as soon as the
    movement ends; an ada-step target runs back from the episode's end, so its items wait for it."""
    return agent.target_rule.name == "one_step"


def train_round(envs: list, agents: list, learner: RoundUpdates, round_index: int) -> list[dict[str, float]]:
    """One round of the training step, top to bottom: collect an episode per env (`run_lockstep_episodes`, the
    agent's exploring policy), store it as replay items (`RoundUpdates.store`: the critic targets are computed
    there under `target.timing=insertion`), then each update due: critic step, actor step, soft target update
    (`RoundUpdates.update` -> `agent.update`). Under `agent.schedule=interleaved` the store and the updates also
    happen after movements, inside the collection. Per run (K in lock-step), its round's metrics."""
    agent, env = agents[0], envs[0]
    movements = env.episode_steps // agent.n_actions
    first_movement = round_index * movements  # movements per env so far, for the warm-up
    warmup_movements = max(0, math.ceil(agent.random_warmup_steps / agent.n_actions) - first_movement)
    after_movement = None
    if agent.schedule == "interleaved":
        stored = {"movements": 0}

        def store_and_step(records: list[EpisodeRecord], m: int) -> None:
            if stores_each_movement(agent):
                learner.store([record.episode(stored["movements"], m + 1) for record in records])
                stored["movements"] = m + 1
            steps_before, steps_now = (first_movement + m) * agent.n_actions, (first_movement + m + 1) * agent.n_actions
            if steps_now // agent.update_every_steps > steps_before // agent.update_every_steps:
                learner.update(round_index)

        after_movement = store_and_step

    started = time.perf_counter()
    collected = run_lockstep_episodes(
        envs, agents, explore=True, warmup_movements=warmup_movements, after_movement=after_movement
    )
    collect_seconds = time.perf_counter() - started - learner.seconds  # without the steps taken in between
    if agent.schedule == "rounds" or not stores_each_movement(agent):
        learner.store([episode for episode, _ in collected])
    learner.update(round_index)
    speed = {  # each run's own: its worlds' steps and its learner's updates
        "speed/env_steps_per_s": env.num_envs * env.episode_steps / collect_seconds,
        "speed/updates_per_s": len(learner.losses[0].get("critic_loss", [])) / learner.seconds
        if learner.seconds
        else 0.0,
    }
    return [
        {
            **{f"train/{k}": v for k, v in collection.items()},
            **{f"train/{k}": v for k, v in means.items()},
            **speed,
        }
        for (_, collection), means in zip(collected, learner.means())
    ]


def show_progress(progress: tqdm, evaluation: dict[str, float], speed: dict[str, float]) -> None:
    progress.set_postfix(
        success=f"{evaluation.get('success', float('nan')):.2f}",
        ret=f"{evaluation.get('return', float('nan')):.1f}",
        dead=f"{evaluation.get('dead_tanh_fraction', float('nan')):.2f}",
        env_sps=f"{speed.get('speed/env_steps_per_s', float('nan')):.0f}",
        upd_s=f"{speed.get('speed/updates_per_s', float('nan')):.1f}",
        refresh=True,
    )


def build_run(cfg: DictConfig) -> tuple[Env, Agent, object]:
    """The run's components, seeded: the networks by the run's seed, each random stream by its own offset."""
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)  # network initialisation
    env = build_env(cfg, seed=cfg.seed)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    agent.seed(cfg.seed)
    buffer = build_buffer(cfg)
    buffer.seed(cfg.seed + BUFFER_SEED_OFFSET)
    return env, agent, buffer


def resume_or_start(checkpoint: Path, resume: bool, agent: Agent, buffer, env: Env, tracker: RunTracker) -> dict:
    """The counters to go on from: the checkpoint's (agent, buffer and env randomness restored) or a fresh start's."""
    if resume and checkpoint.exists():
        source = loadable_checkpoint(checkpoint)  # checkpoint.pt, or the previous one where the latest is damaged
        counters = load_checkpoint(source, agent, buffer, env)
        tracker.truncate_history(counters["episodes"])
        # Where it picked up, in the log and in MLflow: a resumed run must be told apart from one restarted.
        print(f"resumed from {source} at {counters['episodes']} episodes (round {counters['round']})", flush=True)
        tracker.set_tags({"resumed_from_episodes": counters["episodes"]})
        return counters
    tracker.truncate_history(-1)  # a fresh start, or a run killed before its first checkpoint: what it logged is redone
    return {"round": 0, "episodes": 0, "items": 0, "updates": 0, "evaluated_round": -1}


def evaluate_and_checkpoint(
    env: Env,
    agent: Agent,
    buffer,
    tracker: RunTracker,
    checkpoint: Path,
    counters: dict,
    round_index: int,
    computed: dict | None = None,
) -> dict[str, float]:
    """Noiseless episodes, their metrics and the running score logged, then a checkpoint of the run so far
    (recording its `computation`, `computed`)."""
    _, evaluation = run_episodes(env, agent, explore=False)
    tracker.log_metrics({f"eval/{k}": evaluation[k] for k in EVAL_METRICS}, step=counters["episodes"])
    tracker.log_running_score(counters["episodes"])
    counters.update(round=round_index, evaluated_round=round_index)
    save_checkpoint(checkpoint, agent, buffer, env, counters, computed)
    return evaluation


def log_round(tracker: RunTracker, metrics: dict[str, float], episodes: int) -> dict[str, float]:
    """A round's training metrics, then its speed; returns the speed for the progress bar."""
    speed = {k: v for k, v in metrics.items() if k.startswith("speed/")}
    tracker.log_metrics({k: v for k, v in metrics.items() if not k.startswith("speed/")}, step=episodes)
    tracker.log_metrics(speed, step=episodes)
    return speed


@dataclasses.dataclass
class Member:
    """One run of the K that a process trains in lock-step (`seeds_per_process=K`; K = 1 for a run alone): its
    config, directory, tracker and pruner, and once built its env, agent and replay buffer."""

    cfg: DictConfig
    run_dir: Path
    tracker: RunTracker
    should_stop: Callable[[int, dict[str, float]], bool] | None = None
    env: Env | None = None
    agent: Agent | None = None
    buffer: object = None

    @property
    def checkpoint(self) -> Path:
        return self.run_dir / CHECKPOINT

    def build(self) -> None:
        self.env, self.agent, self.buffer = build_run(self.cfg)


def progress_of(counters: dict) -> tuple[int, int]:
    return counters["episodes"], counters["evaluated_round"]


def resume_lockstep(members: list[Member], resume: bool) -> dict:
    """The counters all K runs go on from (`resume_or_start` for each). A kill between the K checkpoints of one
    evaluation leaves the runs one checkpoint apart: those ahead go back to their previous checkpoint, kept beside
    the latest; at the first evaluation, which has none, they start again with the others."""
    counters = [resume_or_start(m.checkpoint, resume, m.agent, m.buffer, m.env, m.tracker) for m in members]
    behind = min(counters, key=progress_of)
    for member, mine in zip(members, counters):
        if progress_of(mine) > progress_of(behind):
            if behind["evaluated_round"] < 0:
                member.env.close()
                member.build()
                mine = resume_or_start(
                    member.checkpoint, False, member.agent, member.buffer, member.env, member.tracker
                )
            else:
                mine = load_checkpoint(previous_of(member.checkpoint), member.agent, member.buffer, member.env)
                member.tracker.truncate_history(mine["episodes"])
                print(f"went back to {previous_of(member.checkpoint)}, where the other runs of this process are")
        if mine != behind:
            raise ConfigError(
                f"resume: {member.checkpoint} is at {progress_of(mine)} (episodes, evaluated round) and cannot go back "
                f"to the other runs' {progress_of(behind)}; resume=false starts them over"
            )
    return dict(behind)


def end_runs(
    members: list[Member], evaluations: list[dict], counters: dict, rounds: int, stopped_early: bool, seconds: float
) -> list[dict[str, float]]:
    """Each run's worlds closed, its final agent saved (final_agent.pt) and its training summary: rounds, episodes,
    updates, whether it stopped early, its training `seconds` and its last evaluation."""
    summaries = []
    for member, evaluation in zip(members, evaluations):
        member.env.close()
        torch.save(member.agent.state_dict(), member.run_dir / "final_agent.pt")
        summaries.append(
            {
                "rounds": rounds,
                "episodes": counters["episodes"],
                "updates": counters["updates"],
                "stopped_early": stopped_early,
                "train_seconds": seconds,
                **{f"final_eval/{k}": v for k, v in evaluation.items()},
            }
        )
    return summaries


def run_lockstep(cfgs: list[DictConfig], extra_tags: list[dict[str, str] | None], should_stop=None) -> list[dict]:
    """K runs of one config with seeds s, s+1, ... in one process (`seeds_per_process=K`; K = 1 for a run alone),
    each with its own run key, directory, worlds, buffer, random streams, checkpoint, metrics and MLflow run:
    claimed, checked and tracked (`platform.run.claimed_runs`; those finished already are skipped), then rounds of
    training with an evaluation and a checkpoint every `budget.eval_every_rounds` rounds and at the end, then
    finished (`ClaimedRuns.finish`). `should_stop(episodes, evaluation)` is asked after every evaluation (a
    hyper-parameter search's pruner). The runs collect in lock-step and their updates run as one
    (`components.agents.stacked`, `seed_updates=stacked`) or one after another (`one_by_one`: each run's numbers
    are then bitwise those it makes alone); for K = 1 the agent updates itself. Every run's summary, in the
    configs' order."""
    with claimed_runs(cfgs, extra_tags, should_stop) as claimed:
        members = [Member(run.cfg, run.run_dir, run.tracker, run.should_stop) for run in claimed.started]
        if not members:
            return claimed.finish([])
        for member in members:
            member.build()
        counters = resume_lockstep(members, members[0].cfg.resume is not False)
        envs, agents, buffers = [m.env for m in members], [m.agent for m in members], [m.buffer for m in members]
        cfg, env, agent = members[0].cfg, envs[0], agents[0]
        rounds = math.ceil(cfg.budget.episodes / env.num_envs)
        stack = StackedLearners(agents) if len(members) > 1 and resolve_seed_updates(cfg) == "stacked" else None
        warmup_items = math.ceil(agent.random_warmup_steps / agent.n_actions) * env.num_envs  # the warm-up's movements

        progress = tqdm(
            total=rounds * env.num_envs,
            initial=counters["episodes"],
            unit="ep",
            disable=not cfg.progress,
            dynamic_ncols=True,
        )
        evaluations, speed, stopped_early = [{} for _ in members], {}, False
        # the training's own time, summed over the sittings a resumed run took (a checkpoint keeps it): a run's MLflow
        # start and end would also count the time between a kill and its resume
        seconds_before, sitting_started = counters.get("train_seconds", 0.0), time.perf_counter()
        for round_index in range(counters["round"], rounds + 1):
            evaluation_due = round_index % cfg.budget.eval_every_rounds == 0 or round_index == rounds
            if evaluation_due and counters["evaluated_round"] != round_index:
                counters["train_seconds"] = seconds_before + time.perf_counter() - sitting_started
                if stack is not None:
                    stack.write_back()  # the optimiser states each checkpoint holds
                evaluations = [
                    evaluate_and_checkpoint(
                        m.env, m.agent, m.buffer, m.tracker, m.checkpoint, counters, round_index, computation(m.cfg)
                    )
                    for m in members
                ]
                show_progress(progress, evaluations[0], speed)
                if round_index < rounds:  # asked of every run (each may film), stopping once all of them say so
                    asked = [
                        m.should_stop(counters["episodes"], e) for m, e in zip(members, evaluations) if m.should_stop
                    ]
                    stopped_early = len(asked) == len(members) and all(bool(a) for a in asked)
            if round_index == rounds or stopped_early:
                break

            learner = RoundUpdates(agents, buffers, counters, warmup_items, stack)
            metrics = train_round(envs, agents, learner, round_index)
            counters["episodes"] += env.num_envs
            counters["round"] = round_index + 1
            speeds = [log_round(m.tracker, values, counters["episodes"]) for m, values in zip(members, metrics)]
            speed = speeds[0]  # the progress bar shows the first run's
            progress.update(env.num_envs)
            show_progress(progress, evaluations[0], speed)
        progress.close()
        summaries = end_runs(
            members,
            evaluations,
            counters,
            rounds,
            stopped_early,
            seconds_before + time.perf_counter() - sitting_started,
        )
        return claimed.finish([(m.agent, m.env, summary) for m, summary in zip(members, summaries)])


def run(cfg: DictConfig, extra_tags: dict[str, str] | None = None, should_stop=None) -> dict:
    """Train one composed config, tracked in MLflow; resumable and idempotent by run key.

    `extra_tags` label a sweep's child runs (row, param, value, and `mlflow.parentRunId`); `should_stop`
    is asked after every evaluation (see `run_lockstep`)."""
    return run_lockstep([cfg], [extra_tags], should_stop)[0]
