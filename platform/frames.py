"""The pictures of a video, whichever family filmed it: a caption strip under a world's picture, and the worlds'
pictures in a grid (platform/render.py, platform/families/binocular_render.py)."""

from __future__ import annotations

import math

import numpy as np


def _font(size: int):
    # Pillow only when captions are drawn
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _rgb(rgba) -> tuple[int, int, int]:
    return tuple(int(255 * c) for c in rgba[:3])


CAPTION_HEIGHT = 40  # px under each world's picture (a multiple of 8, as H.264 frames need)


def annotate(frame: np.ndarray, lines: list[str], goal: np.ndarray | None = None) -> np.ndarray:
    """The picture with a caption strip under it: up to two text lines, and the goal as coloured squares
    (ON green, OFF red, in button order) at the right of the first line."""
    # Pillow and the world's colours only when captions are drawn
    from PIL import Image, ImageDraw

    from components.envs.arm_buttons.model import OFF_RGBA, ON_RGBA

    height, width, _ = frame.shape
    image = Image.new("RGB", (width, height + CAPTION_HEIGHT))
    image.paste(Image.fromarray(frame), (0, 0))
    draw = ImageDraw.Draw(image)
    font = _font(13)
    for index, line in enumerate(lines[:2]):
        draw.text((4, height + 3 + 18 * index), line, fill=(255, 255, 255), font=font)
    if goal is not None:
        left = width - 8 - 16 * len(goal)
        draw.text((left - 34, height + 3), "goal", fill=(255, 255, 255), font=font)
        for index, on in enumerate(goal):
            x = left + 16 * index
            draw.rectangle((x, height + 4, x + 12, height + 16), fill=_rgb(ON_RGBA if on else OFF_RGBA))
    return np.asarray(image)


def tile(frames: list[np.ndarray], columns: int | None = None) -> np.ndarray:
    """The worlds' frames in a grid, row by row (an empty tile where the grid has more places than worlds)."""
    columns = columns or math.ceil(math.sqrt(len(frames)))
    rows = math.ceil(len(frames) / columns)
    height, width, _ = frames[0].shape
    grid = np.zeros((rows * height, columns * width, 3), dtype=np.uint8)
    for index, frame in enumerate(frames):
        row, column = divmod(index, columns)
        grid[row * height : (row + 1) * height, column * width : (column + 1) * width] = frame
    return grid
