"""K learners stacked into one update (`components.agents.stacked`) against the same K learners updated one by one."""

from __future__ import annotations

from platform.build import build_agent, build_buffer

import pytest
import torch
from episodes import synthetic_episode

from components.agents.stacked import StackedLearners
from conftest import compose_config

pytestmark = pytest.mark.usefixtures("one_thread")

OBS, GOAL, ACTION = 6, 2, 3
SEEDS = (0, 1)
# relative tolerance of the stacked numbers in float64: batched matmuls may sum in another order than single ones
RELATIVE = 1e-9
CONFIGS = {
    "default (thesis)": ["preset=thesis"],
    "reference TD3 (sample-time targets, smoothing noise in the batch)": ["preset=reference"],
    "AS n=5": ["preset=thesis", "agent=as"],
    "BN": ["preset=thesis", "agent=bn"],
    "H-TD3, sample-time targets": ["preset=thesis", "agent=htd3", "target.timing=sample", "target.alpha=binary"],
    "keras Adam": ["preset=thesis", "agent.optimizer=keras_adam"],
}


def learner(cfg, seed: int):
    torch.manual_seed(seed)
    agent = build_agent(cfg, OBS, GOAL, ACTION)
    agent.seed(seed)
    return agent


def episode(seed: int, n: int, movements: int = 6, worlds: int = 3):
    g = torch.Generator().manual_seed(100 + seed)
    explored = torch.rand(worlds, movements, generator=g) < 0.5
    return synthetic_episode(explored, n, (OBS, GOAL, ACTION), g)


def buffers_of(cfg, agents, seeds=SEEDS):
    buffers = []
    for seed, agent in zip(seeds, agents):
        buffer = build_buffer(cfg)
        buffer.seed(seed + 3)
        buffer.extend(agent.make_items(episode(seed, agent.n_actions)))
        buffers.append(buffer)
    return buffers


def relative_gap(a: torch.Tensor, b: torch.Tensor) -> float:
    """||a - b|| / ||b||: Adam divides by sqrt(v), so on elements with tiny gradients a rounding difference in
    the gradient moves the step by up to lr; the norm weighs those elements by their size."""
    return ((a - b).norm() / b.norm().clamp_min(1e-12)).item()


def tensors(state, prefix=""):
    """Every tensor in a (nested) state dict, by its path."""
    if isinstance(state, torch.Tensor):
        yield prefix, state
    elif isinstance(state, dict):
        for key, value in state.items():
            yield from tensors(value, f"{prefix}/{key}")


# In float32 the other summation order's rounding can grow within 6 updates (2.6e-2 measured on BN's policy with
# other random data, against 0.0 in float64), so whether the stacked update is the same update is checked in
# float64 (conftest.py's fixture), where the largest gap measured was 3.5e-12.
@pytest.mark.usefixtures("float64")
@pytest.mark.parametrize("overrides", CONFIGS.values(), ids=CONFIGS.keys())
def test_stacked_learners_update_as_the_same_learners_one_by_one(overrides):
    cfg = compose_config(*overrides, "agent.batch_size=16")
    alone = [learner(cfg, seed) for seed in SEEDS]
    together = [learner(cfg, seed) for seed in SEEDS]
    alone_buffers, together_buffers = buffers_of(cfg, alone), buffers_of(cfg, together)
    stacked = StackedLearners(together)
    for update in range(6):
        train_actor = update % 2 == 1
        expected = [a.update(b.sample(16), train_actor) for a, b in zip(alone, alone_buffers)]
        got = stacked.update([b.sample(16) for b in together_buffers], train_actor)
        for mine, theirs in zip(got, expected):
            assert mine.keys() == theirs.keys()
            for name in theirs:
                assert mine[name].item() == pytest.approx(theirs[name].item(), rel=RELATIVE, abs=1e-12), (update, name)
    stacked.write_back()
    for mine, theirs in zip(together, alone):
        ours, reference = dict(tensors(mine.state_dict())), dict(tensors(theirs.state_dict()))
        assert ours.keys() == reference.keys()
        assert {tensor.dtype for tensor in reference.values() if tensor.is_floating_point()} == {torch.float64}
        for path, tensor in reference.items():
            assert ours[path].shape == tensor.shape, path
            assert relative_gap(ours[path].double(), tensor.double()) <= RELATIVE, path
            # a checkpoint holds this learner's numbers only, not the whole stack behind its views
            assert ours[path].untyped_storage().nbytes() == tensor.untyped_storage().nbytes(), path


