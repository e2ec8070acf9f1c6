"""The three architectures of Fig. 3.1, as what differs between them: the autoencoder's input and its target.

- A (section 3.3.2): E, D autoencode y = y_0 ⊕ ... ⊕ y_{n-1}; loss eq. 3.7.
- B (control): the same encoder, D reconstructs x = x_0 ⊕ ... ⊕ x_{n-1}; loss eq. 3.9.
- C (section 3.3.4): predictors M_i: y_i -> ỹ_{\\i} trained first (eq. 3.19), then E, D autoencode ⊕_i ỹ_{\\i}.

On the two-arm data the visual pathway is one of the two options of section 3.3.7 (`VisionPathway`).
"""

from __future__ import annotations

import dataclasses

from components.registry import register


@dataclasses.dataclass(frozen=True)
class Architecture:
    name: str
    reconstructs: str  # "input": the autoencoder's own input (A, C); "sources": x (B)
    cross_modal: bool  # the input is the cross-modality predictions ⊕_i ỹ_{\i} (C)


@register("encoder_arch", "A", "Fig. 3.1A: jointly autoencode the views y (eq. 3.7)")
def joint_encoding() -> Architecture:
    return Architecture("A", reconstructs="input", cross_modal=False)


@register("encoder_arch", "B", "Fig. 3.1B: encode the views y, decode the sources x (eq. 3.9)")
def source_decoding() -> Architecture:
    return Architecture("B", reconstructs="sources", cross_modal=False)


@register("encoder_arch", "C", "Fig. 3.1C: cross-modality predictors M_i (eq. 3.19), then autoencode their predictions")
def cross_modality() -> Architecture:
    return Architecture("C", reconstructs="input", cross_modal=True)


@dataclasses.dataclass(frozen=True)
class VisionPathway:
    """How the frames enter the joint autoencoder (sections 3.3.7, 3.3.10)."""

    name: str
    pretrained: bool  # option 2: y_v is a pretrained conv autoencoder's code and E_v = D_v = id


@register("encoder_vision", "conv", "option 1 (section 3.3.7): conv E_v, deconv D_v trained with the joint autoencoder")
def conv_vision() -> VisionPathway:
    return VisionPathway("conv", pretrained=False)


@register("encoder_vision", "pretrained", "option 2 (section 3.3.10): y_v is a pretrained conv autoencoder's code")
def pretrained_vision() -> VisionPathway:
    return VisionPathway("pretrained", pretrained=True)
