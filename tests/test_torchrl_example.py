"""docs/torchrl_example.py: the thesis agent's TorchRL parts train in a plain TorchRL loop, without the platform."""

import importlib.util
import math
from pathlib import Path

import torch

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "torchrl_example.py"


def test_the_torchrl_example_trains_the_thesis_agent_without_the_platform():
    spec = importlib.util.spec_from_file_location("torchrl_example", EXAMPLE)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        result = example.main(episodes=1, updates=2, num_envs=2)
    finally:
        torch.set_num_threads(threads)
    assert result["items"] == 2 * 150  # one item per control step of each world's episode (n = 1)
    assert math.isfinite(result["critic_loss"]) and result["critic_loss"] > 0
    assert math.isfinite(result["actor_loss"]) and result["actor_loss"] != 0
