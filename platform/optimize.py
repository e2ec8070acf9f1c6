"""Hyper-parameter search with Optuna 5 (ask/tell), for sweep files with `kind: optuna`.

The sweep file defines the search space over component parameters (config keys), the objective metric
(the mean of all evaluations of a run, the thesis's score), the sampler (TPE by default), the pruner (median
pruner on the running evaluation score), n_trials and the storage: a SQLite file by default, or Optuna's
journal file for a shared cluster filesystem. Trials are ordinary runs, tracked in MLflow with the tags
`optuna_study` and `optuna_trial`. Re-running the same study name continues the study.
"""

from __future__ import annotations

from pathlib import Path
from platform.build import validate
from platform.config import ConfigError, compose_run, split_overrides
from platform.run import run_identity
from platform.sweep_kinds import Plan, speed_benchmark_cost, title
from platform.tracking import read_metrics
from platform.train import run

import optuna

SAMPLERS = {"tpe": optuna.samplers.TPESampler, "random": optuna.samplers.RandomSampler}
PRUNERS = ("median", "none")
STORAGES = ("sqlite", "journal")


def suggest(trial: optuna.Trial, key: str, spec: dict):
    kind = spec.get("type")
    if kind == "float":
        return trial.suggest_float(key, spec["low"], spec["high"], log=spec.get("log", False))
    if kind == "int":
        return trial.suggest_int(key, spec["low"], spec["high"], log=spec.get("log", False))
    if kind == "categorical":
        return trial.suggest_categorical(key, spec["choices"])
    raise ConfigError(f"space.{key}.type: expected float, int or categorical, got {kind!r}")


def storage_file(sweep: dict, study_dir: Path) -> Path:
    return study_dir / ("optuna.journal" if sweep.get("storage", "sqlite") == "journal" else "optuna.db")


def check_study(sweep: dict) -> None:
    for key, value, allowed in (
        ("sampler", sweep.get("sampler", "tpe"), tuple(SAMPLERS)),
        ("pruner", sweep.get("pruner", "median"), PRUNERS),
        ("storage", sweep.get("storage", "sqlite"), STORAGES),
    ):
        if value not in allowed:
            raise ConfigError(f"sweep.{key}: {value!r} is not one of {', '.join(allowed)}")


def storage_of(sweep: dict, study_dir: Path):
    if sweep.get("storage", "sqlite") == "journal":
        from optuna.storages.journal import JournalFileBackend  # the journal backend only where a sweep asks for it

        return optuna.storages.JournalStorage(JournalFileBackend(str(storage_file(sweep, study_dir))))
    return f"sqlite:///{storage_file(sweep, study_dir)}"


def make_study(sweep: dict, study_dir: Path) -> optuna.Study:
    check_study(sweep)
    study_dir.mkdir(parents=True, exist_ok=True)
    storage = storage_of(sweep, study_dir)
    pruner = (
        optuna.pruners.MedianPruner(n_startup_trials=sweep.get("pruner_startup_trials", 2), n_warmup_steps=0)
        if sweep.get("pruner", "median") == "median"
        else optuna.pruners.NopPruner()
    )
    previous = [s.study_name for s in optuna.get_all_study_summaries(storage)]
    existing = (
        len(optuna.load_study(study_name=sweep["name"], storage=storage).trials) if sweep["name"] in previous else 0
    )
    # A continued study draws a fresh stream of proposals: the same seed would propose its first trials again.
    sampler = SAMPLERS[sweep.get("sampler", "tpe")](seed=sweep.get("seed", 0) + existing)
    return optuna.create_study(
        study_name=sweep["name"],
        storage=storage,
        load_if_exists=True,
        direction=sweep.get("direction", "maximize"),
        sampler=sampler,
        pruner=pruner,
    )


DONE = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)


def first_trial_config(sweep: dict, per_run: list[str]):
    """The base composition of every trial, validated: what a trial is before its parameters are drawn."""
    cfg = compose_run([f"budget={sweep['budget']}", *sweep["base"], *per_run, f"tracking.experiment={sweep['name']}"])
    validate(cfg)
    check_study(sweep)
    return cfg


def study_dir_of(sweep: dict, cfg) -> Path:
    return Path(cfg.output_dir).resolve() / sweep["name"] / "_optuna"


def existing_trials(sweep: dict, study_dir: Path) -> list[optuna.trial.FrozenTrial]:
    """The study's trials so far, read without creating its storage; [] before the first trial."""
    if not storage_file(sweep, study_dir).exists():
        return []
    storage = storage_of(sweep, study_dir)
    if sweep["name"] not in [summary.study_name for summary in optuna.get_all_study_summaries(storage)]:
        return []
    return optuna.load_study(study_name=sweep["name"], storage=storage).trials


