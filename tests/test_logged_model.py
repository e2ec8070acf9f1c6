"""MLflow as its users expect: a run's experiment is the platform's (no stray `default` beside MLflow's own
`Default`), the closing lines give the UI on the port asked for, the final policy is an MLflow model that
`mlflow.pytorch.load_model` opens and acts with, and the learning curve has the panels of the env's metrics only."""

import json
import subprocess

import mlflow
import pytest
import torch
from mlflow import MlflowClient
from PIL import Image

from conftest import ROOT, compose_config

pytestmark = pytest.mark.e2e  # a real run through the CLI

# dm_control cartpole, 2 worlds of 20 control steps, 2 rounds: seconds
DMC = [
    "env=dmc",
    "env.task=cartpole-balance",
    "env.num_envs=2",
    "env.episode_steps=20",
    "budget=smoke",
    "budget.episodes=4",
    "progress=false",
    "tracking.video_episodes=0",
]


def test_dmc_run_logs_a_loadable_policy_in_the_platform_experiment(tmp_path, cli):
    out = subprocess.run(cli(*DMC, "tracking.ui_port=5123"), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    (run_dir,) = (tmp_path / "runs" / "hrl-platform").iterdir()
    summary = json.loads((run_dir / "finished.json").read_text())
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    client = MlflowClient(uri)
    assert sorted(e.name for e in client.search_experiments()) == ["Default", "hrl-platform"]
    experiment = client.get_experiment_by_name("hrl-platform")
    assert summary["mlflow_experiment_id"] == experiment.experiment_id

    # The UI command and address on the port given.
    last = out.stdout.strip().splitlines()[-1]
    assert f"ui --backend-store-uri {uri} --port 5123, then http://127.0.0.1:5123/#/experiments/" in last

    # The logged model: the run's output, with a signature, and the policy of final_agent.pt when it acts.
    run = client.get_run(summary["mlflow_run_id"])
    (output,) = run.outputs.model_outputs
    assert summary["mlflow_model_uri"] == f"models:/{output.model_id}"
    mlflow.set_tracking_uri(uri)
    info = mlflow.models.get_model_info(summary["mlflow_model_uri"])
    assert info.signature is not None and info.signature.inputs.inputs[0].shape == (-1, 5)  # cartpole: 5 numbers
    loaded = mlflow.pytorch.load_model(summary["mlflow_model_uri"])
    from platform.build import build_agent

    agent = build_agent(compose_config(*DMC), 5, 0, 1)
    agent.load_state_dict(torch.load(run_dir / "final_agent.pt", weights_only=False))
    states = torch.randn(7, 5, generator=torch.Generator().manual_seed(0))
    actions = loaded(states)
    assert actions.shape == (7, 1, 1) and actions.abs().max() <= 1
    assert torch.equal(actions, agent.policy(states))

    # The learning curve of a task without a success rate: the return panel only (2.5 in of 100 dpi per panel).
    assert Image.open(run_dir / "learning_curve.png").size[1] == 100 * (1.5 + 2.5 * 1)
    assert "learning_curve.png" in {a.path for a in client.list_artifacts(run.info.run_id)}
