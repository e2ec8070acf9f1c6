"""Throughput of the Chapter 4 experiment's parts: env steps/s of the batched two-arms-and-cubes world (1, 8, 32
worlds, 1 and 2 MuJoCo threads), the prediction-error reward's online step (forward model error, one Adam step,
per batch of fresh transitions), and one update of TorchRL's SACLoss (256-256 and 64-64 MLPs, batch 256),
the parts that price a run of the Fig. 4.1 sweep. Run on demand, not in CI:

    .venv/bin/python bench/speed/ch4_world_speed.py [--steps 200] [--out bench/results/ch4_world_speed.json]

A run of E env steps with N worlds and one learner update per U env steps then takes about
E / env_steps_per_s + (E / N) / intrinsic_steps_per_s + (E / U) / updates_per_s.
The load average is recorded beside the numbers: the machine is shared, and a loaded one gives lower numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
import platform  # noqa: E402

import torch  # noqa: E402
from tensordict import TensorDict  # noqa: E402
from tensordict.nn import NormalParamExtractor, TensorDictModule  # noqa: E402
from torchrl.data import Bounded  # noqa: E402
from torchrl.modules import MLP, ProbabilisticActor, TanhNormal, ValueOperator  # noqa: E402
from torchrl.objectives import SACLoss, SoftUpdate  # noqa: E402

from components.envs.two_arms_cubes import TwoArmsCubesEnv  # noqa: E402
from components.envs.two_arms_cubes.env import OBSERVATION_DIM  # noqa: E402
from components.envs.two_arms_cubes.model import JOINTS  # noqa: E402
from components.intrinsic import IntrinsicConfig, PredictionErrorReward  # noqa: E402

WORLDS = (1, 8, 32)
THREADS = (1, 2)
BATCH = 256
HIDDEN = (256, 64)  # the usual width of SAC's and the forward model's layers, and a small one a 2-core sweep affords


def env_speed(num_envs: int, threads: int, steps: int) -> float:
    """Env steps/s (worlds x control steps) over one episode of uniform random torques."""
    env = TwoArmsCubesEnv(num_envs=num_envs, seed=0, num_threads=threads)
    actions = torch.rand(steps, num_envs, JOINTS, generator=torch.Generator().manual_seed(0)) * 2 - 1
    td = env.reset()
    started = time.perf_counter()
    for action in actions:
        td = env.step(td.set("action", action))["next"]
    elapsed = time.perf_counter() - started
    env.close()
    return num_envs * steps / elapsed


def transitions(count: int) -> TensorDict:
    observation = torch.randn(count, OBSERVATION_DIM)
    return TensorDict(
        observation=observation,
        action=torch.rand(count, JOINTS) * 2 - 1,
        next=TensorDict(observation=observation + 0.01, reward=torch.zeros(count, 1), batch_size=[count]),
        batch_size=[count],
    )


def intrinsic_speed(num_envs: int, calls: int, hidden: int) -> float:
    """Online steps/s of the prediction-error reward (forward model of two `hidden`-unit layers) on batches of
    `num_envs` transitions."""
    torch.manual_seed(0)
    reward = PredictionErrorReward(IntrinsicConfig(hidden=(hidden, hidden)), OBSERVATION_DIM, JOINTS)
    batch = transitions(num_envs)
    for _ in range(5):
        reward(batch.clone())
    started = time.perf_counter()
    for _ in range(calls):
        reward(batch.clone())
    return calls / (time.perf_counter() - started)


def sac_update_speed(updates: int, hidden: int) -> float:
    """Updates/s of TorchRL's SACLoss with its defaults (twin Q, auto entropy target, learned alpha) on a TanhNormal
    actor: one Adam step on the summed losses and a soft target update (tau 0.005) per update, batch 256, the
    stochastic learner's cost per update, with two hidden layers of `hidden` units in the actor and each critic."""
    torch.manual_seed(0)
    spec = Bounded(-1.0, 1.0, (JOINTS,))
    actor_net = torch.nn.Sequential(
        MLP(
            in_features=OBSERVATION_DIM,
            out_features=2 * JOINTS,
            num_cells=[hidden, hidden],
            activation_class=torch.nn.ReLU,
        ),
        NormalParamExtractor(),
    )
    actor = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"],
        distribution_class=TanhNormal,
        spec=spec,
        return_log_prob=True,
    )
    qvalue = ValueOperator(
        MLP(
            in_features=OBSERVATION_DIM + JOINTS,
            out_features=1,
            num_cells=[hidden, hidden],
            activation_class=torch.nn.ReLU,
        ),
        in_keys=["observation", "action"],
    )
    loss = SACLoss(actor, qvalue, action_spec=spec)
    loss.make_value_estimator(gamma=0.99)
    targets = SoftUpdate(loss, tau=0.005)
    optimizer = torch.optim.Adam(loss.parameters(), lr=3e-4)
    batch = transitions(BATCH)
    batch["next", "done"] = torch.zeros(BATCH, 1, dtype=torch.bool)
    batch["next", "terminated"] = torch.zeros(BATCH, 1, dtype=torch.bool)

    def update():
        losses = loss(batch.clone())
        total = losses["loss_actor"] + losses["loss_qvalue"] + losses["loss_alpha"]
        optimizer.zero_grad()
        total.backward()
        optimizer.step()
        targets.step()

    for _ in range(3):
        update()
    started = time.perf_counter()
    for _ in range(updates):
        update()
    return updates / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=200, help="control steps per world count (one episode)")
    parser.add_argument("--calls", type=int, default=200, help="online steps of the intrinsic reward")
    parser.add_argument("--updates", type=int, default=100, help="SAC updates")
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "ch4_world_speed.json"))
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    result = {
        "host": platform.node(),
        "cores": os.cpu_count(),
        "load_average_before": os.getloadavg(),
        "torch_threads": args.torch_threads,
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "env_steps_per_s": {
            f"{n}_worlds_{threads}_threads": env_speed(n, threads, args.steps) for n in WORLDS for threads in THREADS
        },
        "intrinsic_online_steps_per_s": {
            f"batch_{n}_{h}x{h}": intrinsic_speed(n, args.calls, h) for n in (8, 32) for h in HIDDEN
        },
        "sac_updates_per_s_batch_256": {f"{h}x{h}": sac_update_speed(args.updates, h) for h in HIDDEN},
        "load_average_after": os.getloadavg(),
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
