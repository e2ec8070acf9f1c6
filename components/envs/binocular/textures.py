"""The screen's textures: natural images that scikit-image ships, and procedural 1/f colour noise.

The thesis draws each episode's texture from the McGill Calibrated Colour Image Database (section 5.4.2), which no
package ships. Here, instead:
- 12 natural images bundled with scikit-image 0.26 (no download): 6 colour photographs (astronaut, chelsea,
  coffee, rocket, the left view of stereo_motorcycle, immunohistochemistry) and 6 grey ones given as grey RGB
  (brick, grass, gravel, camera, moon, coins), each cropped to its central square and resized;
- `procedural` textures of 1/f noise per colour channel (amplitude spectrum 1/f, the average spectrum of natural
  images), drawn from a fixed generator so that the bank is the same in every run, whatever the env's seed.
The bank is uint8 [T, 3, S, S], RGB, row 0 at the top of the screen: both renderers sample the same texels.
"""

from __future__ import annotations

import numpy as np
import torch

NATURAL_COLOUR = ("astronaut", "chelsea", "coffee", "rocket", "stereo_motorcycle", "immunohistochemistry")
NATURAL_GREY = ("brick", "grass", "gravel", "camera", "moon", "coins")
NATURAL = NATURAL_COLOUR + NATURAL_GREY
PROCEDURAL_SEED = 0  # the procedural textures are part of the world, not of a run's randomness


def natural_image(name: str, size: int) -> np.ndarray:
    """uint8 [size, size, 3]: scikit-image's bundled image `name`, central square, resized with anti-aliasing."""
    # scikit-image loads only here: the world's other parts and the config check need it not
    import skimage.data
    import skimage.transform

    image = getattr(skimage.data, name)()
    if name == "stereo_motorcycle":
        image = image[0]  # (left, right, disparity): the left view
    if image.ndim == 2:
        image = np.repeat(image[..., None], 3, axis=2)
    height, width = image.shape[:2]
    side = min(height, width)
    top, left = (height - side) // 2, (width - side) // 2
    square = image[top : top + side, left : left + side, :3]
    resized = skimage.transform.resize(square, (size, size), anti_aliasing=True, preserve_range=True)
    return np.clip(np.rint(resized), 0, 255).astype(np.uint8)


def pink_noise(rng: np.random.Generator, size: int) -> np.ndarray:
    """uint8 [size, size, 3]: per channel, noise with amplitude spectrum 1/f, stretched to [0, 255]."""
    fy, fx = np.meshgrid(np.fft.fftfreq(size), np.fft.fftfreq(size), indexing="ij")
    radius = np.hypot(fx, fy)
    radius[0, 0] = 1.0  # the mean is set below
    channels = []
    for _ in range(3):
        spectrum = (rng.standard_normal((size, size)) + 1j * rng.standard_normal((size, size))) / radius
        spectrum[0, 0] = 0.0
        field = np.real(np.fft.ifft2(spectrum))
        channels.append((field - field.min()) / (field.max() - field.min()))
    return np.rint(np.stack(channels, axis=2) * 255).astype(np.uint8)


def texture_bank(size: int, procedural: int) -> torch.Tensor:
    """uint8 [len(NATURAL) + procedural, 3, size, size]: the natural images, then the procedural textures."""
    rng = np.random.default_rng(PROCEDURAL_SEED)
    images = [natural_image(name, size) for name in NATURAL] + [pink_noise(rng, size) for _ in range(procedural)]
    return torch.from_numpy(np.stack(images)).permute(0, 3, 1, 2).contiguous()
