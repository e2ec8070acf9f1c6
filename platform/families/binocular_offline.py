"""Chapter 5's offline experiment as a platform family: one run, the sweep of Fig. 5.2, its report.

A run is one joint J and one sigma (section 5.3.3): Algorithm 5.1's training set of `samples` views whose J error is
drawn from N(0, sigma), the pathway's fine and coarse autoencoders (parvocellular for vergence and cyclovergence,
magnocellular for pan and tilt) trained on `batches` random batches of `batch_size`, then Algorithm 5.2's test set
(the screen at `test_distance` m, J's error on the `test_errors` grid, every texture) giving the V-curves of Fig. 5.2
(platform/families/binocular_offline_train.py has the pieces). Its run key hashes the resolved
conf/binocular_offline.yaml; training losses go to metrics.jsonl and MLflow, the V-curves to finished.json; it
checkpoints and resumes.

    python -m platform binocular_offline joint=vergence sigma=2 batches=500
    python -m platform sweep=ch5_fig_5_2 [launcher.workers=2]
    python -m platform status sweep=ch5_fig_5_2
    python -m platform report sweep=ch5_fig_5_2

A sweep file (`family: binocular_offline`) lists `joints`, `sigmas`, `seeds`, `overrides` for every run, `workers`
(runs at once), `records` and `findings` (platform/families/binocular_offline_report.py).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path
from platform.build import build, component_kwargs, factory_arguments
from platform.checkpoint import load_checkpoint, save_checkpoint
from platform.config import ConfigError, compose_run
from platform.families import runs
from platform.families.jobs import SweepJob, require_keys, sweep_in_workers, sweep_jobs, sweep_plan, sweep_status
from platform.sweep_kinds import Plan

from omegaconf import DictConfig, OmegaConf

CONFIG_NAME = "binocular_offline"
SWEEP_KEYS = ("family", "name", "joints", "sigmas", "seeds")
GROUPS = {"env": "env", "aec_encoder": "aec_encoder"}  # config group -> the kind it builds
JOINTS = ("pan", "tilt", "vergence", "cyclovergence")
PATHWAY = {"pan": "magno", "tilt": "magno", "vergence": "parvo", "cyclovergence": "parvo"}  # section 5.3.3
USAGE = """\
usage: python -m platform binocular_offline [GROUP=CHOICE ...] [key=value ...]: one run of section 5.3 (Fig. 5.2)
  a pathway's fine and coarse autoencoders trained on views with one joint's error ~ N(0, sigma), then tested on
  an error grid
  e.g. python -m platform binocular_offline joint=vergence sigma=2 batches=500
  groups: env, aec_encoder (joint=pan or tilt picks aec_encoder=magno)
  keys: joint, sigma, samples, batches, batch_size, lr, test_distance, test_errors.{low,high,step}, seed,
        log_every, checkpoint_every, threads, resume (auto|false), output_dir, tracking.uri, tracking.experiment
"""


# -- one run -----------------------------------------------------------------------------------------


def compose_job(overrides: list[str]) -> DictConfig:
    """conf/binocular_offline.yaml with `overrides`; the joint's pathway (section 5.3.3) is the encoder's unless an
    override names one."""
    joints = [o.split("=", 1)[1] for o in overrides if o.startswith("joint=")]
    named = any(o.split("=", 1)[0].lstrip("+~") == "aec_encoder" for o in overrides)
    pathway = [f"aec_encoder={PATHWAY[joints[-1]]}"] if joints and joints[-1] in PATHWAY and not named else []
    return compose_run([*pathway, *overrides], CONFIG_NAME)


def number(cfg: DictConfig, key: str) -> float:
    value = OmegaConf.select(cfg, key)
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise ConfigError(f"{key}: expected a number, got {value!r}")
    return float(value)


def world_spec(cfg: DictConfig):
    """The world's BinocularSpec from the env group, checked (one line naming the key) without building the world."""
    if cfg.env.name != "binocular":
        raise ConfigError(f"env: the binocular_offline family runs in binocular, got {cfg.env.name!r}")
    entry, kwargs = component_kwargs("env", "env", cfg.env)
    try:
        return factory_arguments(entry.factory, kwargs)["config"]
    except ValueError as error:
        raise ConfigError(str(error).splitlines()[0]) from None


