"""Replay buffers: 100000 items on TorchRL storage, with the thesis's write and read orders as options.

An item is one movement (one action for `default`, a sequence of n actions for AS/BN/H-TD3).
- `uniform`: standard TD3. Writes overwrite the oldest item once full (FIFO); batches are uniform draws.
- `cycling`: the thesis code. Once full, new items overwrite random slots; batches are consecutive
  chunks read cycling through the buffer.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage

from components.registry import register


class ReplayBuffer:
    def __init__(self, capacity: int, sampling: str, overwrite: str):
        if capacity <= 0:
            raise ValueError(f"buffer.capacity: must be positive, got {capacity}")
        self.capacity, self.sampling, self.overwrite = capacity, sampling, overwrite
        self.storage = LazyTensorStorage(capacity)
        self.size = 0  # items stored
        self.cursor = 0  # next slot for FIFO writes and next chunk start for cycling reads
        self.read_position = 0
        self.generator = torch.Generator()

    def seed(self, seed: int) -> None:
        self.generator.manual_seed(seed)

    def __len__(self) -> int:
        return self.size

    def _write_indices(self, count: int) -> torch.Tensor:
        free = min(count, self.capacity - self.size)
        fill = torch.arange(self.size, self.size + free)
        overflow = count - free
        if self.overwrite == "random":  # among the slots filled before this call, so no new item is lost
            replaced = torch.randperm(self.size, generator=self.generator)[:overflow]
        else:
            replaced = (self.cursor + torch.arange(overflow)) % self.capacity
            self.cursor = int((self.cursor + overflow) % self.capacity)
        return torch.cat([fill, replaced])

    def extend(self, items: TensorDict) -> None:
        count = items.batch_size[0]
        if count > self.capacity:
            raise ValueError(f"buffer.capacity: {count} new items do not fit in {self.capacity}")
        self.storage.set(self._write_indices(count), items)
        self.size = min(self.capacity, self.size + count)

    def sample(self, batch_size: int) -> TensorDict:
        if self.sampling == "cycling":
            index = (self.read_position + torch.arange(batch_size)) % self.size
            self.read_position = int((self.read_position + batch_size) % self.size)
        else:
            index = torch.randint(self.size, (batch_size,), generator=self.generator)
        return self.storage.get(index)

    def state_dict(self) -> dict:
        return {
            "storage": self.storage.state_dict(),
            "size": self.size,
            "cursor": self.cursor,
            "read_position": self.read_position,
            "generator": self.generator.get_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.storage.load_state_dict(state["storage"])
        self.size, self.cursor, self.read_position = state["size"], state["cursor"], state["read_position"]
        self.generator.set_state(state["generator"])


@register("buffer", "uniform", "FIFO writes, uniform random batches (standard TD3)")
def make_uniform(capacity: int = 100000) -> ReplayBuffer:
    return ReplayBuffer(capacity, sampling="uniform", overwrite="oldest")


@register("buffer", "cycling", "random-slot overwrites, consecutive chunks cycling through the buffer (thesis code)")
def make_cycling(capacity: int = 100000) -> ReplayBuffer:
    return ReplayBuffer(capacity, sampling="cycling", overwrite="random")
