"""Stage 7: layers from the labelled edges — flap polygons, their masks, the lower layer.

A flap's polygon is its axis (start p → end q) followed by its chain of upper-layer edges, each
edge's two ends in order, closed back to p (paper, Fig. 19). It is rasterised and cut to the
garment's mask; the lower layer is the rest of the garment (Sect. 5.3). Edges are labelled: the
axis's edges *axis*, the chains' edges *upper*, the remaining outline edges *lower*, all others
*noise*.
"""

from __future__ import annotations

import cv2
import numpy as np

from .types import Label

__all__ = ["flap_polygon", "polygon_mask", "edge_labels", "lower_layer"]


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
