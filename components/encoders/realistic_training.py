"""Options 1 and 2 of sections 3.3.7-3.3.10 on the two-arm data: architecture A (joint encoding) and C
(cross-modality prediction), then the readout R of both arms' state from the frozen code (eqs. 3.27-3.28).

Networks (section 3.3.10), option 1: E_v = 2 convolutions (kernel 4, stride 2) and a dense layer of 100; D_v = a
dense layer of 8192 and 2 transposed convolutions; E_pre, D_post, R = 3-layer MLPs (200, 200, linear); E_p = D_p
= id. C's predictors: M_v (y_p -> frame) is shaped like D_v, M_p (frame -> y_p) like E_v with a last layer of d_p.

Option 2: a convolutional autoencoder (E_v's and D_v's layers) is first trained on the training frames alone and
frozen; its code of 100 is y_v, and E_v = D_v = id, so the joint autoencoder and C's predictors M_v, M_p are the
3-layer MLPs of the synthetic data. A decoded y_v is turned back into a frame by the frozen decoder, so the
frame errors of both options are measured against the same real frames.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from torch import nn

from components.encoders.architectures import Architecture, VisionPathway
from components.encoders.realistic import WIDTH, RealisticData, RealisticSpec
from components.encoders.training import Schedule

CODE_V = 100  # E_v's output, D_post's visual part (section 3.3.10)


def mlp(d_in: int, d_out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(d_in, 200), nn.ReLU(), nn.Linear(200, 200), nn.ReLU(), nn.Linear(200, d_out))


def conv_encoder(d_out: int) -> nn.Sequential:
    """32 x 64 x 3 -> 16 x 32 x 32 -> 8 x 16 x 64 = 8192 -> d_out."""
    return nn.Sequential(
        nn.Conv2d(3, 32, 4, 2, 1),
        nn.ReLU(),
        nn.Conv2d(32, 64, 4, 2, 1),
        nn.ReLU(),
        nn.Flatten(),
        nn.Linear(8192, d_out),
    )


def deconv_decoder(d_in: int) -> nn.Sequential:
    """d_in -> 8192 = 8 x 16 x 64 -> 16 x 32 x 32 -> 32 x 64 x 3 (linear output)."""
    return nn.Sequential(
        nn.Linear(d_in, 8192),
        nn.ReLU(),
        nn.Unflatten(1, (64, 8, 16)),
        nn.ConvTranspose2d(64, 32, 4, 2, 1),
        nn.ReLU(),
        nn.ConvTranspose2d(32, 3, 4, 2, 1),
    )


def summed_mse(prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Averaged over the components, summed over the batch (eqs. 3.26, 3.28, 3.31, 3.32)."""
    return ((prediction - target) ** 2).flatten(1).mean(dim=1).sum()


def fit(
    modules: Sequence[nn.Module],
    loss_of: Callable[[torch.Tensor], torch.Tensor],
    size: int,
    schedule: Schedule,
    generator: torch.Generator,
) -> None:
    params = [p for m in modules for p in m.parameters()]
    optimiser = torch.optim.Adam(params, lr=schedule.lr)
    for _ in range(schedule.batches):
        rows = torch.randint(size, (schedule.batch_size,), generator=generator)
        loss = loss_of(rows)
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()


def _apply(fn, *tensors: torch.Tensor, chunk: int = 512) -> torch.Tensor:
    with torch.no_grad():
        return torch.cat([fn(*(t[i : i + chunk] for t in tensors)) for i in range(0, tensors[0].shape[0], chunk)])


class VisionAutoencoder(nn.Module):
    """Option 2's convolutional autoencoder (section 3.3.10): 2 convolutions and a dense layer of 100, then a
    dense layer of 8192 and 2 transposed convolutions."""

    def __init__(self):
        super().__init__()
        self.encoder, self.decoder = conv_encoder(CODE_V), deconv_decoder(CODE_V)

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        return self.decoder(self.encoder(frames))


def pretrain_vision(frames: torch.Tensor, schedule: Schedule, generator: torch.Generator) -> VisionAutoencoder:
    """Option 2's first step: the autoencoder learns the training frames alone (loss as eq. 3.26's visual
    term), then is frozen: the joint encoding never changes it."""
    autoencoder = VisionAutoencoder()
    fit([autoencoder], lambda r: summed_mse(autoencoder(frames[r]), frames[r]), len(frames), schedule, generator)
    return autoencoder.requires_grad_(False).eval()


