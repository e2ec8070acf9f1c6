"""The platform's `preset=reference` TD3 beside Stable-Baselines3's TD3, on the same dm_control worlds.

    .venv/bin/python bench/peer_td3.py sb3      [--tasks T,..] [--seeds 0-4] [--episodes N]   # SB3's side
    .venv/bin/python bench/peer_td3.py platform [--tasks T,..] [--seeds 0-4] [--episodes N]   # the platform's side
    .venv/bin/python bench/peer_td3.py table                                                  # table.md, plot

Both sides train on one world (`components.envs.dmc`, num_envs=1, the action repeat and episode length of
TASKS), with SB3's TD3 defaults (Fujimoto et al. 2018 as SB3 ships them): policy and twin critics 400-300 ReLU,
Adam 1e-3, batch 256, gamma 0.99, tau 0.005, policy delay 2 (target updates on actor steps), target smoothing
N(0, 0.2) clipped at 0.5, exploration N(0, 0.1) on every step, uniform-random actions for the first
`learning_starts` control steps, a FIFO buffer of 10^6 transitions, and one update per control step after them.
SB3 sees the platform's world through `PlatformWorld`, a gymnasium.Env around the same DMCBatchEnv.

Evaluation, the same on both sides: one noiseless episode before training and after every `eval_every`
training episodes; a run's final score is the mean evaluation return over its last `FINAL_FRACTION` of
episodes (single episodes are noisy).

Resumable: the SB3 side writes `bench/results/peer_td3/sb3/<task>/seed<k>.json` (its curve, rewritten at every
evaluation, and `finished` at the end) and skips finished seeds; an unfinished seed starts over. The platform
side is the real CLI (`python -m platform preset=reference ...`, MLflow experiment `peer-td3`): a finished run
key is skipped and an interrupted one resumes from its checkpoint (resume=auto); its summary goes to
`bench/results/peer_td3/platform/<task>/seed<k>.json`.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API

from platform.report import RESAMPLES, interval_estimates  # noqa: E402
from platform.tracking import read_metrics  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from components.envs.dmc import DMCBatchEnv  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "peer_td3"
FINAL_FRACTION = 0.1

# SB3 2.9.2's TD3 defaults, and the exploration noise its documentation's examples use.
LEARNING_STARTS = 100
BUFFER_SIZE = 1_000_000
ACTION_NOISE_STD = 0.1

# Per task: action repeat, training episodes, evaluation period (episodes): budgets at which SB3 learns the task,
# chosen from one SB3 seed per task (bench/results/peer_td3/README.md says which are confirmed).
TASKS = {
    "cartpole-balance": {"action_repeat": 4, "episodes": 40, "eval_every": 4},
    "point_mass-easy": {"action_repeat": 4, "episodes": 200, "eval_every": 10},
    "walker-walk": {"action_repeat": 4, "episodes": 40, "eval_every": 4},
}


class PlatformWorld(gym.Env):
    """One world of a platform env (num_envs=1: DMCBatchEnv, or the arm-and-buttons env) as a gymnasium.Env.

    Actions in [-1, 1] (the platform's convention; the env rescales them to its actuators); the observation is
    the platform agents' input, observation then goal (dm_control has no goal); episodes are truncated, never
    terminated, after the env's `episode_steps`, so SB3 bootstraps through the time limit as the platform does.
    `info` carries the step's `success` and `toggles`."""

    metadata = {"render_modes": []}

    def __init__(self, env):
        if env.num_envs != 1:
            raise ValueError(f"PlatformWorld wraps one world, got num_envs={env.num_envs}")
        self.world = env
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (env.obs_dim + env.goal_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (env.action_dim,), np.float32)
        self.episode_steps = env.episode_steps

    def _observation(self, td) -> np.ndarray:
        return torch.cat([td["observation"][0], td["goal"][0]]).numpy()

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            self.world.set_seed(seed)
        self._td = self.world.reset()
        self._goal = self._td["goal"]
        return self._observation(self._td), {"success": bool(self._td["success"][0, 0])}

    def step(self, action):
        self._td["action"] = torch.as_tensor(np.asarray(action, dtype=np.float32)).reshape(1, -1)
        out = self.world.step(self._td)["next"]
        out["goal"] = self._goal  # the goal is fixed for the episode (the env reports it at reset)
        self._td = out
        info = {"success": bool(out["success"][0, 0]), "toggles": float(out["toggles"][0, 0])}
        return self._observation(out), float(out["reward"][0, 0]), False, bool(out["truncated"][0, 0]), info

    def close(self):
        self.world.close()


def dmc_world(task: str, seed: int, action_repeat: int) -> PlatformWorld:
    return PlatformWorld(DMCBatchEnv(task, num_envs=1, seed=seed, action_repeat=action_repeat))


def seeds_from(text: str) -> list[int]:
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def final_score(curve: list[dict], episodes: int) -> float:
    """Mean evaluation return over the last FINAL_FRACTION of the run's episodes (at least the last evaluation)."""
    tail = [point["return"] for point in curve if point["episodes"] >= episodes * (1 - FINAL_FRACTION)]
    return float(np.mean(tail or [curve[-1]["return"]]))


def result_file(side: str, task: str, seed: int) -> Path:
    return RESULTS / side / task / f"seed{seed}.json"


def write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    tmp.replace(path)


# ----------------------------------------------------------------------------------------------- SB3's side
@torch.no_grad()
def evaluate(model, world: PlatformWorld, episodes: int = 1) -> dict:
    """Noiseless episodes of SB3's actor, with the platform's evaluation statistics: return, success (at any
    observation, as the platform counts it), and the two saturation measures: the share of actor outputs whose
    float32 tanh is exactly +-1 (a dead gradient; SB3's actor ends in nn.Tanh) and of |action| >= 0.99."""
    returns, successes, dead, saturated = [], [], [], []
    for _ in range(episodes):
        observation, info = world.reset()
        total, success, done = 0.0, info["success"], False
        while not done:
            features = model.actor.extract_features(torch.as_tensor(observation)[None], model.actor.features_extractor)
            pre_tanh = model.actor.mu[:-1](features)
            action = torch.tanh(pre_tanh)[0].numpy()
            dead.append(float((action.astype(np.float32) == 1.0).mean() + (action.astype(np.float32) == -1.0).mean()))
            saturated.append(float((np.abs(action) >= 0.99).mean()))
            observation, reward, terminated, truncated, info = world.step(action)
            total += reward
            success |= info["success"]
            done = terminated or truncated
        returns.append(total)
        successes.append(float(success))
    return {
        "return": float(np.mean(returns)),
        "success": float(np.mean(successes)),
        "dead_tanh_fraction": float(np.mean(dead)),
        "saturated_actions": float(np.mean(saturated)),
    }


def sb3_model(world: PlatformWorld, seed: int, **overrides):
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise

    dim = world.action_space.shape[0]
    settings = dict(
        learning_starts=LEARNING_STARTS,
        buffer_size=BUFFER_SIZE,
        action_noise=NormalActionNoise(np.zeros(dim), ACTION_NOISE_STD * np.ones(dim)),
    )
    settings.update(overrides)
    return TD3("MlpPolicy", world, seed=seed, device="cpu", verbose=0, **settings)


def run_sb3(
    world: PlatformWorld,
    eval_world: PlatformWorld,
    seed: int,
    episodes: int,
    eval_every: int,
    path: Path,
    eval_episodes: int = 1,
    model_overrides: dict | None = None,
    record: dict | None = None,
    updates_due: Callable[[int, int], int] | None = None,
) -> dict:
    """Train SB3's TD3 for `episodes` episodes on `world`, with `eval_episodes` noiseless evaluation episodes
    (on `eval_world`, seeded apart) before training and every `eval_every` episodes; the curve is rewritten to
    `path` at every evaluation. `updates_due(env steps, updates done)`, if given, sets the gradient steps after
    each rollout (instead of a fixed `gradient_steps`)."""
    from stable_baselines3.common.callbacks import BaseCallback

    model = sb3_model(world, seed, **(model_overrides or {}))
    started = time.perf_counter()
    result = {
        "side": "sb3",
        "seed": seed,
        "episodes": episodes,
        "eval_every": eval_every,
        "episode_steps": world.episode_steps,
        "settings": {
            "learning_starts": model.learning_starts,
            "batch_size": model.batch_size,
            "gamma": model.gamma,
            "tau": model.tau,
            "learning_rate": model.learning_rate,
            "policy_delay": model.policy_delay,
            "target_policy_noise": model.target_policy_noise,
            "target_noise_clip": model.target_noise_clip,
            "train_freq": str(model.train_freq),
            "gradient_steps": model.gradient_steps,
            "net_arch": model.policy_kwargs.get("net_arch", "default [400, 300]"),
            "action_noise_std": ACTION_NOISE_STD,
            "buffer_size": model.buffer_size,
        },
        **(record or {}),
        "curve": [],
        "finished": False,
    }

    def log_evaluation(episodes_done: int) -> None:
        recent = [info["r"] for info in list(model.ep_info_buffer or [])[-eval_every:]] if episodes_done else []
        result["curve"].append(
            {
                "episodes": episodes_done,
                **evaluate(model, eval_world, eval_episodes),
                "train_return": float(np.mean(recent)) if recent else None,  # the last eval_every episodes, with noise
                "updates": int(model._n_updates),
                "env_steps": int(model.num_timesteps),
                "wall_s": round(time.perf_counter() - started, 1),
            }
        )
        write_json(path, result)

    class Evaluations(BaseCallback):
        """Counts finished episodes; evaluates at the start of the next rollout, i.e. after the updates that SB3
        makes once a rollout is collected (as the platform evaluates after a round's updates)."""

        def __init__(self):
            super().__init__()
            self.episodes, self.due = 0, False

        def _on_step(self) -> bool:
            if self.locals["dones"][0]:
                self.episodes += 1
                self.due = self.episodes % eval_every == 0
            return True

        def _on_rollout_start(self) -> None:
            if self.due:
                log_evaluation(self.episodes)
                self.due = False

        def _on_rollout_end(self) -> None:  # SB3 trains right after this, on `gradient_steps`
            if updates_due is not None:
                model.gradient_steps = updates_due(model.num_timesteps, model._n_updates)

    callback = Evaluations()
    log_evaluation(0)
    model.learn(total_timesteps=episodes * world.episode_steps, callback=callback)
    if callback.due:  # the last rollout's evaluation, after its updates
        log_evaluation(callback.episodes)
    result.update(
        finished=True,
        wall_s=round(time.perf_counter() - started, 1),
        updates=int(model._n_updates),
        env_steps=int(model.num_timesteps),
        final_return=final_score(result["curve"], episodes),
    )
    write_json(path, result)
    world.close()
    eval_world.close()
    return result


def sb3_side(args) -> None:
    torch.set_num_threads(1)
    for task in args.tasks:
        for seed in args.seeds:
            episodes = args.episodes or TASKS[task]["episodes"]
            eval_every = args.eval_every or TASKS[task]["eval_every"]
            path = result_file("sb3" if not args.tag else f"sb3_{args.tag}", task, seed)
            if path.exists() and json.loads(path.read_text()).get("finished"):
                print(f"sb3 {task} seed {seed}: finished, skipped ({path})", flush=True)
                continue
            action_repeat = TASKS[task]["action_repeat"]
            result = run_sb3(
                dmc_world(task, seed, action_repeat),
                dmc_world(task, seed + 10_000, action_repeat),
                seed,
                episodes,
                eval_every,
                path,
                record={"task": task, "action_repeat": action_repeat},
            )
            print(
                f"sb3 {task} seed {seed}: final {result['final_return']:.1f}, {result['updates']} updates, "
                f"{result['wall_s']:.0f} s, curve {[round(p['return']) for p in result['curve']]}",
                flush=True,
            )


# ------------------------------------------------------------------------------------------ platform's side
def platform_overrides(task: str, seed: int, episodes: int, eval_every: int) -> list[str]:
    """The CLI overrides that give SB3's run on the platform: one world, SB3's warm-up, one update per control
    step (the replay ratio batch x updates / transitions = 256 at one update per step), SB3's buffer size."""
    setting = TASKS.get(task, {"action_repeat": 4})
    return [
        "preset=reference",
        "env=dmc",
        f"env.task={task}",
        f"env.action_repeat={setting['action_repeat']}",
        "env.num_envs=1",
        "agent.schedule=interleaved",
        "agent.update_every_steps=1",
        "agent.batch_size=256",
        "agent.critic_uses_per_item=256",
        f"agent.random_warmup_steps={LEARNING_STARTS}",
        f"buffer.capacity={BUFFER_SIZE}",
        f"budget.episodes={episodes}",
        f"budget.eval_every_rounds={eval_every}",
        f"seed={seed}",
        "threads=1",
        "progress=false",
        "tracking.experiment=peer-td3",
    ]


# The resolved values preset=reference must have to be SB3's TD3 (CONTRACT names); checked before a run.
REFERENCE_EXPECTED = {
    "agent.gamma": 0.99,
    "agent.tau": 0.005,
    "agent.target_smoothing_std": 0.2,
    "agent.target_smoothing_clip": 0.5,
    "agent.target_smoothing_noise": "clipped_normal",
    "agent.clip_smoothed_action": True,
    "agent.actor_critics": "q1",
    "agent.critic_loss": "mse",
    "agent.target_update": "actor_steps",
    "agent.actor_schedule": "td3_policy_delay",
    "agent.actor_first_round": 0,
    "agent.optimizer": "torch_adam",
    "agent.actor_loss_reduction": "mean",
    "exploration.noise": "normal",
    "exploration.p_explore": 1.0,
    "exploration.action_std": ACTION_NOISE_STD,
    "network.name": "plain",
    "network.init": "torch_default",
    "network.policy_lr": 1e-3,
    "network.critic_lr": 1e-3,
    "buffer.name": "uniform",
}


def composed(overrides: list[str]) -> dict:
    import yaml

    text = subprocess.run(
        [sys.executable, "-m", "platform", "--cfg", "job", *overrides],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return yaml.safe_load(text)


def lookup(config: dict, dotted: str):
    for part in dotted.split("."):
        if not isinstance(config, dict) or part not in config:
            return "<missing>"
        config = config[part]
    return config


def settings_mismatches(overrides: list[str]) -> dict:
    config = composed(overrides)
    return {key: lookup(config, key) for key, want in REFERENCE_EXPECTED.items() if lookup(config, key) != want}


def platform_run(overrides: list[str]) -> tuple[str, Path, float, bool]:
    """One CLI run (resumes or skips by run key); returns its key, run directory, wall-clock seconds and whether
    it had already finished (then nothing trained)."""
    started = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "platform", *overrides], cwd=ROOT, capture_output=True, text=True)
    if proc.returncode:
        raise RuntimeError(
            f"platform run failed ({' '.join(overrides)}):\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
        )
    match = re.search(r"^run (\w+)(?::| already finished \() ?([^\s)]+)", proc.stdout, re.M)
    return match.group(1), Path(match.group(2)), time.perf_counter() - started, "already finished" in match.group(0)


