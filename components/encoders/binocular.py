"""Chapter 5's sensory encoding (sections 5.3.2-5.3.3, 5.4.1, Table B.1): two visual pathways, each encoded at
the fine and the coarse scale by a patch autoencoder whose reconstruction error measures how redundant the input is.

- parvocellular: one binocular pair (I_L, I_R), stacked on the colour channels (6 channels);
- magnocellular: two consecutive pairs (I_L,t-1, I_R,t-1, I_L,t, I_R,t), stacked the same way (12 channels).

Each scale's autoencoder is the 3-layer fully-connected network of section 5.3.3 applied to every 8x8 patch: an
8x8 stride-4 convolution (96 or 192 filters), a 1x1 convolution to the code s_i (24 or 48 channels), and a 1x1
decoder to 8*8*C values, one per pixel and channel of the patch (384 or 768). The thesis gives neither the
activations nor the target of an overlapping patch; here the hidden layer is ReLU, the code and the reconstruction
are linear, and each patch is reconstructed on its own (the loss compares it to the patch it encodes).

Chapter 3's encoders (components/encoders/grouped.py, training.py) are MLPs on vectors trained in groups of
hundreds; nothing of them fits a convolutional per-patch autoencoder trained online beside a critic, so this module
shares no code with them.
"""

from __future__ import annotations

import dataclasses

import torch
from tensordict.nn import TensorDictModule

from components.registry import register

PATHWAYS = ("parvo", "magno")
FRAMES = {"parvo": 2, "magno": 4}  # images stacked on the channels: one binocular pair, or two consecutive ones
COLOURS = 3
SCALES = 2  # fine, coarse (the env's "images" axis 2)


def parvocellular_input(images: torch.Tensor) -> torch.Tensor:
    """(I_L, I_R) on the channels (section 5.3.3): images [N, 2 eyes, S scales, 3, H, W] -> [N, S, 6, H, W]."""
    n, eyes, scales, colours, h, w = images.shape
    return images.transpose(1, 2).reshape(n, scales, eyes * colours, h, w)


def magnocellular_input(previous: torch.Tensor, images: torch.Tensor) -> torch.Tensor:
    """(I_L,t-1, I_R,t-1, I_L,t, I_R,t) on the channels (section 5.3.3): two [N, 2, S, 3, H, W] -> [N, S, 12, H, W]."""
    return parvocellular_input(torch.cat((previous, images), dim=1))


def patches(v: torch.Tensor, size: int, stride: int) -> torch.Tensor:
    """The patches an 8x8 stride-4 convolution sees, laid out as the decoder's output: [B, C, H, W] ->
    [B, C*size*size, H', W'] (channel-major, then the patch's rows and columns, as `torch.nn.functional.unfold`)."""
    b, _, h, w = v.shape
    rows, cols = (h - size) // stride + 1, (w - size) // stride + 1
    return torch.nn.functional.unfold(v, size, stride=stride).reshape(b, -1, rows, cols)


def scale_loss(v: torch.Tensor, reconstruction: torch.Tensor) -> torch.Tensor:
    """Eqs. 5.7 and 5.11: l_i = 1/(3 N_pixels) sum (v_i - ṽ_i)^2, the mean squared error over every pixel and colour
    of the scale's input, one value per sample. v, reconstruction: [B, ...] -> [B]."""
    return (v - reconstruction).pow(2).flatten(1).mean(dim=1)


def total_loss(scale_losses: torch.Tensor) -> torch.Tensor:
    """Eqs. 5.8 and 5.12: l = 1/|S| sum_i l_i, the mean over the scales. scale_losses: [..., |S|] -> [...]."""
    return scale_losses.mean(dim=-1)


