"""`device` (auto, cpu, cuda) and `precision` (fp32, bf16): the config checks, the run keys, bf16 autocast in the
networks, and a bf16 run. On a machine without CUDA (CI), `device=cuda` is a one-line config error."""

import json
import subprocess
from pathlib import Path
from platform.build import ConfigError, build_agent, build_buffer, resolve_device, validate
from platform.tracking import run_key
from platform.train import run

import pytest
import torch
from episodes import synthetic_episode
from omegaconf import OmegaConf, open_dict

from components.networks import EnsembleLinear
from conftest import compose_config

ROOT = Path(__file__).resolve().parents[1]
OBS, GOAL, ACTION = 4, 1, 2
no_cuda = pytest.mark.skipif(torch.cuda.is_available(), reason="checks the machine without CUDA")


def key(*overrides: str) -> str:
    cfg = compose_config("budget=local", *overrides)
    return run_key(OmegaConf.to_container(cfg, resolve=True), cfg.seed)


@no_cuda
def test_device_cuda_without_cuda_is_a_one_line_config_error():
    with pytest.raises(ConfigError) as error:
        validate(compose_config("device=cuda"))
    message = str(error.value)
    assert message.startswith("device: cuda") and "no CUDA device" in message and "\n" not in message


@pytest.mark.parametrize("override, name", [("device=tpu", "device"), ("precision=fp16", "precision")])
def test_unknown_device_or_precision_is_a_one_line_config_error(override, name):
    with pytest.raises(ConfigError) as error:
        validate(compose_config(override))
    assert str(error.value).startswith(f"{name}: ") and "\n" not in str(error.value)


@no_cuda
@pytest.mark.e2e
def test_cli_device_cuda_without_cuda_stops_before_anything_runs(tmp_path, cli):
    out = subprocess.run(cli("device=cuda", "budget=smoke", "progress=false"), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("config error: device: cuda"), out.stderr
    assert not (tmp_path / "runs").exists() and not (tmp_path / "mlflow.db").exists()


@no_cuda
def test_auto_is_the_cpu_here_and_the_device_is_not_in_the_run_key():
    assert resolve_device("auto") == torch.device("cpu")
    cfg = compose_config()
    agent, buffer = build_agent(cfg, OBS, GOAL, ACTION), build_buffer(cfg)
    assert agent.device == torch.device("cpu") and buffer.storage.device == torch.device("cpu")
    assert key("device=auto") == key("device=cpu") == key("device=cuda") == key()


def test_bf16_is_another_run_key_and_fp32_keeps_the_key_of_a_config_without_the_key():
    assert key("precision=bf16") != key("precision=fp32")
    cfg = OmegaConf.to_container(compose_config("budget=local"), resolve=True)
    without = {k: v for k, v in cfg.items() if k != "precision"}  # a config from before `precision` existed
    assert run_key(without, 0) == run_key(cfg, 0)


@pytest.mark.parametrize("agent_name", ["td3", "htd3"])
def test_bf16_runs_the_network_matmuls_in_bfloat16_on_fp32_parameters_and_optimiser_states(agent_name):
    """Inside the update (critic and actor losses) and when acting, the critics' and the policy's layers compute in
    bfloat16; the parameters, the optimisers' moments, the networks' outputs and the losses stay float32."""
    cfg = compose_config(f"agent={agent_name}", "precision=bf16", "agent.batch_size=8")
    torch.manual_seed(0)
    agent = build_agent(cfg, OBS, GOAL, ACTION)
    agent.seed(0)
    layer_dtypes = []
    layers = [m for m in agent.__dict__.values() if isinstance(m, torch.nn.Module) for m in m.modules()]
    for layer in layers:
        if isinstance(layer, (EnsembleLinear, torch.nn.Linear)):
            layer.register_forward_hook(lambda module, inputs, output: layer_dtypes.append(output.dtype))
    plan = agent.act(torch.randn(8, OBS), torch.randn(8, GOAL), explore=True)
    assert set(layer_dtypes) == {torch.bfloat16} and plan["action"].dtype == torch.float32
    g = torch.Generator().manual_seed(1)
    n = agent.n_actions
    batch = agent.make_items(
        compose_episode(n, g, d_z=cfg.agent.bottleneck) if agent_name == "htd3" else compose_episode(n, g)
    )[:8]
    layer_dtypes.clear()
    metrics = agent.update(batch, train_actor=True)
    assert set(layer_dtypes) == {torch.bfloat16}
    assert all(value.dtype == torch.float32 and torch.isfinite(value) for value in metrics.values())
    parameters = [p for m in layers for p in m.parameters(recurse=False)]
    assert parameters and all(p.dtype == torch.float32 for p in parameters)
    optimisers = [v for v in agent.__dict__.values() if isinstance(v, torch.optim.Optimizer)]
    moments = [t for o in optimisers for state in o.state.values() for t in state.values() if torch.is_tensor(t)]
    assert moments and all(t.dtype == torch.float32 for t in moments if t.is_floating_point())


def test_fp32_runs_the_network_matmuls_in_float32():
    torch.manual_seed(0)
    agent = build_agent(compose_config(), OBS, GOAL, ACTION)
    dtypes = []
    agent.critic.layers[0].register_forward_hook(lambda module, inputs, output: dtypes.append(output.dtype))
    agent.loss_module.value_loss(agent.make_items(compose_episode(1, torch.Generator().manual_seed(1)))[:8])
    assert dtypes == [torch.float32]


def compose_episode(n: int, g: torch.Generator, d_z: int = 200, movements: int = 4, envs: int = 2):
    """Random episodes [envs, n * movements], every other movement exploring on z."""
    explored = (torch.arange(movements) % 2 == 0).repeat(envs, 1)
    return synthetic_episode(explored, n, (OBS, GOAL, ACTION), g, on_z=explored, d_z=d_z)


@pytest.mark.slow
def test_a_bf16_run_completes_and_is_tagged_with_its_device_and_precision(tmp_path):
    import mlflow

    cfg = compose_config("budget=smoke", "budget.episodes=8", "progress=false", "threads=1", "precision=bf16")
    with open_dict(cfg):
        cfg.output_dir, cfg.tracking.video_episodes = str(tmp_path / "runs"), 0
        cfg.tracking.uri = f"sqlite:///{tmp_path}/mlflow.db"
    summary = run(cfg)
    fp32 = compose_config("budget=smoke", "budget.episodes=8", "progress=false", "threads=1")
    assert summary["run_key"] != run_key(OmegaConf.to_container(fp32, resolve=True), 0)
    finished = json.loads((tmp_path / "runs" / "hrl-platform" / summary["run_key"] / "finished.json").read_text())
    assert finished["updates"] > 0 and finished["episodes"] == 8
    tags = mlflow.MlflowClient(cfg.tracking.uri).get_run(summary["mlflow_run_id"]).data.tags
    assert (tags["device"], tags["precision"]) == ("cpu", "bf16")
