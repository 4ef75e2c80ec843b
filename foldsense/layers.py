"""Stage 7: layers from the labelled edges — flap polygons, their masks, the lower layer.

A flap's polygon is its axis (start p → end q) followed by its chain of upper-layer edges, each
edge's two ends in order, closed back to p (paper, Fig. 19). It is rasterised and cut to the
garment's mask; the lower layer is the rest of the garment (Sect. 5.3). Edges are labelled: the
axis's edges *axis*, the chains' edges *upper*, the remaining outline edges *lower*, all others
*noise*.

Beside the chains of edges, the height map proposes a flap of its own: a flap lies on the lower
layer all along its axis, so the double layer attached to the axis is (most of) the flap
(:func:`double_layer_flap`). Of the closed chains and that region, the flap kept is the one whose
rim inside the garment best follows a one-layer step down (:func:`choose_flap`) — the physical
signature of a flap's free edge lying over the lower layer. On training scenes (seeds
200,000–200,059 and 200,200–200,279, one fold) this took the right flaps from 50 to 57 of 141.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

from .types import Label

__all__ = [
    "choose_flap",
    "double_layer_flap",
    "edges_along",
    "flap_polygon",
    "mask_polygon",
    "polygon_mask",
    "edge_labels",
    "lower_layer",
    "rim_step_consistency",
    "two_layer_height",
]


def flap_polygon(axis_segment: np.ndarray, chain: tuple, segments: np.ndarray) -> np.ndarray:
    """Vertices (V, 2) of the flap: the axis from p to q, then each chain edge's ends (pixels).

    An empty chain gives an empty (0, 2) polygon.
    """
    if len(chain) == 0:
        return np.zeros((0, 2))
    pts = [axis_segment[0], axis_segment[1]]
    for i in chain:
        pts.extend([segments[i, 0], segments[i, 1]])
    return np.asarray(pts, float)


def polygon_mask(polygon: np.ndarray, shape: tuple[int, int], within: np.ndarray | None = None) -> np.ndarray:
    """Boolean (H, W) mask of the polygon's inside (pixel centres), cut to ``within`` if given."""
    mask = np.zeros(shape, np.uint8)
    if len(polygon) >= 3:
        cv2.fillPoly(mask, [np.round(polygon * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
    out = mask.astype(bool)
    return out & within if within is not None else out


def edge_labels(n_edges: int, outline: np.ndarray, axes: list, chains: list) -> np.ndarray:
    """(N,) :class:`Label` values: axis and chain edges, then the rest of the outline is lower."""
    labels = np.where(np.asarray(outline, bool), int(Label.LOWER), int(Label.NOISE)).astype(np.uint8)
    for chain in chains:
        labels[list(chain)] = int(Label.UPPER)
    for axis in axes:
        labels[list(axis)] = int(Label.AXIS)
    return labels


def lower_layer(garment_mask: np.ndarray, layers: list) -> np.ndarray:
    """The garment minus every flap."""
    lower = garment_mask.copy()
    for layer in layers:
        lower &= ~layer
    return lower


def _axis_coordinates(shape: tuple[int, int], axis_segment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: the position along the axis (0 at p, 1 at q) and the signed distance from its
    line (pixels, > 0 on the left of p → q as displayed, y down)."""
    p, q = np.asarray(axis_segment, float)
    d = q - p
    length = max(float(np.hypot(*d)), 1e-9)
    yy, xx = np.mgrid[0 : shape[0], 0 : shape[1]]
    rel_x, rel_y = xx - p[0], yy - p[1]
    return (rel_x * d[0] + rel_y * d[1]) / length**2, (rel_y * d[0] - rel_x * d[1]) / length


def two_layer_height(
    height: np.ndarray, garment_mask: np.ndarray, axis_segment: np.ndarray, band_px: tuple[float, float] = (4.0, 10.0)
) -> tuple[float, np.ndarray]:
    """The height of the cloth just inside an axis, two layers (metres; 0 where unmeasurable).

    Measured as the median of ``height`` (already smoothed) over a band ``band_px`` from the
    axis's line on the garment's side, over the middle 70 % of its length. Returns it with the
    signed distance of every pixel from the axis's line, positive on the garment's side.
    """
    garment = np.asarray(garment_mask, bool)
    along, across = _axis_coordinates(garment.shape, axis_segment)
    middle = (along > 0.15) & (along < 0.85)
    near = middle & (np.abs(across) < band_px[1])
    # the garment's side of the axis (the axis lies on the outline, so the other side is table)
    inner = across if garment[near & (across > 0)].sum() >= garment[near & (across < 0)].sum() else -across
    band = middle & (inner > band_px[0]) & (inner < band_px[1]) & garment
    if float(np.hypot(*np.subtract(*np.asarray(axis_segment, float)))) < 1.0 or band.sum() < 10:
        return 0.0, inner
    return max(float(np.median(height[band])), 0.0), inner


def double_layer_flap(
    height: np.ndarray,
    garment_mask: np.ndarray,
    axis_segment: np.ndarray,
    *,
    smoothing_px: float = 3.0,
    band_px: tuple[float, float] = (4.0, 10.0),
    min_band_share: float = 0.2,
) -> np.ndarray:
    """The flap of one axis read from the height map: the double layer attached to the axis.

    Along its axis a flap always lies on the lower layer, so the cloth just inside the axis is
    two layers high (height h₂, :func:`two_layer_height`); wherever the flap covers the lower
    layer the height stays near h₂, where the lower layer lies bare it is about h₂ / 2. The
    flap is taken as the region of the (lightly smoothed) height above ¾ h₂ that is connected
    to the axis, on the axis's inner side of its line (a flap is a reflection across that line),
    holes filled. It misses the parts of a flap that reach past the lower layer onto the table
    (one layer high there): it is one candidate beside the chains of edges, not a replacement.

    Parameters
    ----------
    height : (H, W) float array
        Height above the table (metres), NaN where unknown.
    garment_mask : (H, W) bool
    axis_segment : (2, 2) float
        The axis from p to q (pixels, x = column).
    smoothing_px : float
        Gaussian sigma of the smoothing (pixels).
    band_px : (float, float)
        The band inside the axis where h₂ is measured: from, to (pixels from the axis line).
    min_band_share : float
        A region counts as attached when it holds at least this share of the band's pixels.

    Returns
    -------
    (H, W) bool
        Empty when the garment shows no band inside the axis.
    """
    garment = np.asarray(garment_mask, bool)
    h = cv2.GaussianBlur(np.nan_to_num(np.asarray(height, np.float32)), (0, 0), smoothing_px)
    h2, inner = two_layer_height(h, garment, axis_segment, band_px)
    empty = np.zeros(garment.shape, bool)
    if h2 <= 0:
        return empty
    along, _ = _axis_coordinates(garment.shape, axis_segment)
    band = (along > 0.15) & (along < 0.85) & (inner > band_px[0]) & (inner < band_px[1]) & garment
    double = garment & (inner > 0) & (h > 0.75 * h2)
    regions, _ = ndimage.label(double)
    counts = np.bincount(regions[band & double], minlength=regions.max() + 1)
    counts[0] = 0
    attached = np.flatnonzero(counts >= min_band_share * band.sum())
    if attached.size == 0:
        return empty
    return ndimage.binary_fill_holes(np.isin(regions, attached)) & garment


def rim_step_consistency(
    flap: np.ndarray,
    garment_mask: np.ndarray,
    height: np.ndarray,
    axis_segment: np.ndarray,
    layer_height_m: float,
    *,
    radius_px: int = 4,
    axis_clearance_px: float = 6.0,
    exclude: np.ndarray | None = None,
) -> tuple[float, int]:
    """How well a flap's rim inside the garment follows a step of one layer down.

    Wherever a flap's free edge lies over the lower layer, the cloth inside it is one layer
    higher than outside (the same in reverse where the flap's outline reaches the table, which
    tells nothing here). For every rim pixel of ``flap`` away from the axis with cloth on both
    sides, the mean ``height`` within ``radius_px`` inside the flap is compared with the mean
    outside it (on the garment): the share of those pixels where inside exceeds outside by more
    than half of ``layer_height_m``. Pixels in ``exclude`` (another flap) count on neither side.

    Returns
    -------
    share : float
        In [0, 1]; 1 where the rim never runs inside the garment, 0 for an empty flap.
    n : int
        The rim pixels that gave evidence.
    """
    garment = np.asarray(garment_mask, bool)
    inside = np.asarray(flap, bool) & garment
    if not inside.any():
        return 0.0, 0
    outside = garment & ~inside
    if exclude is not None:
        outside &= ~np.asarray(exclude, bool)
    h = np.nan_to_num(np.asarray(height, np.float32))
    size = (2 * radius_px + 1, 2 * radius_px + 1)
    n_in = cv2.boxFilter(inside.astype(np.float32), -1, size, normalize=False)
    n_out = cv2.boxFilter(outside.astype(np.float32), -1, size, normalize=False)
    rim = inside & ~cv2.erode(inside.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    along, across = _axis_coordinates(garment.shape, axis_segment)
    length = float(np.hypot(*np.subtract(*np.asarray(axis_segment, float))))
    off_axis = np.where((along >= 0) & (along <= 1), np.abs(across),
                        np.minimum(np.abs(along), np.abs(along - 1)) * length + np.abs(across))
    support = 0.2 * size[0] * size[1]
    rows, cols = np.nonzero(rim & (off_axis > axis_clearance_px) & (n_in > support) & (n_out > support))
    if rows.size == 0:
        return 1.0, 0
    # the two means only at the rim pixels: sums over the windows, from integral images
    mean_in = _window_sum(h * inside, rows, cols, radius_px) / n_in[rows, cols]
    mean_out = _window_sum(h * outside, rows, cols, radius_px) / n_out[rows, cols]
    return float(np.mean(mean_in - mean_out > 0.5 * layer_height_m)), int(rows.size)


def _window_sum(values: np.ndarray, rows: np.ndarray, cols: np.ndarray, r: int) -> np.ndarray:
    """Sums of ``values`` over the (2r+1)² windows centred at (rows, cols), clipped to the image."""
    total = cv2.integral(values.astype(np.float64))
    h, w = values.shape
    r0, r1 = np.clip(rows - r, 0, h), np.clip(rows + r + 1, 0, h)
    c0, c1 = np.clip(cols - r, 0, w), np.clip(cols + r + 1, 0, w)
    return total[r1, c1] - total[r0, c1] - total[r1, c0] + total[r0, c0]


def choose_flap(
    candidates: list,
    garment_mask: np.ndarray,
    height: np.ndarray,
    axis_segment: np.ndarray,
    *,
    margin: float = 0.05,
    smoothing_px: float = 1.5,
    exclude: np.ndarray | None = None,
) -> int:
    """Index of the candidate flap (bool masks, most preferred first) whose rim best follows the
    height map's one-layer steps (:func:`rim_step_consistency`, the layer's height half of
    :func:`two_layer_height`): a later candidate replaces the current choice only when its
    share is more than ``margin`` higher; ``exclude`` (the other axes' flaps) as there.
    -1 when there is no candidate."""
    if not candidates:
        return -1
    h = cv2.GaussianBlur(np.nan_to_num(np.asarray(height, np.float32)), (0, 0), smoothing_px)
    h2, _ = two_layer_height(h, garment_mask, axis_segment)
    if h2 <= 0:
        return 0
    shares = [rim_step_consistency(c, garment_mask, h, axis_segment, h2 / 2, exclude=exclude)[0] for c in candidates]
    best = 0
    for i in range(1, len(shares)):
        if shares[i] > shares[best] + margin:
            best = i
    return best


def mask_polygon(mask: np.ndarray, tolerance_px: float = 1.5) -> np.ndarray:
    """The outer outline (V, 2) of a mask's largest region (pixels), simplified; (0, 2) if empty."""
    contours, _ = cv2.findContours(np.asarray(mask, np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return np.zeros((0, 2))
    outline = cv2.approxPolyDP(max(contours, key=cv2.contourArea), tolerance_px, True)
    return outline[:, 0, :].astype(float)


def edges_along(mask: np.ndarray, segments: np.ndarray, tol_px: float = 3.0) -> tuple:
    """Indices of the edges whose ends and middle all lie within ``tol_px`` of the mask's rim."""
    mask = np.asarray(mask, bool)
    if not mask.any() or len(segments) == 0:
        return ()
    rim = mask & ~cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    dist = cv2.distanceTransform((~rim).astype(np.uint8), cv2.DIST_L2, 3)
    seg = np.asarray(segments, float)
    pts = np.stack([seg[:, 0], seg.mean(axis=1), seg[:, 1]], axis=1)  # (N, 3, 2)
    cols = np.clip(np.round(pts[..., 0]).astype(int), 0, mask.shape[1] - 1)
    rows = np.clip(np.round(pts[..., 1]).astype(int), 0, mask.shape[0] - 1)
    return tuple(int(i) for i in np.flatnonzero((dist[rows, cols] <= tol_px).all(axis=1)))
