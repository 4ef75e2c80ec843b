"""Small raster operations shared by the pipeline's stages (no stage's own logic)."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["block_box", "blocks", "column_nanmedian", "column_trimmed_mean", "fill_holes", "grown_box", "median", "pixel_index", "square_of_disk",
           "thinned", "thinned_at", "unbinned", "unbinned_points"]


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """``mask`` with every enclosed hole filled (background not 4-connected to the border).

    The same as ``scipy.ndimage.binary_fill_holes`` by one OpenCV flood fill: 0.3 ms against
    10.7 ms on a 640×480 garment mask (the border added by OpenCV, not ``np.pad``: 0.58 → 0.41 ms
    on a 640×480 mask with a thousand specks).
    """
    background = (~np.asarray(mask, bool)).view(np.uint8)  # a fresh array: 1 = background
    padded = cv2.copyMakeBorder(background, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=1)
    cv2.floodFill(padded, None, (0, 0), 2)
    return padded[1:-1, 1:-1] != 2


def median(values: np.ndarray):
    """``np.median(values)`` over all of them, bit for bit, by one partition.

    ``np.median`` of floating values also partitions at the last position to find a NaN, which
    costs 3–8× the selection itself on the stage's 5,000–40,000-value samples (0.47 against
    0.09 ms for 31,000 float32). Non-floating input, NaN and empty input go to ``np.median``.
    """
    flat = np.asarray(values).ravel()
    if flat.size == 0 or flat.dtype.kind != "f" or np.isnan(flat).any():
        return np.median(flat)
    k = flat.size // 2
    part = np.partition(flat, k)
    if flat.size % 2:
        return part[k]
    # the two middle values' mean, computed as np.median computes it
    return np.mean(np.array([part[:k].max(), part[k]], dtype=part.dtype))


def square_of_disk(radius_px: float) -> np.ndarray:
    """A square structuring element (uint8 ones, odd side) of about a disk's area, in place of
    OpenCV's ellipse: a square it dilates and erodes separably, 8× cheaper for a 17 px disk."""
    half = int(round(radius_px * np.sqrt(np.pi) / 2))
    return np.ones((2 * half + 1, 2 * half + 1), np.uint8)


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


def thinned(values: np.ndarray, at_most: int = 20000) -> np.ndarray:
    """Every k-th value, so that at most about ``at_most`` remain: a median needs no more."""
    step = max(values.size // at_most, 1)
    return values[::step]


def thinned_at(image: np.ndarray, selection: np.ndarray) -> np.ndarray:
    """``thinned(image[selection])``, gathering only the values kept (a boolean gather of a
    whole float image costs several times the index it needs)."""
    return np.take(image, thinned(np.flatnonzero(selection)))


def column_nanmedian(values: np.ndarray) -> np.ndarray:
    """``np.nanmedian(values, axis=0)`` for columns holding at least one finite value (NaN for
    the others), by one sort.

    NaN sorts last, so each column's median sits at the middle of its finite count; ~15× faster
    than ``np.nanmedian`` on the depth stage's band strips, ~10× on the axis stage's bands.
    """
    ordered = np.sort(values.T, axis=1)
    count = np.isfinite(values).sum(axis=0)
    low = np.take_along_axis(ordered, np.maximum((count - 1) // 2, 0)[:, None], axis=1)[:, 0]
    high = np.take_along_axis(ordered, (count // 2)[:, None], axis=1)[:, 0]
    return 0.5 * (low + high)


def column_trimmed_mean(values: np.ndarray, trim: float = 0.2) -> np.ndarray:
    """The mean of each column's finite values with the lowest and highest ``trim`` share of them
    left out (NaN for a column with none), by one sort.

    Unlike a median it follows a step smaller than a quantised sensor's depth step: the noise
    dithers the quantised values, so their mean is unbiased where their median snaps to a step.
    """
    ordered = np.sort(values.T, axis=1)  # NaN sorts last
    count = np.isfinite(values).sum(axis=0)
    low = np.floor(trim * count).astype(int)
    kept = count - 2 * low
    position = np.arange(ordered.shape[1])
    inside = (position >= low[:, None]) & (position < (count - low)[:, None])
    total = np.where(inside, ordered, 0.0).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(kept > 0, total / kept, np.nan)


def blocks(image: np.ndarray, factor: int) -> np.ndarray:
    """The whole ``factor`` × ``factor`` blocks of ``image`` as a (rows, factor, cols, factor, …)
    view; rows and columns past the last whole block are left out."""
    rows, cols = image.shape[0] // factor, image.shape[1] // factor
    return image[: rows * factor, : cols * factor].reshape(rows, factor, cols, factor, *image.shape[2:])


def block_box(box: tuple[slice, slice], factor: int) -> tuple[tuple[slice, slice], int, int]:
    """``box`` (row slice, column slice) cut to its whole ``factor`` × ``factor`` blocks from its
    top-left corner, and the number of block rows and columns."""
    rows, cols = (box[0].stop - box[0].start) // factor, (box[1].stop - box[1].start) // factor
    return (slice(box[0].start, box[0].start + factor * rows), slice(box[1].start, box[1].start + factor * cols)), rows, cols


def unbinned(image: np.ndarray, factor: int, shape: tuple[int, int]) -> np.ndarray:
    """An image on a grid binned by ``factor`` back on the full grid of ``shape`` (H, W): each
    pixel repeated over its block, the rows and columns binning dropped zero (and any beyond
    ``shape`` cut)."""
    big = np.repeat(np.repeat(image, factor, axis=0), factor, axis=1)
    out = np.zeros(tuple(shape) + image.shape[2:], image.dtype)
    rows, cols = min(big.shape[0], out.shape[0]), min(big.shape[1], out.shape[1])
    out[:rows, :cols] = big[:rows, :cols]
    return out


def unbinned_points(points, factor: int) -> np.ndarray:
    """Pixel coordinates on a grid binned by ``factor`` on the full grid: (p + 0.5)·factor − 0.5."""
    return (np.asarray(points, float) + 0.5) * factor - 0.5
