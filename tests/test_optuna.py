"""Optuna search through the platform: a 4-trial study at the smoke budget, pruned, resumed, in MLflow."""

import subprocess

import optuna
import pytest
from mlflow import MlflowClient

from conftest import ROOT


@pytest.mark.slow
@pytest.mark.e2e
def test_study_prunes_resumes_and_tracks_every_trial(tmp_path, cli):
    command = ["sweep=smoke_optuna", "progress=false", "threads=1"]
    first = subprocess.run(cli(*command, "n_trials=2"), cwd=ROOT, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr[-3000:]
    second = subprocess.run(cli(*command, "n_trials=4"), cwd=ROOT, capture_output=True, text=True)  # continued
    assert second.returncode == 0, second.stderr[-3000:]
    assert (
        "reproduce it with:" in second.stdout
        and "network.policy_lr=0.0001" in second.stdout.split("reproduce it with:")[1]
    )

    study = optuna.load_study(
        study_name="smoke_optuna", storage=f"sqlite:///{tmp_path}/runs/smoke_optuna/_optuna/optuna.db"
    )
    states = [t.state for t in study.trials]
    assert len(states) == 4 and states.count(optuna.trial.TrialState.PRUNED) >= 1
    assert all(s in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED) for s in states)
    # The deliberately bad region is always stopped, once the pruner's one startup trial is done; a trial of the
    # good region may be stopped too, when it starts worse than the completed ones (the median rule).
    bad = [t for t in study.trials if t.params["network.policy_lr"] == 1.0 and t.number >= 1]
    assert bad and all(t.state == optuna.trial.TrialState.PRUNED for t in bad)

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("smoke_optuna").experiment_id])
    assert sorted(int(r.data.tags["optuna_trial"]) for r in runs) == [0, 1, 2, 3]