@dataclasses.dataclass(frozen=True)
class AECEncoderConfig:
    """One pathway's encoders (Table B.1). The defaults are the parvocellular pathway's; conf/aec_encoder/ holds
    both."""

    pathway: str = "parvo"
    hidden: int = 96  # filters of the 8x8 layer
    code: int = 24  # channels of the code s_i
    patch_size: int = 8
    stride: int = 4
    resolution: int = 32  # px per side of each scale's image

    def __post_init__(self):
        if self.pathway not in PATHWAYS:
            raise ValueError(f"aec_encoder.pathway: must be one of {', '.join(PATHWAYS)}, got {self.pathway!r}")
        for key in ("hidden", "code", "patch_size", "stride", "resolution"):
            value = getattr(self, key)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"aec_encoder.{key}: expected an int >= 1, got {value!r}")
        if self.patch_size > self.resolution:
            raise ValueError(
                f"aec_encoder.patch_size: must be <= resolution ({self.resolution}), got {self.patch_size}"
            )

    @property
    def channels(self) -> int:
        return FRAMES[self.pathway] * COLOURS

    @property
    def code_side(self) -> int:
        """Patches per side: the code map is [code, code_side, code_side] (7 for 32 px, 8x8 stride 4)."""
        return (self.resolution - self.patch_size) // self.stride + 1


TABLE_B1 = {  # each pathway's encoders, as conf/aec_encoder/ holds them
    "parvo": AECEncoderConfig("parvo", hidden=96, code=24),
    "magno": AECEncoderConfig("magno", hidden=192, code=48),
}


class PatchAutoencoder(torch.nn.Module):
    """E_i, D_i of eqs. 5.9-5.10 for one scale (Table B.1): conv 8x8 stride 4 (ReLU), conv 1x1 to the code; decoder
    conv 1x1 to 8*8*C, each patch's pixels."""

    def __init__(self, config: AECEncoderConfig):
        super().__init__()
        self.config = config
        size, channels = config.patch_size, config.channels
        self.encoder = torch.nn.Sequential(
            torch.nn.Conv2d(channels, config.hidden, size, stride=config.stride),
            torch.nn.ReLU(),
            torch.nn.Conv2d(config.hidden, config.code, 1),
        )
        self.decoder = torch.nn.Conv2d(config.code, channels * size * size, 1)

    def forward(self, v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """v [B, C, H, W] -> the code s_i [B, code, H', W'] and l_i [B] (eq. 5.11)."""
        code = self.encoder(v)
        target = patches(v, self.config.patch_size, self.config.stride)
        return code, scale_loss(target, self.decoder(code))


class PathwayEncoder(torch.nn.Module):
    """E of eq. 5.14 for one pathway: one PatchAutoencoder per scale. Takes the env's "images" (and, for the
    magnocellular pathway, the previous step's), returns the codes s (eq. 5.13) stacked over the scales
    [N, S, code, H', W'], the scales' losses l_i [N, S] and l [N] (eq. 5.12)."""

    def __init__(self, config: AECEncoderConfig):
        super().__init__()
        self.config = config
        self.scales = torch.nn.ModuleList(PatchAutoencoder(config) for _ in range(SCALES))

    def forward(self, *images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        v = magnocellular_input(*images) if self.config.pathway == "magno" else parvocellular_input(*images)
        codes, losses = zip(*(autoencoder(v[:, i]) for i, autoencoder in enumerate(self.scales)))
        scale_losses = torch.stack(losses, dim=-1)
        return torch.stack(codes, dim=1), scale_losses, total_loss(scale_losses)


def pathway_keys(pathway: str) -> tuple[list[str], list[tuple[str, str]]]:
    """A pathway module's in_keys (the env's images; the magnocellular one also the previous step's) and out_keys."""
    in_keys = ["previous_images", "images"] if pathway == "magno" else ["images"]
    return in_keys, [(pathway, "code"), (pathway, "scale_losses"), (pathway, "loss")]


@register(
    "aec_encoder", "patch", "Table B.1: one pathway's patch autoencoders (fine and coarse scale), keyed in and out"
)
def patch_autoencoders(config: AECEncoderConfig) -> TensorDictModule:
    """conf/aec_encoder/parvo.yaml and magno.yaml: the two pathways of section 5.3.3."""
    in_keys, out_keys = pathway_keys(config.pathway)
    return TensorDictModule(PathwayEncoder(config), in_keys=in_keys, out_keys=out_keys)