class JointAutoencoder(nn.Module):
    """Eqs. 3.21-3.25 with E_p = D_p = id: z = E_pre(E_v(y_v) ⊕ y_p), D_post(z) split into D_v's 100 and y_p's d_p.
    Option 1: E_v, D_v are the conv and deconv networks; option 2: y_v is already a code of 100, E_v = D_v = id."""

    def __init__(self, vision: VisionPathway, d_z: int, d_p: int):
        super().__init__()
        self.e_v = nn.Identity() if vision.pretrained else conv_encoder(CODE_V)
        self.e_pre, self.d_post = mlp(CODE_V + d_p, d_z), mlp(d_z, CODE_V + d_p)
        self.d_v = nn.Identity() if vision.pretrained else deconv_decoder(CODE_V)

    def encode(self, v: torch.Tensor, p: torch.Tensor) -> torch.Tensor:
        return self.e_pre(torch.cat([self.e_v(v), p], dim=1))

    def decode(self, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        post = self.d_post(z)
        return self.d_v(post[:, :CODE_V]), post[:, CODE_V:]


def cross_modality_predictors(vision: VisionPathway, d_p: int) -> tuple[nn.Module, nn.Module]:
    """M_v: y_p -> y_v and M_p: y_v -> y_p (eqs. 3.29-3.30): deconv and conv networks on frames (option 1),
    MLPs on the pretrained code (option 2)."""
    if vision.pretrained:
        return mlp(d_p, CODE_V), mlp(CODE_V, d_p)
    return deconv_decoder(d_p), conv_encoder(d_p)


def half_frame_errors(frames_hat: torch.Tensor, frames: torch.Tensor, frame_scale: float = 1.0) -> dict:
    """Figs. 3.8-3.11: the squared pixel error averaged over channels and test frames (a 32 x 64 map), and its
    mean over the left and the right half, in [-1, 1] pixel units (z-scored frames' errors times frame_scale**2)."""
    error_map = ((frames_hat - frames) ** 2).mean(dim=1).mean(dim=0) * frame_scale**2
    return {
        "frame_left": float(error_map[:, : WIDTH // 2].mean()),
        "frame_right": float(error_map[:, WIDTH // 2 :].mean()),
        "error_map": error_map.tolist(),
    }


def train_and_read_out(
    spec: RealisticSpec, architecture: Architecture, seeds: Sequence[int], d_zs: Sequence[int], schedule: Schedule
) -> dict[tuple[int, int], dict]:
    """For every (seed, d_z): the readout error of each target group (r_pos_l, ..., r_ee_r), the frame error
    of the left and right halves and its map (Figs. 3.6-3.11); architectures A and C only. Option 2 adds the
    pretrained autoencoder's own frame errors (`pretrained_frame_left`, `pretrained_frame_right`): the floor
    that its code allows."""
    if architecture.reconstructs != "input":
        raise ValueError("encoders_arch.name: the two-arm data has no sources x, so architecture B does not apply")
    data: RealisticData = spec.load()
    frames, proprio, targets = data.split("train")
    test_frames, test_proprio, test_targets = data.split("test")
    d_p, vision = proprio.shape[1], spec.vision
    results = {}
    for seed in seeds:
        torch.manual_seed(seed)
        generator = torch.Generator().manual_seed(seed)
        floor = {}
        if vision.pretrained:
            autoencoder = pretrain_vision(frames, schedule, generator)
            y_v, test_y_v = _apply(autoencoder.encoder, frames), _apply(autoencoder.encoder, test_frames)
            to_frames = autoencoder.decoder
            pretrained = half_frame_errors(_apply(autoencoder, test_frames), test_frames, data.frame_scale)
            floor = {f"pretrained_{k}": pretrained[k] for k in ("frame_left", "frame_right")}
        else:
            y_v, test_y_v, to_frames = frames, test_frames, nn.Identity()
        if architecture.cross_modal:
            m_v, m_p = cross_modality_predictors(vision, d_p)
            fit(
                [m_v, m_p],
                lambda r: summed_mse(m_v(proprio[r]), y_v[r]) + summed_mse(m_p(y_v[r]), proprio[r]),
                len(frames),
                schedule,
                generator,
            )  # eqs. 3.31-3.32
            inputs = (_apply(m_v, proprio), _apply(m_p, y_v))
            test_inputs = (_apply(m_v, test_proprio), _apply(m_p, test_y_v))
        else:
            inputs, test_inputs = (y_v, proprio), (test_y_v, test_proprio)
        for d_z in d_zs:
            joint = JointAutoencoder(vision, d_z, d_p)

            def ae_loss(rows):
                v, p = inputs[0][rows], inputs[1][rows]
                v_hat, p_hat = joint.decode(joint.encode(v, p))
                return 0.5 * summed_mse(p_hat, p) + 0.5 * summed_mse(v_hat, v)  # eq. 3.26

            fit([joint], ae_loss, len(frames), schedule, generator)
            codes, test_codes = _apply(joint.encode, *inputs), _apply(joint.encode, *test_inputs)
            readout = mlp(d_z, targets.shape[1])
            fit(
                [readout], lambda r: summed_mse(readout(codes[r]), targets[r]), len(frames), schedule, generator
            )  # eq. 3.28
            predicted = _apply(readout, test_codes)
            frames_hat = _apply(lambda z: to_frames(joint.decode(z)[0]), test_codes)  # against the real frames
            result = {
                f"r_{name}": float(((predicted[:, sl] - test_targets[:, sl]) ** 2).mean())
                for name, sl in RealisticData.SLICES.items()
            }
            results[(seed, d_z)] = result | half_frame_errors(frames_hat, test_frames, data.frame_scale) | floor
    return results
