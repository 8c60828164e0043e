"""Pixel masks of the test bodies' saturated materials, and their bounding boxes."""

from __future__ import annotations

import numpy as np


def colour_mask(img: np.ndarray, channel: int) -> np.ndarray:
    """Pixels where `channel` clearly dominates: the saturated materials, never floor or sky."""
    img = img.astype(np.int16)
    others = [c for c in range(3) if c != channel]
    return (img[..., channel] > img[..., others[0]] + 60) & (
        img[..., channel] > img[..., others[1]] + 60)


def body_mask(img: np.ndarray) -> np.ndarray:
    return colour_mask(img, 0) | colour_mask(img, 1) | colour_mask(img, 2)


def bbox(mask: np.ndarray) -> np.ndarray:
    rows, cols = np.nonzero(mask)
    return np.array([cols.min(), rows.min(), cols.max() + 1, rows.max() + 1])


def at(mask: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Mask values at (column, row) pixel positions."""
    px = np.floor(pixels).astype(int)
    return mask[px[:, 1], px[:, 0]]
