"""Chapter 5's encoders and learner (components/encoders/binocular.py, components/agents/aec.py): the pathways'
inputs, Table B.1's shapes and parameter counts, eqs. 5.7/5.8 (5.11/5.12) and 5.15 on hand-computed values, the DQN
target and loss, epsilon-greedy's rate, and one-line errors for bad config values."""

from platform.build import build
from platform.config import ConfigError

import pytest
import torch
import yaml
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torchrl.envs.utils import ExplorationType, set_exploration_type

from components import registry
from components.agents.aec import (
    JOINTS,
    AECLearner,
    AECLearnerConfig,
    aec_dqn,
    aec_reward,
    q_target,
    td_loss,
)
from components.encoders.binocular import (
    TABLE_B1,
    AECEncoderConfig,
    magnocellular_input,
    parvocellular_input,
    patch_autoencoders,
    patches,
    scale_loss,
    total_loss,
)
from conftest import ROOT

CONF = ROOT / "conf"


def encoder_config(pathway: str) -> AECEncoderConfig:
    values = yaml.safe_load((CONF / "aec_encoder" / f"{pathway}.yaml").read_text())
    del values["name"]
    return AECEncoderConfig(**values)


def learner_config(**changes) -> AECLearnerConfig:
    values = yaml.safe_load((CONF / "aec_learner" / "dqn.yaml").read_text())
    del values["name"]
    return AECLearnerConfig(**{**values, **changes})


def eye_images(n: int, value=None) -> torch.Tensor:
    """[n, 2 eyes, 2 scales, 3, 32, 32]: each (eye, scale, colour) plane holds its own number, or `value`."""
    if value is not None:
        return torch.full((n, 2, 2, 3, 32, 32), float(value))
    planes = torch.arange(12, dtype=torch.float32).reshape(1, 2, 2, 3, 1, 1)
    return planes.expand(n, 2, 2, 3, 32, 32).clone()


def test_pathways_stack_the_eyes_and_frames_on_the_channels():
    images = eye_images(1)  # plane value: 6 * eye + 3 * scale + colour
    parvo = parvocellular_input(images)
    assert parvo.shape == (1, 2, 6, 32, 32)
    assert parvo[0, :, :, 0, 0].tolist() == [[0, 1, 2, 6, 7, 8], [3, 4, 5, 9, 10, 11]]  # (I_L, I_R) per scale
    magno = magnocellular_input(images + 100, images)  # previous frame: plane value + 100
    assert magno.shape == (1, 2, 12, 32, 32)
    assert magno[0, 0, :, 0, 0].tolist() == [100, 101, 102, 106, 107, 108, 0, 1, 2, 6, 7, 8]  # L,t-1 R,t-1 L,t R,t


@pytest.mark.parametrize(
    "pathway, layers, total",
    [
        # conv 8x8 stride 4 (6 or 12 input channels), conv 1x1, decoder conv 1x1 to 8*8*channels (Table B.1)
        ("parvo", [(96, 6, 8, 8), (96,), (24, 96, 1, 1), (24,), (384, 24, 1, 1), (384,)], 36960 + 2328 + 9600),
        ("magno", [(192, 12, 8, 8), (192,), (48, 192, 1, 1), (48,), (768, 48, 1, 1), (768,)], 147648 + 9264 + 37632),
    ],
)
def test_encoders_follow_table_b1(pathway, layers, total):
    config = encoder_config(pathway)
    assert config == TABLE_B1[pathway]  # the YAML is the learner's default
    module = patch_autoencoders(config)
    for scale in module.module.scales:
        assert [tuple(p.shape) for p in scale.parameters()] == layers
        assert sum(p.numel() for p in scale.parameters()) == total
    td = TensorDict(images=eye_images(3), previous_images=eye_images(3), batch_size=[3])
    module(td)
    code = config.code
    assert td[pathway, "code"].shape == (3, 2, code, 7, 7)  # 8x8 stride 4 on 32 px: 7 x 7 patches, both scales
    assert td[pathway, "scale_losses"].shape == (3, 2) and td[pathway, "loss"].shape == (3,)


