"""Chapter 5's learner (section 5.4.1, Tables B.1-B.2): DQN on the codes of the two pathways' encoders, rewarded by
the improvement of their reconstruction (eq. 5.15).

- Each joint has its own critic Q_j (Table B.1: per scale conv 2x2 and max-pool 2x2, flattened and concatenated,
  FC 200, FC n_j actions) on the codes of the pathway that controls it (section 5.3.3): the magnocellular one for
  pan and tilt (speeds), the parvocellular one for vergence and cyclovergence (angles).
- Joint j's reward is eq. 5.15 on its pathway's mean reconstruction error l (eq. 5.12).
- Acting: TorchRL's QValueModule (greedy action of each Q_j) and EGreedyModule (epsilon = 0.05), per joint.
- Learning: each Q_j regresses its chosen action's value on r_t + gamma max_a Q_j(s_t+1, a) with the Huber loss;
  at the thesis's gamma = 0 the target is the reward. The critics' parameters are disjoint, so the sum of the four
  losses trains each critic on its own loss. The autoencoders learn their reconstruction losses (eq. 5.11) on the
  same batch; the critics read the codes detached, so only reconstruction shapes the codes.

TorchRL's DQNLoss takes one action and one reward per sample and a value network it copies as its target; here
each sample has four actions, two rewards from two encoders, and the codes come from encoders that learn in the
same step, so the loss is written out (`td_loss`) rather than four DQNLoss instances fed re-encoded batches. The
thesis names no target network; with gamma = 0 none is needed, and with gamma > 0 this bootstraps from the online
critic.
"""

from __future__ import annotations

import dataclasses

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.data import Categorical
from torchrl.modules import EGreedyModule, QValueModule

from components.buffers import SeededReplayBuffer, make_uniform
from components.encoders.binocular import SCALES, TABLE_B1, AECEncoderConfig, PathwayEncoder, pathway_keys
from components.registry import register

JOINTS = ("pan", "tilt", "vergence", "cyclovergence")  # the env's action order (components/envs/binocular/env.py)
JOINT_PATHWAY = {"pan": "magno", "tilt": "magno", "vergence": "parvo", "cyclovergence": "parvo"}  # section 5.3.3


def aec_reward(loss_now: torch.Tensor, loss_next: torch.Tensor, scale: float) -> torch.Tensor:
    """Eq. 5.15: r_t = C (l_t - l_t+1), the improvement of the reconstruction error l (eq. 5.12)."""
    return scale * (loss_now - loss_next)


def q_target(reward: torch.Tensor, next_values: torch.Tensor, gamma: float) -> torch.Tensor:
    """The DQN target r_t + gamma max_a Q(s_t+1, a) (eq. 5.16's return, one step); the reward itself at gamma = 0.
    next_values: [B, actions]."""
    return reward + gamma * next_values.max(dim=-1).values