def platform_curve(run_dir: Path, metric: str = "eval/return") -> list[dict]:
    rows = read_metrics(run_dir)
    return [
        {
            "episodes": row["step"],
            "return": row["metrics"][metric],
            **{
                k.split("/")[1]: row["metrics"][k]
                for k in ("eval/dead_tanh_fraction", "eval/saturated_actions")
                if k in row["metrics"]
            },
        }
        for row in rows
        if metric in row["metrics"]
    ]


def platform_side(args) -> None:
    for task in args.tasks:
        for seed in args.seeds:
            episodes = args.episodes or TASKS[task]["episodes"]
            eval_every = args.eval_every or TASKS[task]["eval_every"]
            overrides = platform_overrides(task, seed, episodes, eval_every) + args.overrides
            path = result_file("platform" if not args.tag else f"platform_{args.tag}", task, seed)
            if path.exists() and json.loads(path.read_text()).get("finished"):
                print(f"platform {task} seed {seed}: finished, skipped ({path})", flush=True)
                continue
            mismatches = settings_mismatches(overrides)
            if mismatches and not args.allow_mismatch:
                raise SystemExit(f"preset=reference is not SB3's TD3 here: {mismatches} (--allow-mismatch runs anyway)")
            key, run_dir, wall, skipped = platform_run(overrides)
            summary = json.loads((run_dir / "finished.json").read_text())
            curve = platform_curve(run_dir)
            previous = json.loads(path.read_text()) if path.exists() else {}
            result = {
                "side": "platform",
                "task": task,
                "seed": seed,
                "episodes": episodes,
                "eval_every": eval_every,
                "command": "python -m platform " + " ".join(overrides),
                "run_key": key,
                "run_dir": str(run_dir.relative_to(ROOT)),
                "settings_mismatches": mismatches,
                "curve": curve,
                "updates": summary["updates"],
                # an already finished run keeps the wall-clock recorded when it trained (None if none was)
                "wall_s": previous.get("wall_s") if skipped else round(wall, 1),
                "final_return": final_score(curve, episodes),
                "finished": True,
            }
            write_json(path, result)
            print(
                f"platform {task} seed {seed}: final {result['final_return']:.1f}, {result['updates']} updates, "
                f"{result['wall_s']} s, curve {[round(p['return']) for p in curve]}",
                flush=True,
            )


