"""Option 1 of sections 3.3.7-3.3.10 on the two-arm data: architecture A (joint encoding) and C (cross-modality
prediction), then the readout R of both arms' state from the frozen code (eqs. 3.27-3.28).

Networks (section 3.3.10): E_v = 2 convolutions (kernel 4, stride 2) and a dense layer of 100; D_v = a dense
layer of 8192 and 2 transposed convolutions; E_pre, D_post, R = 3-layer MLPs (200, 200, linear); E_p = D_p = id.
C's predictors: M_v (y_p -> frame) is shaped like D_v, M_p (frame -> y_p) like E_v with a last layer of d_p.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from torch import nn

from components.encoders.architectures import Architecture
from components.encoders.realistic import RealisticData, RealisticSpec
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


def train_and_read_out(
    spec: RealisticSpec, architecture: Architecture, seeds: Sequence[int], d_zs: Sequence[int], schedule: Schedule
) -> dict[tuple[int, int], dict]:
    """For every (seed, d_z): the readout error of each target group (r_pos_l, ..., r_ee_r), the frame error
    of the left and right halves and its map (Figs. 3.6, 3.8, 3.10); architectures A and C only."""
    if architecture.reconstructs != "input":
        raise ValueError("encoders_arch.name: the two-arm data has no sources x, so architecture B does not apply")
    data: RealisticData = spec.load()
    frames, proprio, targets = data.split("train")
    test_frames, test_proprio, test_targets = data.split("test")
    d_p = proprio.shape[1]
    results = {}
    for seed in seeds:
        torch.manual_seed(seed)
        generator = torch.Generator().manual_seed(seed)
        if architecture.cross_modal:
            m_v, m_p = deconv_decoder(d_p), conv_encoder(d_p)  # eqs. 3.29-3.32
            fit(
                [m_v, m_p],
                lambda r: summed_mse(m_v(proprio[r]), frames[r]) + summed_mse(m_p(frames[r]), proprio[r]),
                len(frames),
                schedule,
                generator,
            )
            inputs = (_apply(m_v, proprio), _apply(m_p, frames))
            test_inputs = (_apply(m_v, test_proprio), _apply(m_p, test_frames))
        else:
            inputs, test_inputs = (frames, proprio), (test_frames, test_proprio)
        for d_z in d_zs:
            e_v, e_pre, d_post, d_v = (
                conv_encoder(CODE_V),
                mlp(CODE_V + d_p, d_z),
                mlp(d_z, CODE_V + d_p),
                deconv_decoder(CODE_V),
            )

            def encode(v, p):
                return e_pre(torch.cat([e_v(v), p], dim=1))  # eqs. 3.21-3.22, E_p = id

            def decode(z):
                post = d_post(z)  # eqs. 3.23-3.25, D_p = id
                return d_v(post[:, :CODE_V]), post[:, CODE_V:]

            def ae_loss(rows):
                v, p = inputs[0][rows], inputs[1][rows]
                v_hat, p_hat = decode(encode(v, p))
                return 0.5 * summed_mse(p_hat, p) + 0.5 * summed_mse(v_hat, v)  # eq. 3.26

            fit([e_v, e_pre, d_post, d_v], ae_loss, len(frames), schedule, generator)
            codes, test_codes = _apply(encode, *inputs), _apply(encode, *test_inputs)
            readout = mlp(d_z, targets.shape[1])
            fit(
                [readout], lambda r: summed_mse(readout(codes[r]), targets[r]), len(frames), schedule, generator
            )  # eq. 3.28
            predicted = _apply(readout, test_codes)
            frame_error = _apply(lambda z: decode(z)[0], test_codes)
            pixel_error = ((frame_error - test_frames) ** 2).mean(dim=1)  # (N, 32, 64), against the real frame
            error_map = pixel_error.mean(dim=0)
            result = {
                f"r_{name}": float(((predicted[:, sl] - test_targets[:, sl]) ** 2).mean())
                for name, sl in RealisticData.SLICES.items()
            }
            result |= {
                "frame_left": float(error_map[:, :32].mean()),
                "frame_right": float(error_map[:, 32:].mean()),
                "error_map": error_map.tolist(),
            }
            results[(seed, d_z)] = result
    return results