def test_patches_are_laid_out_as_the_decoder_reconstructs_them():
    v = torch.arange(16.0).reshape(1, 1, 4, 4)
    got = patches(v, size=2, stride=2)  # [1, 1*2*2, 2, 2]: channel c, patch row i, col j at c*4 + 2*i + j
    assert got.shape == (1, 4, 2, 2)
    assert got[0, :, 0, 0].tolist() == [0, 1, 4, 5]
    assert got[0, :, 1, 1].tolist() == [10, 11, 14, 15]


def test_scale_and_total_losses_of_eqs_5_7_and_5_8():
    v = torch.tensor([[[1.0, 2.0], [3.0, 4.0]], [[0.0, 0.0], [0.0, 2.0]]])  # two samples
    reconstruction = torch.tensor([[[1.0, 1.0], [1.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]]])
    assert scale_loss(v, reconstruction).tolist() == [(0 + 1 + 4 + 9) / 4, 4 / 4]  # mean over pixels and colours
    assert total_loss(torch.tensor([[1.0, 3.0], [0.5, 0.25]])).tolist() == [2.0, 0.375]  # mean over |S| = 2 scales


def zero_decoders(module) -> None:
    """Reconstruct every patch as 0: l_i is then the mean square of the scale's input."""
    for scale in module.scales:
        torch.nn.init.zeros_(scale.decoder.weight)
        torch.nn.init.zeros_(scale.decoder.bias)


def test_an_encoder_reports_eqs_5_11_and_5_12_per_sample():
    module = patch_autoencoders(encoder_config("parvo"))
    zero_decoders(module.module)
    images = torch.full((2, 2, 2, 3, 32, 32), 0.5)
    images[:, :, 1] = 1.0  # coarse scale
    images[1] = 0.0
    td = module(TensorDict(images=images, batch_size=[2]))
    assert td["parvo", "scale_losses"].tolist() == [[0.25, 1.0], [0.0, 0.0]]
    assert td["parvo", "loss"].tolist() == [0.625, 0.0]


def test_reward_of_eq_5_15():
    reward = aec_reward(torch.tensor([0.3, 0.1]), torch.tensor([0.2, 0.15]), scale=600.0)
    torch.testing.assert_close(reward, torch.tensor([60.0, -30.0]))


def test_dqn_target_and_huber_loss():
    reward = torch.tensor([2.5, 3.0])
    next_values = torch.tensor([[1.0, 7.0], [-2.0, -1.0]])
    assert q_target(reward, next_values, gamma=0.0).tolist() == [2.5, 3.0]  # gamma = 0: the reward
    assert q_target(reward, next_values, gamma=0.5).tolist() == [6.0, 2.5]
    values = torch.tensor([[1.0, 2.0], [0.0, 5.0]])
    # chosen 2.0 and 0.0; errors 0.5 (quadratic: 0.5 * 0.5^2) and 3 (linear: 3 - 0.5), averaged
    assert td_loss(values, torch.tensor([1, 0]), reward).item() == pytest.approx((0.125 + 2.5) / 2)


def rigged_learner(**changes):
    """Decoders that reconstruct 0 and critics whose value of action a is a, whatever the code."""
    learner = aec_dqn(learner_config(**changes))
    for encoder in learner.encoders.values():
        zero_decoders(encoder.module)
    for critic in learner.critics.values():
        last = critic.module.head[-1]
        torch.nn.init.zeros_(last.weight)
        with torch.no_grad():
            last.bias.copy_(torch.arange(last.out_features, dtype=torch.float32))
    return learner


@pytest.mark.parametrize("gamma, bootstrap", [(0.0, 0.0), (0.5, 0.5)])
def test_learner_losses_on_a_hand_computed_batch(gamma, bootstrap):
    """Constant images 0.5 at t-1 and t, 1.0 at t+1. Parvo: l_t = 0.25, l_t+1 = 1.0, r = 600 (0.25 - 1) = -450.
    Magno: l_t = 0.25, l_t+1 = mean(0.5^2, 1^2) = 0.625, r = 600 (0.25 - 0.625) = -225. Q_j(s, a) = a; the target
    adds gamma max_a Q_j(s_t+1, a) = gamma (n_j - 1)."""
    learner = rigged_learner(gamma=gamma)
    action = torch.tensor([[2, 0, 1, 4]])
    batch = TensorDict(
        previous_images=eye_images(1, 0.5),
        images=eye_images(1, 0.5),
        next=TensorDict(images=eye_images(1, 1.0), batch_size=[1]),
        action=action,
        batch_size=[1],
    )
    losses = learner.losses(batch)

    def huber(error):
        return 0.5 * error**2 if abs(error) < 1 else abs(error) - 0.5

    rewards = {"pan": -225.0, "tilt": -225.0, "vergence": -450.0, "cyclovergence": -450.0}
    for j, (joint, n) in enumerate(zip(JOINTS, (9, 9, 9, 5))):
        target = rewards[joint] + bootstrap * (n - 1)
        assert losses[f"loss_{joint}"].item() == pytest.approx(huber(action[0, j].item() - target)), joint
    assert losses["loss_parvo"].item() == pytest.approx(0.25) and losses["loss_magno"].item() == pytest.approx(0.25)
    learner.update(batch)  # the step runs on the summed losses and changes the networks
    assert not torch.equal(learner.critics["pan"].module.head[-1].bias, torch.arange(9, dtype=torch.float32))