@pytest.mark.parametrize("overrides", [["preset=thesis"], ["preset=thesis", "agent=as"]], ids=["default", "AS n=5"])
def test_a_learners_numbers_do_not_depend_on_how_many_share_its_stack(overrides):
    """Each slice of a batched matmul sums as every other slice does, so seeds 0 and 1 stacked with two more
    learners take the same steps, bit for bit, as stacked alone: a sweep may group a cell's seeds in jobs of
    any K >= 2 (a job of one is the run made alone)."""
    cfg = compose_config(*overrides, "agent.batch_size=16")
    seeds = {2: (0, 1), 4: (0, 1, 2, 3)}
    learners = {k: [learner(cfg, seed) for seed in group] for k, group in seeds.items()}
    buffers = {k: buffers_of(cfg, learners[k], group) for k, group in seeds.items()}
    stacks = {k: StackedLearners(group) for k, group in learners.items()}
    for update in range(6):
        metrics = {k: stacks[k].update([b.sample(16) for b in buffers[k]], update % 2 == 1) for k in seeds}
        for pair, quad in zip(metrics[2], metrics[4][:2]):
            assert {name: value.item() for name, value in pair.items()} == {
                name: value.item() for name, value in quad.items()
            }, update
    for stack in stacks.values():
        stack.write_back()
    for pair, quad in zip(learners[2], learners[4][:2]):
        theirs = dict(tensors(quad.state_dict()))
        assert all(torch.equal(tensor, theirs[path]) for path, tensor in tensors(pair.state_dict()))


def test_each_learner_acts_with_its_own_slice_of_the_stack():
    cfg = compose_config("preset=thesis")
    agents = [learner(cfg, seed) for seed in SEEDS]
    observation, goal = torch.randn(4, OBS), torch.randn(4, GOAL)
    before = [a.act(observation, goal, explore=False)["action"] for a in agents]
    stacked = StackedLearners(agents)
    assert all(torch.equal(a.act(observation, goal, explore=False)["action"], b) for a, b in zip(agents, before))
    assert not torch.equal(before[0], before[1])  # two seeds, two policies
    buffers = buffers_of(cfg, agents)
    for _ in range(3):
        stacked.update([b.sample(32) for b in buffers], train_actor=True)
    after = [a.act(observation, goal, explore=False)["action"] for a in agents]
    assert not any(torch.equal(a, b) for a, b in zip(after, before))  # the steps moved what each learner acts with


def test_a_stack_built_from_restored_learners_continues_their_optimiser_states():
    cfg = compose_config("preset=thesis")
    first = [learner(cfg, seed) for seed in SEEDS]
    buffers = buffers_of(cfg, first)
    stacked = StackedLearners(first)
    for _ in range(2):
        stacked.update([b.sample(32) for b in buffers], train_actor=True)
    stacked.write_back()
    saved = [a.state_dict() for a in first]
    restored = [learner(cfg, seed + 10) for seed in SEEDS]
    for agent, state in zip(restored, saved):
        agent.load_state_dict(state)
    batches = [b.sample(32) for b in buffers]
    continued = StackedLearners(restored).update([b.clone() for b in batches], train_actor=True)
    original = stacked.update(batches, train_actor=True)
    # the same stacked arithmetic from the same state: bitwise
    assert [{k: v.item() for k, v in m.items()} for m in continued] == [
        {k: v.item() for k, v in m.items()} for m in original
    ]


def test_learners_of_different_configs_do_not_stack():
    agents = [learner(compose_config("preset=thesis"), 0), learner(compose_config("preset=thesis", "agent.tau=0.1"), 1)]
    with pytest.raises(ValueError, match="seeds_per_process"):
        StackedLearners(agents)