def check(cfg: DictConfig) -> None:
    """Every top-level key and every component's keys, before anything is created: one ConfigError line each."""
    if cfg.joint not in JOINTS:
        raise ConfigError(f"joint: expected one of {', '.join(JOINTS)}, got {cfg.joint!r}")
    if number(cfg, "sigma") < 0:
        raise ConfigError(f"sigma: expected a number >= 0, got {cfg.sigma!r}")
    counts = {"samples": 1, "batches": 1, "batch_size": 1, "seed": 0, "log_every": 1, "checkpoint_every": 1}
    runs.check_counts(cfg, counts | {"threads": 1})
    if not number(cfg, "lr") > 0:
        raise ConfigError(f"lr: expected a number > 0, got {cfg.lr!r}")
    if not number(cfg, "test_distance") > 0:
        raise ConfigError(f"test_distance: expected a number > 0 (m), got {cfg.test_distance!r}")
    low, high, step = (number(cfg, f"test_errors.{key}") for key in ("low", "high", "step"))
    if not step > 0 or not low <= high:
        raise ConfigError(f"test_errors: expected low <= high and step > 0, got {low}, {high}, {step}")
    world_spec(cfg)
    encoder = build("aec_encoder", "aec_encoder", cfg.aec_encoder).module
    if encoder.config.pathway != PATHWAY[cfg.joint]:
        raise ConfigError(
            f"aec_encoder.pathway: joint {cfg.joint} is learnt on the {PATHWAY[cfg.joint]} pathway (section 5.3.3), "
            f"got {encoder.config.pathway}"
        )
    if encoder.config.resolution != cfg.env.resolution:
        raise ConfigError(
            f"aec_encoder.resolution: the world renders {cfg.env.resolution} px, got {encoder.config.resolution}"
        )


def run_job(cfg: DictConfig, extra_tags: dict[str, str] | None = None) -> dict:
    """Train and test one run, tracked in MLflow, from its checkpoint if a killed one left it; a finished run (same
    run key) is not rerun."""
    from platform.families import binocular_offline_train as offline  # torch and the world: only to run
    from platform.families.binocular_offline_report import curve_measures  # numpy: only to run

    import torch  # only to run

    key, run_dir = runs.job_identity(cfg)
    if (summary := runs.finished_summary(key, run_dir)) is not None:
        return summary
    torch.set_num_threads(cfg.threads)
    started = time.perf_counter()
    world = build("env", "env", cfg.env, num_envs=1, seed=cfg.seed)
    # checked before the minutes of rendering
    checkpoint, start_over, computed = runs.resumable_checkpoint(cfg, key, run_dir, world.device)
    textures = world.bank.shape[0]
    generator = torch.Generator().manual_seed(cfg.seed)
    drawn = offline.training_parameters(cfg.samples, cfg.sigma, world.spec.screen_distance, textures, generator)
    magno = PATHWAY[cfg.joint] == "magno"
    dataset = offline.ControlledSet.render(world.renderer, world.spec, cfg.joint, *drawn, magno)
    grid = offline.error_grid(cfg.test_errors.low, cfg.test_errors.high, cfg.test_errors.step)
    test = offline.evaluation_set(world.renderer, world.spec, cfg.joint, grid, cfg.test_distance, textures, magno)
    render_s = time.perf_counter() - started
    torch.manual_seed(cfg.seed)  # the autoencoders' initialisation
    encoder = build("aec_encoder", "aec_encoder", cfg.aec_encoder).module.to(world.device)
    trainer = offline.PathwayTrainer(encoder, torch.optim.Adam(encoder.parameters(), lr=cfg.lr), world.device)
    sampler = offline.BatchSampler(dataset, cfg.batch_size, cfg.seed + 1)
    name = f"{cfg.joint}-sigma{cfg.sigma:g}-seed{cfg.seed}"
    tags = {"family": "binocular_offline", "joint": cfg.joint, "sigma": f"{cfg.sigma:g}", "seed": str(cfg.seed)}
    tracker = runs.start_tracker(cfg, key, run_dir, name, tags | (extra_tags or {}), start_over)
    with tracker:
        done, spent = 0, 0.0
        if checkpoint.exists():
            counters = load_checkpoint(checkpoint, trainer, sampler, sampler)
            done, spent = counters["batches"], counters["wall_s"]
            tracker.truncate_history(done)
            print(f"run {key}: resumed from {checkpoint} after batch {done}")
        trained = time.perf_counter() - spent
        while done < cfg.batches:
            chunk = min(cfg.log_every, cfg.batches - done)
            losses = torch.stack([trainer.step(dataset.inputs(sampler.indices(), world.device)) for _ in range(chunk)])
            done += chunk
            fine, coarse = losses.mean(dim=0).tolist()
            tracker.log_metrics({"train/l_fine": fine, "train/l_coarse": coarse, "train/l": (fine + coarse) / 2}, done)
            if done % cfg.checkpoint_every == 0 or done == cfg.batches:
                counters = {"batches": done, "wall_s": time.perf_counter() - trained}
                save_checkpoint(checkpoint, trainer, sampler, sampler, counters, computed)
        train_s = time.perf_counter() - trained
        encoder.eval()
        losses = offline.reconstruction_errors(encoder, test, world.device)
        curves = {"errors": grid.tolist()} | offline.v_curves(losses, len(grid), textures)
        measures = {
            f"test/{name}_{k}": v
            for name in ("l_fine", "l_coarse", "l")
            for k, v in curve_measures(curves["errors"], curves[name]).items()
        }
        tracker.log_metrics(measures, cfg.batches)
        wall = time.perf_counter() - started
        summary = runs.finish_run(
            tracker,
            {
                "joint": cfg.joint,
                "sigma": cfg.sigma,
                "seed": cfg.seed,
                "batches": done,
                "render_s": render_s,
                "train_s": train_s,
                "wall_s": wall,
                "textures": textures,
                "curves": curves,
            },
        )
    print(f"run {key}: {cfg.joint} sigma {cfg.sigma:g}, {done} batches in {wall:.0f} s (rendering {render_s:.0f} s)")
    return summary


