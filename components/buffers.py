"""Replay buffers: `torchrl.data.ReplayBuffer`s of 100000 items on `LazyTensorStorage`, with the write and read
orders of standard TD3 or of the thesis code as TorchRL writers and samplers.

The thesis samples batches of 256 from a buffer of 100000 (section 6.5.3); how its code wrote and read them is
`cycling`. An item is one movement (one action for `default`, a sequence of n actions for AS/BN/H-TD3).
- `uniform`: standard TD3. TorchRL's `RoundRobinWriter` (FIFO: once full, the oldest item is overwritten) and
  `RandomSampler` (uniform draws with replacement).
- `cycling`: the thesis code. `RandomOverwriteWriter` (once full, new items overwrite random slots) and
  `CyclingSampler` (batches are consecutive chunks read cycling through the buffer).

Both draw from the buffer's own generator (`seed`), which TorchRL hands to its writer and sampler.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDictBase
from torchrl.data import LazyTensorStorage, RandomSampler, ReplayBuffer, RoundRobinWriter
from torchrl.data.replay_buffers import Sampler, Writer

from components.registry import register


class RandomOverwriteWriter(Writer):
    """The thesis code's write order: items fill the free slots in order; once the buffer is full, each new item
    overwrites a random slot among those filled before this call (`randperm(size)[:overflow]` from the buffer's
    generator), so no item of one call overwrites another of the same call.

    A subclass of TorchRL's `Writer` because its built-in writers overwrite cyclically (`RoundRobinWriter`) or by
    a stored value (`TensorDictMaxValueWriter`), never at random.
    """

    def add(self, data: Any) -> int:
        return int(self.extend(data.unsqueeze(0))[0])

    def extend(self, data: TensorDictBase) -> torch.Tensor:
        count, size, capacity = len(data), len(self._storage), self._storage.max_size
        free = min(count, capacity - size)
        fill = torch.arange(size, size + free, device=self._storage.device)
        # drawn even when nothing overflows, as the thesis code does, so that later draws stay in step with it
        replaced = torch.randperm(size, generator=self._rng, device=self._rng.device)[: count - free]
        index = torch.cat([fill, replaced])
        self._storage.set(index, data)
        return index

    def _empty(self, empty_write_count: bool = True) -> None:
        return  # no state besides the storage's

    def dumps(self, path) -> None:
        Path(path).mkdir(parents=True, exist_ok=True)

    def loads(self, path) -> None:
        return

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        return


class CyclingSampler(Sampler):
    """The thesis code's read order: each batch is the next `batch_size` consecutive stored items, wrapping
    around the end of the filled part, so every stored item is read once per pass through the buffer.

    A subclass of TorchRL's `Sampler` because `SamplerWithoutReplacement(shuffle=False)`, its nearest built-in,
    ends a pass with a short batch (or drops it) and restarts at slot 0, where this one wraps within the batch.
    """

    def __init__(self) -> None:
        self.read_position = 0  # the next chunk's first slot

    def sample(self, storage, batch_size: int) -> tuple[torch.Tensor, dict]:
        size = len(storage)
        if size == 0:
            raise RuntimeError("cannot sample from an empty replay buffer")
        index = (self.read_position + torch.arange(batch_size, device=storage.device)) % size
        self.read_position = int((self.read_position + batch_size) % size)
        return index, {}

    def _empty(self) -> None:
        self.read_position = 0

    def dumps(self, path) -> None:
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        (path / "cycling_sampler.json").write_text(json.dumps(self.state_dict()))

    def loads(self, path) -> None:
        self.load_state_dict(json.loads((Path(path) / "cycling_sampler.json").read_text()))

    def state_dict(self) -> dict[str, Any]:
        return {"read_position": self.read_position}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.read_position = state_dict["read_position"]


class SeededReplayBuffer(ReplayBuffer):
    """A TorchRL `ReplayBuffer` on `LazyTensorStorage(capacity, device)` with its own generator on that device (the
    samplers draw indices there), which `seed` sets.

    `load_state_dict` also reads the checkpoints of the platform's earlier buffer (keys `storage`, `size`,
    `cursor`, `read_position`, `generator`), so runs saved by it resume where they stopped.
    """

    def __init__(self, capacity: int, writer: Writer, sampler: Sampler, device: torch.device | str = "cpu"):
        if capacity <= 0:
            raise ValueError(f"buffer.capacity: must be positive, got {capacity}")
        self.capacity = capacity
        super().__init__(
            storage=LazyTensorStorage(capacity, device=device),
            writer=writer,
            sampler=sampler,
            generator=torch.Generator(device=device),
        )

    def seed(self, seed: int) -> None:
        self._rng.manual_seed(seed)

    def extend(self, items: TensorDictBase) -> torch.Tensor:
        if len(items) > self.capacity:
            raise ValueError(f"buffer.capacity: {len(items)} new items do not fit in {self.capacity}")
        return super().extend(items)

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        if "_storage" not in state_dict:
            state_dict = self._from_earlier_buffer(state_dict)
        super().load_state_dict(state_dict)

    def _from_earlier_buffer(self, state: dict) -> dict:
        """The earlier buffer counted FIFO overwrites in `cursor` (0 until full) and kept the cycling read
        position in `read_position`; TorchRL's round-robin cursor is the next slot to write."""
        writer = self.writer.state_dict()
        if isinstance(self.writer, RoundRobinWriter):
            writer["_cursor"] = (state["size"] + state["cursor"]) % self.capacity
        sampler = {"read_position": state["read_position"]} if isinstance(self.sampler, CyclingSampler) else {}
        return {
            **self.state_dict(),
            "_storage": state["storage"],
            "_writer": writer,
            "_sampler": sampler,
            "_rng": (state["generator"], "cpu"),
        }


@register("buffer", "uniform", "FIFO writes, uniform random batches (standard TD3)")
def make_uniform(capacity: int = 100000, device: torch.device | str = "cpu") -> SeededReplayBuffer:
    """`device`: the run's (not a buffer key)."""
    return SeededReplayBuffer(capacity, RoundRobinWriter(), RandomSampler(), device)


@register("buffer", "cycling", "random-slot overwrites, consecutive chunks cycling through the buffer (thesis code)")
def make_cycling(capacity: int = 100000, device: torch.device | str = "cpu") -> SeededReplayBuffer:
    """`device`: the run's (not a buffer key)."""
    return SeededReplayBuffer(capacity, RandomOverwriteWriter(), CyclingSampler(), device)