# -------------------------------------------------------------------------------------------------- table
def iqm_ci(values) -> tuple[float, float, float]:
    """IQM of one task's final scores and its 95% stratified-bootstrap CI over seeds: the report's
    `interval_estimates` (rliable, seeded, so a rebuilt table gives the same CI)."""
    return interval_estimates(values)["iqm"]


def load_side(side: str, task: str, finished_only: bool = True) -> list[dict]:
    folder = RESULTS / side / task
    runs = [json.loads(p.read_text()) for p in sorted(folder.glob("seed*.json"))] if folder.exists() else []
    return [r for r in runs if r.get("finished") or not finished_only]


DEAD = 0.5  # an evaluation's policy is dead when at least half its outputs have float32 tanh exactly +-1


def dead_actor_counts(runs: list[dict]) -> str:
    """Seeds whose evaluated policy was dead at some evaluation, and at the last one, of the seeds that logged
    eval/dead_tanh_fraction (the first SB3 runs did not)."""
    logged = [r["curve"] for r in runs if all("dead_tanh_fraction" in p for p in r["curve"])]
    ever = sum(any(p["dead_tanh_fraction"] >= DEAD for p in curve) for curve in logged)
    end = sum(curve[-1]["dead_tanh_fraction"] >= DEAD for curve in logged)
    return f"{ever} / {end} of {len(logged)}"