def plan(sweep: dict, overrides: list[str]) -> Plan:
    """The trials asked for, those completed or pruned so far, and the episodes of the rest at the full budget
    (a pruned trial stops early, so this is the most it takes)."""
    sweep_level, per_run = split_overrides(overrides)
    n_trials = sweep_level.get("n_trials", sweep["n_trials"])
    first = first_trial_config(sweep, per_run)
    study_dir = study_dir_of(sweep, first)
    done = min(n_trials, sum(t.state in DONE for t in existing_trials(sweep, study_dir)))
    path = storage_file(sweep, study_dir)
    return Plan(
        title=title(sweep, "Optuna search"),
        cells=[f"search space: {key} {spec}" for key, spec in sweep["space"].items()]
        + [f"{n_trials} trials of python -m platform {' '.join(sweep['base'])}, one after another in this process"],
        runs=n_trials,
        finished=done,
        budget=f"{first.budget.name}: {first.budget.episodes} episodes per trial, fewer if pruned",
        work_left=(n_trials - done) * first.budget.episodes,
        unit="episode",
        cost=speed_benchmark_cost(),
        launcher="local",
        store=f"Optuna study {path}" if path.exists() else f"no Optuna study at {path} yet",
    )


def run_sweep(sweep: dict, overrides: list[str]) -> list[int]:
    optimize(sweep, overrides)
    return []


def status(sweep: dict, overrides: list[str]) -> str:
    """Every trial so far: its state, parameters and score."""
    first = first_trial_config(sweep, split_overrides(overrides)[1])
    trials = existing_trials(sweep, study_dir_of(sweep, first))
    if not trials:
        return f"no trial yet (no Optuna study at {storage_file(sweep, study_dir_of(sweep, first))})"
    lines = [f"trial {t.number}: {t.state.name.lower()} {t.params} -> {t.value}" for t in trials]
    return "\n".join([*lines, f"{sum(t.state in DONE for t in trials)} of {sweep['n_trials']} trials done"])


def report(sweep: dict, overrides: list[str]) -> dict[str, Path]:
    """The trials and the best one; the trials' runs are in MLflow under the sweep's name."""
    print(status(sweep, overrides))
    return {}


def optimize(sweep: dict, overrides: list[str]) -> optuna.Study:
    """Ask for trials until `n_trials` have completed or been pruned; each trial is one run."""
    sweep_level, per_run = split_overrides(overrides)
    n_trials = sweep_level.get("n_trials", sweep["n_trials"])
    metric = sweep["metric"]
    first = first_trial_config(sweep, per_run)
    study = make_study(sweep, study_dir_of(sweep, first))
    while sum(t.state in DONE for t in study.trials) < n_trials:
        trial = study.ask()
        params = {key: suggest(trial, key, spec) for key, spec in sweep["space"].items()}
        cfg = compose_run(
            [
                f"budget={sweep['budget']}",
                *sweep["base"],
                *[f"{k}={v}" for k, v in params.items()],
                *per_run,
                f"tracking.experiment={sweep['name']}",
                f"seed={sweep.get('seed', 0)}",
            ]
        )
        try:
            validate(cfg)
        except ConfigError:
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
            raise
        scores: list[float] = []

        def should_stop(episodes: int, evaluation: dict) -> bool:
            scores.append(evaluation[metric.removeprefix("eval/")])
            if episodes == 0:
                # Before any training every trial shares one policy; the median pruner judges a trial by its
                # best report, so this one would shield every trial from pruning.
                return False
            trial.report(sum(scores) / len(scores), step=episodes)
            return trial.should_prune()

        summary = run(
            cfg, extra_tags={"optuna_study": sweep["name"], "optuna_trial": str(trial.number)}, should_stop=should_stop
        )
        if summary.get("stopped_early"):
            study.tell(trial, state=optuna.trial.TrialState.PRUNED)
            print(f"trial {trial.number}: {params} -> pruned")
            continue
        # From the run's own records, so a run that had already finished (same params) scores the same.
        history = [r["metrics"][metric] for r in read_metrics(run_identity(cfg)[1]) if metric in r["metrics"]]
        study.tell(trial, sum(history) / len(history))
        print(f"trial {trial.number}: {params} -> {metric} mean {sum(history) / len(history):.4f}")
    best = study.best_trial
    line = " ".join(["python -m platform", *sweep["base"], *[f"{k}={v}" for k, v in best.params.items()], *per_run])
    print(f"best trial {best.number}: {metric} mean {best.value:.4f}\nreproduce it with:\n  {line}")
    return study
