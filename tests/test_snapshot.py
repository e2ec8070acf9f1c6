"""The learning core's numbers, pinned: 9 configurations spanning the agents, the target rules, the presets and
stacked seeds, each run from a fixed seed through what a run does (build, one exploring episode per world stored
as replay items, 10 updates, one noiseless evaluation), compared bit for bit with tests/fixtures/snapshot.json.

The file was written by the code before the learning core was reorganised (one role per file, typed critic
targets), so a rewrite that changes no number leaves this test passing. What is compared, exactly: every logged
loss and mean Q (float.hex), a SHA-256 of every tensor of the replay items and of the agent's whole state (networks,
targets, optimiser states, generators) after the updates, and the evaluation's statistics (float.hex).
`WRITE_SNAPSHOT=1 pytest tests/test_snapshot.py` writes the file anew (and skips): do that only for a change that
is meant to change the numbers.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from platform.train import build_run, run_episodes

import pytest
import torch
from omegaconf import OmegaConf

from components.agents.stacked import StackedLearners
from conftest import compose_config

pytestmark = pytest.mark.usefixtures("one_thread")

SNAPSHOT = Path(__file__).parent / "fixtures" / "snapshot.json"
COMPOSED = Path(__file__).parent / "fixtures" / "composed_agents.json"
UPDATES = 10
# small batches and two worlds keep the 9 configurations within seconds; the networks keep the thesis's sizes
COMMON = ["env.num_envs=2", "agent.batch_size=32", "threads=1", "device=cpu"]
CONFIGS = {
    "td3_one_step": ["target=one_step"],
    "td3_ada_step": ["target=ada_step"],
    "as_n3": ["agent=as", "agent.n=3"],
    "bn": ["agent=bn"],
    "htd3": ["agent=htd3"],
    "htd3_sample_time": ["agent=htd3", "preset=standard"],
    "standard": ["preset=standard"],
    "reference": ["preset=reference"],
    "low_lr_stacked_2": ["network=low_lr", "seeds_per_process=2"],
}


def digest(tensor: torch.Tensor) -> str:
    header = f"{tensor.dtype}{tuple(tensor.shape)}".encode()
    flat = tensor.detach().cpu().contiguous().reshape(-1)
    return hashlib.sha256(header + flat.view(torch.uint8).numpy().tobytes()).hexdigest()


def digests(state, prefix: str = "") -> dict[str, str]:
    """Every tensor of a nested state (dicts, lists, TensorDicts) by its path."""
    if isinstance(state, torch.Tensor):
        return {prefix: digest(state)}
    if isinstance(state, dict):
        return {k: v for key, value in state.items() for k, v in digests(value, f"{prefix}/{key}").items()}
    if isinstance(state, (list, tuple)):
        return {k: v for i, value in enumerate(state) for k, v in digests(value, f"{prefix}/{i}").items()}
    if hasattr(state, "items") and hasattr(state, "batch_size"):  # a TensorDict
        leaves = state.items(include_nested=True, leaves_only=True)
        return {f"{prefix}/{key if isinstance(key, str) else '.'.join(key)}": digest(value) for key, value in leaves}
    return {prefix: repr(state)}


def exact(metrics: dict) -> dict[str, str]:
    return {key: float(value).hex() for key, value in sorted(metrics.items())}


def measure(overrides: list[str]) -> list[dict]:
    """Per learner (two for seeds_per_process=2): items, losses, state after the updates, evaluation."""
    cfg = compose_config(*COMMON, *overrides)
    runs = []
    for k in range(cfg.seeds_per_process):
        cfg.seed = k
        runs.append(build_run(cfg))
    items, losses = [], [[] for _ in runs]
    for env, agent, buffer in runs:
        episode, _ = run_episodes(env, agent, explore=True)
        items.append(agent.make_items(episode))
        buffer.extend(items[-1])
    agents = [agent for _, agent, _ in runs]
    stack = StackedLearners(agents) if len(runs) > 1 else None
    for update in range(UPDATES):
        train_actor = update % 2 == 1
        batches = [buffer.sample(agent.batch_size) for _, agent, buffer in runs]
        if stack is None:
            metrics = [agent.update(batch, train_actor) for agent, batch in zip(agents, batches)]
        else:
            metrics = stack.update(batches, train_actor)
        for logged, values in zip(losses, metrics):
            logged.append(exact({key: value.item() for key, value in values.items()}))
    if stack is not None:
        stack.write_back()
    measured = []
    for (env, agent, _), own_items, own_losses in zip(runs, items, losses):
        _, evaluation = run_episodes(env, agent, explore=False)
        env.close()
        measured.append(
            {
                "items": digests(own_items),
                "losses": own_losses,
                "state": digests(agent.state_dict()),
                "evaluation": exact(evaluation),
            }
        )
    return measured


@pytest.mark.parametrize("name", CONFIGS)
def test_numbers_are_the_snapshots(name):
    measured = measure(CONFIGS[name])
    if os.environ.get("WRITE_SNAPSHOT"):
        written = json.loads(SNAPSHOT.read_text()) if SNAPSHOT.exists() else {}
        written[name] = measured
        SNAPSHOT.write_text(json.dumps(dict(sorted(written.items())), indent=1) + "\n")
        pytest.skip(f"wrote {name} to {SNAPSHOT}")
    expected = json.loads(SNAPSHOT.read_text())[name]
    assert len(measured) == len(expected)
    for mine, theirs in zip(measured, expected):
        assert mine["losses"] == theirs["losses"]
        assert mine["items"] == theirs["items"]
        assert mine["state"] == theirs["state"]
        assert mine["evaluation"] == theirs["evaluation"]


AGENTS = ("td3", "as", "bn", "htd3")
PRESETS = ("thesis", "standard", "reference")


def composed_agents() -> dict[str, dict]:
    return {
        f"agent={agent} preset={preset}": OmegaConf.to_container(
            compose_config(f"agent={agent}", f"preset={preset}"), resolve=True
        )
        for agent in AGENTS
        for preset in PRESETS
    }


def test_agent_configs_compose_as_they_did():
    """Every agent under every preset composes to the config it composed to when the file was written (the agent
    YAMLs inherit from td3.yaml instead of repeating its keys: the same keys and values)."""
    composed = composed_agents()
    if os.environ.get("WRITE_SNAPSHOT"):
        COMPOSED.write_text(json.dumps(composed, indent=1, sort_keys=True) + "\n")
        pytest.skip(f"wrote {COMPOSED}")
    assert composed == json.loads(COMPOSED.read_text())