def table(args) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = [
        "# preset=reference vs Stable-Baselines3 TD3 (2.9.2)",
        "",
        "Built by `.venv/bin/python bench/peer_td3.py table` from the per-seed files under `sb3/` and `platform/`.",
        f"Final score: mean noiseless evaluation return over the last {FINAL_FRACTION:.0%} of each run's episodes.",
        "",
        "| task | episodes | side | seeds | final returns | IQM [95% CI] | dead actor: ever / at the end "
        "| wall-clock per run (s) | updates per run | target |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    tasks = [t for t in TASKS if load_side("sb3", t) or load_side("platform", t)]
    fig, axes = plt.subplots(1, max(len(tasks), 1), figsize=(5 * max(len(tasks), 1), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        estimates = {}
        for side, color in (("sb3", "tab:blue"), ("platform", "tab:red")):
            runs = load_side(side, task)
            if not runs:
                lines.append(f"| {task} | | {side} | 0 | | | | | | |")
                continue
            finals = [r["final_return"] for r in runs]
            point, low, high = iqm_ci(finals)
            estimates[side] = (point, low, high)
            target = ""
            if side == "platform" and "sb3" in estimates:
                sb3_point, sb3_low, sb3_high = estimates["sb3"]
                met = point >= 0.9 * sb3_point or sb3_low <= point <= sb3_high
                target = f"{'met' if met else 'NOT met'} ({point / sb3_point:.2f} x SB3)" if sb3_point else ""
            wall = np.mean([r["wall_s"] for r in runs if r.get("wall_s")] or [math.nan])
            lines.append(
                f"| {task} | {runs[0]['episodes']} | {side} | {len(runs)} | {', '.join(f'{v:.0f}' for v in finals)} | "
                f"{point:.1f} [{low:.1f}, {high:.1f}] | {dead_actor_counts(runs)} | {wall:.0f} | "
                f"{np.mean([r['updates'] for r in runs]):.0f} | {target} |"
            )
            grid = sorted({p["episodes"] for r in runs for p in r["curve"]})
            curves = np.array(
                [[next((p["return"] for p in r["curve"] if p["episodes"] == e), np.nan) for e in grid] for r in runs]
            )
            ax.plot(
                grid,
                np.nanmean(curves, 0),
                color=color,
                label=f"{'SB3 TD3' if side == 'sb3' else 'preset=reference'} ({len(runs)} seeds)",
            )
            ax.fill_between(grid, np.nanmin(curves, 0), np.nanmax(curves, 0), color=color, alpha=0.2)
        ax.set(title=task, xlabel="training episodes", ylabel="eval return")
        ax.legend(fontsize=8)
    lines += [
        "",
        f"CIs: rliable's stratified bootstrap ({RESAMPLES} resamples, seeded; `platform.report.interval_estimates`). "
        "Target: the platform's IQM >= 0.9 x SB3's, or inside SB3's CI.",
        f"Dead actor: at least {DEAD:.0%} of the evaluated policy's outputs have float32 tanh exactly +-1, where the "
        "actor's gradient is exactly zero; ever = at some evaluation, at the end = at the last one.",
        "Plot: `curves.png` (mean over seeds, band = min to max).",
    ]
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    fig.savefig(RESULTS / "curves.png", dpi=110)
    (RESULTS / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("side", choices=["sb3", "platform", "table"])
    parser.add_argument("--tasks", default=",".join(TASKS), type=lambda s: s.split(","))
    parser.add_argument("--seeds", default="0-4", type=seeds_from)
    parser.add_argument("--episodes", type=int, help="training episodes (default: TASKS)")
    parser.add_argument("--eval-every", type=int, help="episodes between evaluations (default: TASKS)")
    parser.add_argument("--tag", default="", help="write results under <side>_<tag>/ (budget probes, smoke checks)")
    parser.add_argument(
        "--allow-mismatch",
        action="store_true",
        help="run the platform side even if preset=reference "
        "does not resolve to SB3's settings (the mismatches are recorded)",
    )
    parser.add_argument("overrides", nargs="*", help="extra CLI overrides for the platform side")
    args = parser.parse_args()
    {"sb3": sb3_side, "platform": platform_side, "table": table}[args.side](args)


if __name__ == "__main__":
    main()
