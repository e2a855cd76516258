"""Color features: the RGB histogram of the object's pixels, ``bins`` bins per channel.

The object's pixels are the opaque ones (alpha >= 128) of an image with transparency;
otherwise those differing from the background, the median color of the image's border,
by more than ``threshold`` in some channel. An image with no such pixel is taken whole
(a close-up of the object)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from guided_exploration.common.errors import DataError

FILES = ("image.png", "image.jpg", "image.jpeg")
# 8-bit color modes; a palette image converts to RGBA without loss.
MODES = ("RGB", "RGBA", "P")


def read_image(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """[row, column, RGB] uint8 pixels and the alpha channel (None when opaque)."""
    try:
        with Image.open(path) as image:
            if image.mode not in MODES:
                raise DataError(
                    path,
                    f"image mode {image.mode!r} is not supported: save it as 8-bit RGB or RGBA ({', '.join(MODES)})",
                )
            image.load()
            if image.mode == "P":
                image = image.convert("RGBA")
            pixels = np.asarray(image)
    except (UnidentifiedImageError, OSError, SyntaxError) as exc:
        raise DataError(path, f"not a readable image: {exc}") from None
    if pixels.shape[2] == 4:
        alpha = pixels[:, :, 3]
        return pixels[:, :, :3], (alpha if (alpha < 255).any() else None)
    return pixels, None


def object_mask(rgb: np.ndarray, alpha: np.ndarray | None, threshold: float) -> np.ndarray:
    """Boolean [row, column]: the object's pixels, by the rule in the module docstring."""
    if alpha is not None:
        mask = alpha >= 128
    else:
        border = np.concatenate([rgb[0], rgb[-1], rgb[:, 0], rgb[:, -1]]).astype(np.int16)
        background = np.median(border, axis=0)
        mask = (np.abs(rgb.astype(np.int16) - background) > threshold).any(axis=2)
    return mask if mask.any() else np.ones(rgb.shape[:2], dtype=bool)


def extract(path: Path, bins: int = 8, threshold: float = 30.0) -> np.ndarray:
    """Per channel R, G, B the fraction of object pixels in each of ``bins`` equal ranges
    of 0..255: ``3 * bins`` values, each channel's summing to 1."""
    rgb, alpha = read_image(path)
    pixels = rgb[object_mask(rgb, alpha, threshold)]
    which = (pixels.astype(np.int64) * bins) // 256
    counts = np.stack([np.bincount(which[:, c], minlength=bins) for c in range(3)])
    return (counts / len(pixels)).reshape(-1)
