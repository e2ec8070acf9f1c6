"""Replay buffers: FIFO/uniform (standard TD3) and random-overwrite/cycling chunks (thesis code)."""

import hashlib
from pathlib import Path

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, RandomSampler, ReplayBuffer, RoundRobinWriter

from components.buffers import CyclingSampler, RandomOverwriteWriter, make_cycling, make_uniform

FIXTURES = Path(__file__).parent / "fixtures"


def items(values):
    return TensorDict({"x": torch.tensor(values, dtype=torch.float32)}, batch_size=[len(values)])


def test_cycling_reads_consecutive_chunks_and_wraps():
    buffer = make_cycling(capacity=10)
    buffer.extend(items(range(7)))
    assert buffer.sample(3)["x"].tolist() == [0, 1, 2]
    assert buffer.sample(3)["x"].tolist() == [3, 4, 5]
    assert buffer.sample(3)["x"].tolist() == [6, 0, 1]


def test_random_overwrite_keeps_every_new_item_once_full():
    buffer = make_cycling(capacity=6)
    buffer.seed(0)
    buffer.extend(items(range(4)))
    buffer.extend(items(range(10, 14)))  # 2 fill free slots, 2 overwrite random old slots
    stored = buffer.storage.get(torch.arange(6))["x"].tolist()
    assert len(buffer) == 6 and set(range(10, 14)) <= set(stored)
    assert stored[4:] == [10, 11]


def test_uniform_is_fifo_and_samples_what_is_stored():
    buffer = make_uniform(capacity=4)
    buffer.seed(0)
    buffer.extend(items([0, 1, 2]))
    buffer.extend(items([3, 4]))  # overwrites the oldest (0)
    assert buffer.storage.get(torch.arange(4))["x"].tolist() == [4, 1, 2, 3]
    drawn = buffer.sample(1000)["x"]
    assert set(drawn.tolist()) == {1, 2, 3, 4}
    assert (drawn == 4).float().mean().item() > 0.2


def test_state_dict_round_trip_continues_identically():
    a = make_uniform(capacity=50)
    a.seed(3)
    a.extend(items(range(30)))
    b = make_uniform(capacity=50)
    b.load_state_dict(a.state_dict())
    assert torch.equal(a.sample(16)["x"], b.sample(16)["x"])


def numbered(start, count):
    """Items whose content is their write order, with a nested field as H-TD3's items have."""
    x = torch.arange(start, start + count, dtype=torch.float64)
    return TensorDict({"x": x, "high": TensorDict({"y": -x}, [count])}, [count])


# What the platform's earlier hand-written buffer (before it became a TorchRL ReplayBuffer) drew on this sequence:
# the SHA-256 of every sampled item's write order, recorded from that code.
EARLIER_DRAWS = {
    "cycling": "501c3e3a0b1ac04f326a3c97eaeb90a8797f1101b4700c87eb59f8b1698316a3",
    "uniform": "140fe24601722a2e76dcc10bf1fea6b6b143ffcc1789b4f0de5b972d5825ba3e",
}


@pytest.mark.parametrize("name", ["cycling", "uniform"])
def test_draws_are_bit_identical_to_the_earlier_buffer(name):
    buffer = {"cycling": make_cycling, "uniform": make_uniform}[name](capacity=1000)
    buffer.seed(11)
    drawn, written = [], 0
    for _ in range(30):  # 3600 items through 1000 slots: filling, then overwriting
        buffer.extend(numbered(written, 120))
        written += 120
        for _ in range(50):
            batch = buffer.sample(64)
            assert torch.equal(batch["high", "y"], -batch["x"])
            drawn.append(batch["x"])
    assert hashlib.sha256(torch.cat(drawn).numpy().tobytes()).hexdigest() == EARLIER_DRAWS[name]


def test_buffers_are_torchrl_replay_buffers_with_the_thesis_writer_and_sampler():
    cycling, uniform = make_cycling(capacity=4), make_uniform(capacity=4)
    assert isinstance(cycling, ReplayBuffer) and isinstance(uniform, ReplayBuffer)
    assert isinstance(cycling.writer, RandomOverwriteWriter) and isinstance(cycling.sampler, CyclingSampler)
    assert isinstance(uniform.writer, RoundRobinWriter) and isinstance(uniform.sampler, RandomSampler)
    assert isinstance(cycling.storage, LazyTensorStorage)


@pytest.mark.parametrize("name", ["cycling", "uniform"])
def test_checkpoint_of_the_earlier_buffer_resumes_its_draws(name):
    """tests/fixtures/buffer_checkpoint_e60455c.pt holds the earlier buffer's state_dict (capacity 8, seed 5) after
    items 0-4 and 10-14 and three batches of 3; the expected batches are what that buffer drew next."""
    earlier = torch.load(FIXTURES / "buffer_checkpoint_e60455c.pt", weights_only=False)[name]
    buffer = {"cycling": make_cycling, "uniform": make_uniform}[name](capacity=8)
    buffer.load_state_dict(earlier)
    assert len(buffer) == 8
    buffer.extend(numbered(20, 4))
    next_batches = {
        "cycling": [[23, 21, 14], [4, 10, 20], [12, 22, 23], [21, 14, 4]],
        "uniform": [[22, 12, 11], [21, 13, 11], [13, 12, 22], [12, 14, 23]],
    }[name]
    assert [buffer.sample(3)["x"].tolist() for _ in range(4)] == next_batches


@pytest.mark.parametrize("name", ["cycling", "uniform"])
def test_checkpoint_round_trip_continues_writes_and_reads(name):
    make = {"cycling": make_cycling, "uniform": make_uniform}[name]
    a = make(capacity=8)
    a.seed(2)
    a.extend(numbered(0, 6))
    a.sample(5)
    b = make(capacity=8)
    b.load_state_dict(a.state_dict())
    for buffer in (a, b):
        buffer.extend(numbered(6, 5))  # overflows: the writer's draw and cursor must continue
    assert torch.equal(a.storage.get(torch.arange(8))["x"], b.storage.get(torch.arange(8))["x"])
    assert torch.equal(a.sample(7)["x"], b.sample(7)["x"])