def main(args: list[str]) -> None:
    """`python -m platform binocular_offline [overrides]`: one run."""
    runs.run_command(args, USAGE, CONFIG_NAME, compose_job, check, run_job)


# -- sweeps ------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Job(SweepJob):
    joint: str
    sigma: float
    seed: int


def expand(sweep: dict, overrides: list[str]) -> list[Job]:
    """One run per (seed, joint, sigma), seed- then joint-major (a partly run sweep has whole joints' figures),
    each config composed and checked before anything runs."""
    require_keys(sweep, SWEEP_KEYS)
    cells = (
        (
            [f"joint={joint}", f"sigma={sigma}", f"seed={seed}"],
            f"sweep joint {joint}, sigma {sigma}",
            (joint, float(sigma), seed),
        )
        for seed in range(sweep["seeds"])
        for joint in sweep["joints"]
        for sigma in sweep["sigmas"]
    )
    return sweep_jobs(sweep, overrides, cells, compose_job, check, runs.job_identity, Job)


def describe(job: Job) -> str:
    return f"{job.joint}, sigma {job.sigma:g}, seed {job.seed}"


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    """Every run not finished yet, each in its own process, under a parent MLflow run; then the report."""
    codes = sweep_in_workers(sweep, overrides, "binocular_offline", expand(sweep, overrides), describe)
    report(sweep, overrides)
    return codes


def status(sweep: dict, overrides: list[str]) -> str:
    def row(job: Job, state: str) -> str:
        return f"{job.joint:<14} {job.sigma:>6g} {job.seed:>4} {state:<10} {job.key}"

    return sweep_status(expand(sweep, overrides), f"{'joint':<14} {'sigma':>6} {'seed':>4} {'state':<10} key", row)


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The sweep's runs (joint x sigma x seed), those finished, and their cost from the finished runs' wall times."""
    jobs = expand(sweep, overrides)
    columns = f"{'joint':<14} {'sigmas':<24} {'runs':>5} {'finished':>8}"
    sigmas = ", ".join(f"{s:g}" for s in sweep["sigmas"])

    def row(joint: str, mine: list[Job], done: int) -> str:
        return f"{joint:<14} {sigmas:<24} {len(mine):>5} {done:>8}"

    first = jobs[0].cfg
    budget = f"{first.batches} batches of {first.batch_size} from {first.samples} views per run"
    return sweep_plan(sweep, jobs, "binocular_offline", columns, lambda job: job.joint, row, budget)


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    from platform.families.binocular_offline_report import write_report  # matplotlib: only to draw

    return write_report(sweep, expand(sweep, overrides))


if __name__ == "__main__":
    runs.run_worker(run_job, *sys.argv[1:])