def test_epsilon_greedy_explores_at_epsilon_and_is_greedy_otherwise():
    """Greedy is each joint's last action; a random one is uniform, so it differs from greedy with probability
    epsilon (1 - 1/n_j)."""
    torch.manual_seed(0)
    learner = rigged_learner()
    n = 5000
    codes = {(name, "code"): torch.zeros(n, 2, encoder_config(name).code, 7, 7) for name in ("parvo", "magno")}
    td = TensorDict(codes, batch_size=[n])
    counts = torch.tensor([9, 9, 9, 5])
    with torch.no_grad():
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            assert torch.equal(learner.actor(td.clone())["action"], (counts - 1).expand(n, 4))
        with set_exploration_type(ExplorationType.RANDOM):
            action = learner.actor(td.clone())["action"]
    assert action.shape == (n, 4)
    expected = 0.05 * (1 - 1 / counts.float()).mean().item()  # 0.043; its std over 4 n draws is 0.0014
    assert (action != counts - 1).float().mean().item() == pytest.approx(expected, abs=0.006)
    assert set(action[:, 0].tolist()) == set(range(9))  # the random actions reach every action


def test_the_yaml_choices_build_through_the_registry_and_match_the_env():
    from components.envs.binocular.env import ACTION_COUNTS

    assert learner_config().action_counts == ACTION_COUNTS

    def built(kind: str, choice: str):
        return build(kind, kind, yaml.safe_load((CONF / kind / f"{choice}.yaml").read_text()))

    assert registry.get("aec_encoder", "patch").torchrl_base is TensorDictModule
    assert built("aec_encoder", "parvo").in_keys == ["images"]
    assert built("aec_encoder", "magno").in_keys == ["previous_images", "images"]
    learner = built("aec_learner", "dqn")
    assert isinstance(learner, AECLearner) and learner.config == AECLearnerConfig()  # the YAML is Table B.2


@pytest.mark.parametrize(
    "kind, choice, key, value, message",
    [
        ("aec_encoder", "parvo", "pathway", "konio", "aec_encoder.pathway: must be one of parvo, magno, got 'konio'"),
        ("aec_encoder", "magno", "hidden", 0, "aec_encoder.hidden: expected an int >= 1, got 0"),
        ("aec_encoder", "parvo", "patch_size", 64, "aec_encoder.patch_size: must be <= resolution (32), got 64"),
        ("aec_learner", "dqn", "epsilon", 1.5, "aec_learner.epsilon: expected a probability in [0, 1], got 1.5"),
        ("aec_learner", "dqn", "gamma", 1.0, "aec_learner.gamma: expected a float in [0, 1), got 1.0"),
        (
            "aec_learner",
            "dqn",
            "batch_size",
            2000,
            "aec_learner.batch_size: expected an int <= buffer_size (1000), got 2000",
        ),
        (
            "aec_learner",
            "dqn",
            "action_counts",
            [9, 9],
            "aec_learner.action_counts: expected 4 ints >= 1 (pan, tilt, vergence, cyclovergence), got (9, 9)",
        ),
    ],
)
def test_bad_config_values_give_one_line_errors(kind, choice, key, value, message):
    cfg = {**yaml.safe_load((CONF / kind / f"{choice}.yaml").read_text()), key: value}
    with pytest.raises(ConfigError) as error:
        build(kind, kind, cfg)
    assert str(error.value) == message
