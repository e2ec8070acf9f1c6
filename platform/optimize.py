"""Hyper-parameter search with Optuna 5 (ask/tell), for sweep files with `kind: optuna`.

The sweep file defines the search space over component parameters (config keys), the objective metric
(the mean of all evaluations of a run, the thesis's score), the sampler (TPE by default), the pruner (median
pruner on the running evaluation score), n_trials and the storage: a SQLite file by default, or Optuna's
journal file for a shared cluster filesystem. Trials are ordinary runs, tracked in MLflow with the tags
`optuna_study` and `optuna_trial`. Re-running the same study name continues the study.
"""

from __future__ import annotations

from pathlib import Path
from platform.build import ConfigError, validate
from platform.run import run, run_identity
from platform.sweep import compose_run, split_overrides
from platform.tracking import read_metrics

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


def make_study(sweep: dict, study_dir: Path) -> optuna.Study:
    for key, value, allowed in (
        ("sampler", sweep.get("sampler", "tpe"), tuple(SAMPLERS)),
        ("pruner", sweep.get("pruner", "median"), PRUNERS),
        ("storage", sweep.get("storage", "sqlite"), STORAGES),
    ):
        if value not in allowed:
            raise ConfigError(f"sweep.{key}: {value!r} is not one of {', '.join(allowed)}")
    study_dir.mkdir(parents=True, exist_ok=True)
    if sweep.get("storage", "sqlite") == "journal":
        from optuna.storages.journal import JournalFileBackend

        storage = optuna.storages.JournalStorage(JournalFileBackend(str(study_dir / "optuna.journal")))
    else:
        storage = f"sqlite:///{study_dir / 'optuna.db'}"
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


def optimize(sweep: dict, overrides: list[str]) -> optuna.Study:
    """Ask for trials until `n_trials` have completed or been pruned; each trial is one run."""
    sweep_level, per_run = split_overrides(overrides)
    n_trials = sweep_level.get("n_trials", sweep["n_trials"])
    metric = sweep["metric"]
    first = compose_run([f"budget={sweep['budget']}", *sweep["base"], *per_run])
    study = make_study(sweep, Path(first.output_dir).resolve() / sweep["name"] / "_optuna")
    done = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    while sum(t.state in done for t in study.trials) < n_trials:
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
