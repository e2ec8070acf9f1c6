"""The life of one run around its training (platform.train): its key, directory and claim on it, MLflow, resume or
skip, artifacts, and its summary in finished.json."""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import json
import os
import shutil
import signal
import socket
from collections.abc import Callable
from pathlib import Path
from platform import paths, tracking
from platform.build import ConfigError, resolve_device, resolve_seed_updates
from platform.checkpoint import CHECKPOINT, check_computation, check_resumable, computation, computation_text
from platform.config import tracking_uri
from platform.paths import FINISHED

import torch
from omegaconf import DictConfig, OmegaConf

CLAIM = "run.lock"  # in the run directory: flock-ed by the process that trains the run, for as long as it lives


class RunClaimed(ConfigError):
    """Another live process trains this run now (it holds the run directory's claim)."""


def claim(run_dir: Path, key: str):
    """Claim `run_dir` for this process: an exclusive flock on its run.lock, which the OS releases when the
    process ends however it ends (a kill, a preemption), and which works across the nodes of an NFS share.
    Returns the open lock file (closing it releases the claim); raises RunClaimed in one line, naming the
    holder, if another process holds it."""
    run_dir.mkdir(parents=True, exist_ok=True)
    handle = open(run_dir / CLAIM, "a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        holder = handle.read().strip() or "another process"
        handle.close()
        raise RunClaimed(
            f"run {key}: {holder} trains it now (it holds {run_dir / CLAIM}), so this launch leaves it to that one"
        ) from None
    handle.seek(0)
    handle.truncate()
    handle.write(f"process {os.getpid()} on {socket.gethostname()}\n")
    handle.flush()
    return handle


def clear_run_dir(run_dir: Path) -> None:
    """`resume=false`: everything the run wrote goes, but the claim this process holds on it."""
    for entry in run_dir.iterdir():
        if entry.name == CLAIM:
            continue
        if entry.is_dir():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def recorded_computation(run_dir: Path, summary: dict) -> dict | None:
    """The computation a finished run ran under: finished.json's, or for a run finished before that record,
    the one its config.yaml holds; None where neither tells."""
    if "computation" in summary:
        return summary["computation"]
    if (run_dir / "config.yaml").exists():
        return computation(OmegaConf.load(run_dir / "config.yaml"))
    return None


def check_finished(cfg: DictConfig, key: str, run_dir: Path) -> dict:
    """A finished run's summary, which this config takes instead of training it again, if the run ran under
    this config's computation (`platform.checkpoint.computation`), or `resume=force` takes it as it is;
    otherwise one ConfigError line that says what differs."""
    summary = json.loads((run_dir / FINISHED).read_text())
    recorded, wanted = recorded_computation(run_dir, summary), computation(cfg)
    forced = check_computation(
        recorded,
        wanted,
        f"run {key} ({run_dir}) finished",
        cfg.resume == "force",
        "{recorded} takes the finished run, resume=force takes it as it is, resume=false trains it again",
    )
    if forced:
        print(f"{forced}; resume=force: taking the finished run as it is")
    return summary


def run_identity(cfg: DictConfig) -> tuple[str, Path]:
    resolved = OmegaConf.to_container(cfg, resolve=True)
    key = tracking.run_key(resolved, cfg.seed)
    return key, paths.run_dir(cfg, key)


def check_extension(cfg: DictConfig) -> None:
    """`extend_from` must be a finished run of this config with a smaller budget that ended on an evaluation
    round. Then this run is the one a fresh start would give: the budget only sets where the loop stops, and
    the shorter run evaluated (and drew env randomness) exactly where the longer one does; a shorter run
    that ended between evaluation rounds made an extra final evaluation."""
    if not cfg.extend_from:
        return
    source = Path(cfg.extend_from)
    if not (source / FINISHED).exists() or not (source / CHECKPOINT).exists():
        raise ConfigError(f"extend_from: {source} is not a finished run directory (no {FINISHED} and {CHECKPOINT})")
    mine = OmegaConf.to_container(cfg, resolve=True)
    theirs = OmegaConf.to_container(OmegaConf.load(source / "config.yaml"), resolve=True)
    for config in (mine, theirs):
        config["budget"].pop("episodes", None)
        config["budget"].pop("name", None)
    if tracking.run_key(mine, cfg.seed) != tracking.run_key(theirs, theirs["seed"]):
        raise ConfigError(f"extend_from: {source} was trained with another config (only budget.episodes may differ)")
    counters = torch.load(source / CHECKPOINT, weights_only=False)["counters"]
    if counters["episodes"] >= cfg.budget.episodes:
        raise ConfigError(
            f"extend_from: {source} already has {counters['episodes']} episodes, not fewer than {cfg.budget.episodes}"
        )
    if counters["round"] % cfg.budget.eval_every_rounds:
        raise ConfigError(
            f"extend_from: {source} ended on round {counters['round']}, not an evaluation round, "
            "so it differs from a longer run"
        )


def start_from_shorter_run(cfg: DictConfig, run_dir: Path) -> str:
    """Seed `run_dir` with the checkpoint and metrics of `cfg.extend_from` (see `check_extension`); returns
    that run's key."""
    check_extension(cfg)
    source = Path(cfg.extend_from)
    run_dir.mkdir(parents=True, exist_ok=True)
    for name in (CHECKPOINT, tracking.METRICS_FILE):
        shutil.copyfile(source / name, run_dir / name)
    return source.name


def run_name(cfg: DictConfig, tags: dict[str, str]) -> str:
    """What the run is, as the MLflow runs table shows it: a sweep's child `AS (ada-step TD) n=3 seed0` (row,
    varied parameter, seed), a single run `td3 ada_step arm_buttons seed0`; a labelled run without a varied
    parameter `<row> seed0`."""
    if "row" in tags and "param" in tags:
        return f"{tags['row']} {tags['param'].rsplit('.', 1)[-1]}={tags['value']} seed{cfg.seed}"
    if "row" in tags:
        return f"{tags['row']} seed{cfg.seed}"
    return f"{cfg.agent.name} {cfg.target.name} {cfg.env.name} seed{cfg.seed}"


def log_video(
    cfg: DictConfig, agent_state: dict, tracker: tracking.RunTracker, path: Path, artifact_path: str | None = None
) -> Path | None:
    """A short evaluation video (platform/render.py; `tracking.video_episodes` worlds) beside the curves in MLflow."""
    # MuJoCo rendering only when a video is filmed
    from platform import render

    filmed = render.film(cfg, agent_state, episodes=cfg.tracking.video_episodes)
    written = render.write_video(filmed.frames, path, fps=filmed.fps)
    tracker.log_artifact(written, artifact_path)
    return written


def _every_kth_evaluation_video(cfg: DictConfig, run_dir: Path, tracker: tracking.RunTracker, should_stop):
    """`should_stop` for `train`, filming every `tracking.video_every`-th evaluation from the checkpoint just saved."""
    every, evaluations = cfg.tracking.video_every, [0]

    def after_evaluation(episodes: int, evaluation: dict) -> bool:
        evaluations[0] += 1
        if every and cfg.tracking.video_episodes and evaluations[0] % every == 0:
            state = torch.load(run_dir / CHECKPOINT, weights_only=False, map_location="cpu")["agent"]
            log_video(cfg, state, tracker, run_dir / "videos" / f"evaluation_{episodes:07d}.mp4", "videos")
        return bool(should_stop(episodes, evaluation)) if should_stop is not None else False

    return after_evaluation if every or should_stop is not None else None


def meaningful(summary: dict, logged: set[str]) -> dict:
    """The end-of-run summary without final_eval/* values that evaluations do not log (a noiseless evaluation's
    explore fractions are 0 by construction)."""
    return {
        k: v
        for k, v in summary.items()
        if not k.startswith("final_eval/") or f"eval/{k.removeprefix('final_eval/')}" in logged
    }


def _exit_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


def seed_configs(cfg: DictConfig) -> list[DictConfig]:
    """The K runs of `seeds_per_process=K`: this config with seeds s, s+1, ..., s+K-1."""
    configs = []
    for k in range(cfg.seeds_per_process):
        seeded = cfg.copy()
        seeded.seed = cfg.seed + k
        configs.append(seeded)
    return configs


def start_tracking(cfg: DictConfig, key: str, run_dir: Path, extra_tags: dict[str, str]) -> tracking.RunTracker:
    """The run's MLflow run (resumed by run key) with its tags and params; its resolved config.yaml beside it."""
    resolved = OmegaConf.to_container(cfg, resolve=True)
    tracker = tracking.RunTracker(
        tracking_uri=tracking_uri(cfg),
        experiment=cfg.tracking.experiment,
        run_dir=run_dir,
        run_key=key,
        run_name=run_name(cfg, extra_tags),
        tags={
            "preset": str(cfg.preset),
            "agent": cfg.agent.name,
            "env": cfg.env.name,
            "target": cfg.target.name,
            "budget": cfg.budget.name,
            "seed": str(cfg.seed),
            "threads": str(cfg.threads),
            "env_threads": str(cfg.env.get("num_threads")),
            "seeds_per_process": str(cfg.seeds_per_process),
            "seed_updates": resolve_seed_updates(cfg),  # auto resolved: what the runs did
            "device": str(resolve_device(cfg.device)),  # where it ran; the run key leaves it out
            "precision": cfg.precision,
            **extra_tags,
        },
        params=tracking.flatten_config(resolved),
    )
    tracker.start(resume=cfg.resume is not False)
    run_dir.mkdir(parents=True, exist_ok=True)
    config_file = run_dir / "config.yaml"
    config_file.write_text(OmegaConf.to_yaml(resolved))
    tracker.log_artifact(config_file)
    print(f"run {key}: {run_dir}  (MLflow run {tracker.run_id}, {tracker.tracking_uri})")
    return tracker


def has_success_rate(cfg: DictConfig) -> bool:
    """Whether the run's env has goals to reach: the arm-and-buttons world does; a dm_control task has a return
    only (its "success" is always false)."""
    return cfg.env.name == "arm_buttons"


def finish_run(run: StartedRun, agent, env, summary: dict) -> dict:
    """A trained run's learning curve, final agent (a file, and the policy as an MLflow model) and video in
    MLflow, then its summary in finished.json, with the computation it ran under (`forced`: how a
    `resume=force` changed it)."""
    cfg, key, run_dir, tracker, forced = run.cfg, run.key, run.run_dir, run.tracker, run.forced
    success = [["eval/success", "eval/success_final"]] if has_success_rate(cfg) else []
    tracker.log_figure_learning_curve(
        "step", [*success, "eval/return"], run_dir / "learning_curve.png", x_label="training episodes"
    )
    tracker.log_artifact(run_dir / "final_agent.pt")
    model_uri = tracker.log_policy(agent.policy, env.obs_dim + env.goal_dim)
    if cfg.tracking.video_episodes:
        log_video(
            cfg,
            torch.load(run_dir / "final_agent.pt", weights_only=False, map_location="cpu"),
            tracker,
            run_dir / "evaluation.mp4",
        )
    history = tracker.metrics_history()
    summary = meaningful(summary, {k for record in history for k in record["metrics"]})
    summary.update(tracking.running_scores(history, summary["episodes"]))
    summary["run_key"], summary["mlflow_run_id"], summary["mlflow_experiment_id"] = (
        key,
        tracker.run_id,
        tracker.experiment_id,
    )
    summary["mlflow_model_uri"], summary["computation"] = model_uri, computation(cfg)
    tracker.set_tags({"train_seconds": f"{summary['train_seconds']:.1f}"})  # what `plan` prices a run at
    if forced:
        summary["computation_forced"] = forced
    (run_dir / FINISHED).write_text(json.dumps(summary, indent=1))
    return summary


def check_start(
    cfg: DictConfig, key: str, run_dir: Path, tags: dict[str, str] | None
) -> tuple[dict | None, dict[str, str] | None, str | None]:
    """What a claimed run starts from, checked before any MLflow run exists: (its summary, None, None) if it
    finished already (`check_finished`); else (None, the tags it is tracked with, how a `resume=force` changed
    its computation), with its directory cleared (`resume=false`) or seeded from a shorter run (`extend_from`)."""
    if cfg.resume is False:
        clear_run_dir(run_dir)
    elif (run_dir / FINISHED).exists():
        summary = check_finished(cfg, key, run_dir)
        print(f"run {key} already finished ({run_dir}); resume=false starts it over")
        return summary, None, None
    forced = None
    if cfg.resume is not False:
        forced = check_resumable(
            run_dir / CHECKPOINT, key, resolve_device(cfg.device), computation(cfg), cfg.resume == "force"
        )
        if forced:
            print(f"{forced}; resume=force: going on with {computation_text(computation(cfg))}")
    tags = dict(tags or {})
    if forced:
        tags["computation_forced"] = forced
    if cfg.extend_from and not (run_dir / CHECKPOINT).exists():
        tags["extended_from"] = start_from_shorter_run(cfg, run_dir)
    return None, tags, forced


@dataclasses.dataclass
class StartedRun:
    """A claimed run to be trained: its place among the process's K configs, its config, key and directory, its
    MLflow run, its pruner (`should_stop`, which also films every `tracking.video_every`-th evaluation) and how a
    `resume=force` changed its computation (`forced`)."""

    index: int
    cfg: DictConfig
    key: str
    run_dir: Path
    tracker: tracking.RunTracker
    should_stop: Callable[[int, dict[str, float]], bool] | None
    forced: str | None


@dataclasses.dataclass
class ClaimedRuns:
    """The K runs of one process (`claimed_runs`): the summaries of those finished already, by their place among
    the configs (None for the others), and the others, `started`."""

    summaries: dict[int, dict | None]
    started: list[StartedRun]

    def finish(self, trained: list[tuple]) -> list[dict]:
        """Each started run finished (`finish_run`) from its (agent, env, training summary), in `started`'s order;
        every run's summary in the configs' order."""
        for run, (agent, env, summary) in zip(self.started, trained):
            self.summaries[run.index] = finish_run(run, agent, env, summary)
        return [self.summaries[i] for i in range(len(self.summaries))]


@contextlib.contextmanager
def claimed_runs(cfgs: list[DictConfig], extra_tags: list[dict[str, str] | None], should_stop=None):
    """K configs that differ only in their seeds, to be trained in one process (`seeds_per_process=K`), each a run
    of its own (run key, directory, checkpoint, MLflow run): claimed by this process first (`claim`: RunClaimed if
    another process trains one of them) and checked (`check_start`); those finished already are skipped, and the
    others are tracked. Yields their ClaimedRuns; on exit the MLflow runs end, then the claims."""
    summaries, pending = {}, []
    with contextlib.ExitStack() as held:  # the claims, then the MLflow runs: ended in reverse, the claims last
        for i, (cfg, tags) in enumerate(zip(cfgs, extra_tags)):
            key, run_dir = run_identity(cfg)
            held.enter_context(claim(run_dir, key))
            summaries[i], tags, forced = check_start(cfg, key, run_dir, tags)
            if summaries[i] is None:
                pending.append((i, cfg, key, run_dir, tags, forced))
        if pending:
            # SLURM preemption and `kill` send SIGTERM: exit through Python so MLflow marks the runs KILLED; the
            # checkpoints and metrics.jsonl are already on disk, and re-running the command resumes them.
            signal.signal(signal.SIGTERM, _exit_on_sigterm)
        started = []
        for i, cfg, key, run_dir, tags, forced in pending:
            tracker = held.enter_context(start_tracking(cfg, key, run_dir, tags))
            stop = _every_kth_evaluation_video(cfg, run_dir, tracker, should_stop)
            started.append(StartedRun(i, cfg, key, run_dir, tracker, stop, forced))
        yield ClaimedRuns(summaries, started)


def closing_lines(cfg: DictConfig, summary: dict, run_dir: Path, tracking_uri: str) -> str:
    """The three lines a run ends with: its score, where its files are, and how to open it in MLflow."""
    nan = float("nan")
    if has_success_rate(cfg):
        score = (
            f"score: {summary.get('score/success_mean', nan):.1f} % mean success over all evaluations (Table 6.1's "
            f"metric), {summary.get('score/success_final_mean', nan):.1f} % at the last step"
        )
    else:
        final_return = summary.get("final_eval/return", nan)
        score = f"score: final evaluation return {final_return:.1f} ({cfg.env.name} has no success rate)"
    video = ", evaluation.mp4" if (run_dir / "evaluation.mp4").exists() else ""
    ui = tracking.how_to_open(
        tracking_uri, summary.get("mlflow_experiment_id", "0"), cfg.tracking.get("ui_port", tracking.UI_PORT)
    )
    return "\n".join([score, f"files: {run_dir}/ (learning_curve.png{video})", f"MLflow: {ui}"])
