"""Replay buffers: FIFO/uniform (standard TD3) and random-overwrite/cycling chunks (thesis code)."""

import torch
from tensordict import TensorDict

from components.buffers import make_cycling, make_uniform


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
