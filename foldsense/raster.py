"""Small raster operations shared by the pipeline's stages (no stage's own logic)."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["fill_holes", "grown_box", "pixel_index"]


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """``mask`` with every enclosed hole filled (background not 4-connected to the border).

    The same as ``scipy.ndimage.binary_fill_holes`` by one OpenCV flood fill: 0.3 ms against
    10.7 ms on a 640×480 garment mask.
    """
    padded = np.pad(~np.asarray(mask, bool), 1, constant_values=True).astype(np.uint8)
    cv2.floodFill(padded, None, (0, 0), 2)
    return padded[1:-1, 1:-1] != 2


def grown_box(mask: np.ndarray, pad: int) -> tuple[slice, slice]:
    """The bounding box of a non-empty ``mask``'s pixels grown by ``pad`` on every side, cut to
    the image: (row slice, column slice)."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    h, w = mask.shape
    return (slice(max(rows[0] - pad, 0), min(rows[-1] + pad + 1, h)),
            slice(max(cols[0] - pad, 0), min(cols[-1] + pad + 1, w)))


def pixel_index(points: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of the pixels nearest to (x, y) ``points`` (any leading shape),
    clamped to an image of ``shape`` (H, W)."""
    points = np.asarray(points, float)
    cols = np.clip(np.round(points[..., 0]).astype(int), 0, shape[1] - 1)
    rows = np.clip(np.round(points[..., 1]).astype(int), 0, shape[0] - 1)
    return rows, cols