def td_loss(values: torch.Tensor, action: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Section 5.4.1: the Huber loss (delta 1) between Q(s_t, a_t) and the target, averaged over the batch.
    values: [B, actions], action: [B] indices, target: [B]."""
    chosen = values.gather(-1, action[:, None]).squeeze(-1)
    return torch.nn.functional.smooth_l1_loss(chosen, target.detach())


@dataclasses.dataclass(frozen=True)
class AECLearnerConfig:
    """Tables B.1-B.2 and section 5.4.2; `critic_filters` is not in the thesis."""

    gamma: float = 0.0
    epsilon: float = 0.05
    reward_scale: float = 600.0  # C of eq. 5.15
    encoder_lr: float = 5e-4
    critic_lr: float = 5e-4
    batch_size: int = 200
    buffer_size: int = 1000
    critic_filters: int = 32  # of each scale's 2x2 convolution (Table B.1 gives none)
    critic_hidden: int = 200
    action_counts: tuple[int, ...] = (9, 9, 9, 5)  # Table B.2's action sets: pan, tilt, vergence, cyclovergence

    def __post_init__(self):
        def fail(key: str, expected: str) -> None:
            raise ValueError(f"aec_learner.{key}: expected {expected}, got {getattr(self, key)!r}")

        if not 0.0 <= self.gamma < 1.0:
            fail("gamma", "a float in [0, 1)")
        if not 0.0 <= self.epsilon <= 1.0:
            fail("epsilon", "a probability in [0, 1]")
        for key in ("reward_scale", "encoder_lr", "critic_lr"):
            if not getattr(self, key) > 0:
                fail(key, "a float > 0")
        for key in ("batch_size", "buffer_size", "critic_filters", "critic_hidden"):
            value = getattr(self, key)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                fail(key, "an int >= 1")
        if self.batch_size > self.buffer_size:
            fail("batch_size", f"an int <= buffer_size ({self.buffer_size})")
        counts = tuple(self.action_counts)  # a YAML list
        object.__setattr__(self, "action_counts", counts)
        if len(counts) != len(JOINTS) or not all(isinstance(n, int) and n >= 1 for n in counts):
            fail("action_counts", f"{len(JOINTS)} ints >= 1 ({', '.join(JOINTS)})")


class Critic(torch.nn.Module):
    """Q_j of eq. 5.17 (Table B.1): each scale's code map through conv 2x2 stride 1 (ReLU) and max-pool 2x2 stride 2,
    flattened and concatenated over the scales, FC 200 (ReLU), FC to one value per action."""

    def __init__(self, code: AECEncoderConfig, filters: int, hidden: int, actions: int):
        super().__init__()
        self.scales = torch.nn.ModuleList(
            torch.nn.Sequential(
                torch.nn.Conv2d(code.code, filters, 2), torch.nn.ReLU(), torch.nn.MaxPool2d(2), torch.nn.Flatten()
            )
            for _ in range(SCALES)
        )
        pooled = (code.code_side - 1) // 2  # the 2x2 convolution's map, halved by the pooling
        features = SCALES * filters * pooled * pooled
        self.head = torch.nn.Sequential(
            torch.nn.Linear(features, hidden), torch.nn.ReLU(), torch.nn.Linear(hidden, actions)
        )

    def forward(self, codes: torch.Tensor) -> torch.Tensor:
        """codes [B, S, code, H', W'] -> [B, actions]."""
        return self.head(torch.cat([scale(codes[:, i]) for i, scale in enumerate(self.scales)], dim=-1))


def stack_actions(*actions: torch.Tensor) -> torch.Tensor:
    """The joints' action indices as the env's MultiCategorical action [N, 4]."""
    return torch.stack(actions, dim=-1)


class AECLearner(torch.nn.Module):
    """The encoders of both pathways, one critic per joint, the epsilon-greedy policy and one Adam for all."""

    def __init__(self, config: AECLearnerConfig, parvo: AECEncoderConfig, magno: AECEncoderConfig):
        super().__init__()
        self.config = config
        pathways = {"parvo": parvo, "magno": magno}
        self.encoders = torch.nn.ModuleDict(
            {name: TensorDictModule(PathwayEncoder(c), *pathway_keys(name)) for name, c in pathways.items()}
        )
        self.critics = torch.nn.ModuleDict()
        acting = []
        for joint, actions in zip(JOINTS, config.action_counts):
            pathway = JOINT_PATHWAY[joint]
            critic = Critic(pathways[pathway], config.critic_filters, config.critic_hidden, actions)
            self.critics[joint] = TensorDictModule(critic, [(pathway, "code")], [(joint, "action_value")])
            spec = Categorical(actions)
            acting += [
                QValueModule(
                    action_value_key=(joint, "action_value"),
                    out_keys=[(joint, "action"), (joint, "action_value"), (joint, "chosen_action_value")],
                    spec=spec,
                ),
                EGreedyModule(spec, config.epsilon, config.epsilon, action_key=(joint, "action")),
            ]
        stack = TensorDictModule(stack_actions, [(joint, "action") for joint in JOINTS], ["action"])
        self.actor = TensorDictSequential(*self.critics.values(), *acting, stack)  # from the codes to "action"
        self.policy = TensorDictSequential(*self.encoders.values(), self.actor)  # from the images to "action"
        self.optimizer = torch.optim.Adam(
            [
                {"params": self.encoders.parameters(), "lr": config.encoder_lr},
                {"params": self.critics.parameters(), "lr": config.critic_lr},
            ]
        )

    def make_buffer(self, device: torch.device | str = "cpu") -> SeededReplayBuffer:
        """Section 5.4.2: `buffer_size` transitions, batches drawn uniformly at random."""
        return make_uniform(self.config.buffer_size, device)

    def losses(self, batch: TensorDictBase) -> TensorDict:
        """Eq. 5.11-5.12 for each pathway and the TD loss of each joint on a batch of transitions: "previous_images",
        "images", ("next", "images") and "action" [B, 4]."""
        now = TensorDict(previous_images=batch["previous_images"], images=batch["images"], batch_size=batch.batch_size)
        after = TensorDict(previous_images=batch["images"], images=batch["next", "images"], batch_size=batch.batch_size)
        for encoder in self.encoders.values():
            encoder(now)
        with torch.no_grad():  # the next state gives the reward and the bootstrap, never a gradient
            for encoder in self.encoders.values():
                encoder(after)
            for critic in self.critics.values():
                critic(after)
        out = {f"loss_{name}": now[name, "loss"].mean() for name in self.encoders}
        for j, joint in enumerate(JOINTS):
            pathway = JOINT_PATHWAY[joint]
            reward = aec_reward(now[pathway, "loss"].detach(), after[pathway, "loss"], self.config.reward_scale)
            values = self.critics[joint].module(now[pathway, "code"].detach())
            target = q_target(reward, after[joint, "action_value"], self.config.gamma)
            out[f"loss_{joint}"] = td_loss(values, batch["action"][:, j], target)
        return TensorDict(out)

    def update(self, batch: TensorDictBase) -> TensorDict:
        """One Adam step on the sum of all losses (their parameters are disjoint: each network gets its own)."""
        losses = self.losses(batch)
        self.optimizer.zero_grad()
        sum(losses.values()).backward()
        self.optimizer.step()
        return losses.detach()


@register("aec_learner", "dqn", "section 5.4.1: DQN (Huber, gamma 0, epsilon-greedy) per joint on the AEC codes")
def aec_dqn(
    config: AECLearnerConfig, parvo: AECEncoderConfig | None = None, magno: AECEncoderConfig | None = None
) -> AECLearner:
    """`parvo`, `magno`: the encoders' configs (conf/aec_encoder/); Table B.1's where not given."""
    parvo, magno = parvo or TABLE_B1["parvo"], magno or TABLE_B1["magno"]
    if parvo.pathway != "parvo" or magno.pathway != "magno":
        raise ValueError(f"aec_learner: parvo and magno encoders expected, got {parvo.pathway!r}, {magno.pathway!r}")
    return AECLearner(config, parvo, magno)
