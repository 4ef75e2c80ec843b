"""Ground truth for detected features, from a synthetic scene's labelled outline segments.

Beside the pipeline (it reads :class:`foldsense.synth.Scene`): used to train the junction
dictionary and to evaluate it. Detected edges are matched to the scene's segments
(axis / upper / lower; unmatched = noise), and each junction's dictionary class is derived from the
labels and layers of its edges (the taxonomy table in :mod:`foldsense.dictionary`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .depth import prepare_depth
from .dictionary import JUNCTION_CLASSES, ordering_label
from .edges import EdgeParams, Edges, detect_edges
from .errors import FoldsenseError
from .junctions import JunctionParams, Junctions, find_junctions
from .synth import Scene
from .types import Label

__all__ = ["EdgeTruth", "LabelledScene", "match_edges", "junction_classes", "label_scene"]


@dataclass(frozen=True, slots=True)
class EdgeTruth:
    """What each detected edge is, according to the scene.

    Attributes
    ----------
    label : (N,) uint8
        :class:`~foldsense.types.Label` values (AXIS, UPPER, LOWER or NOISE).
    layer : (N,) int64
        The flap (fold index) the matched segment bounds, -1 for the lower layer or noise.
    outline : (N,) bool
        The matched segment borders the table.
    coverage : (N,) float64
        Fraction of the edge lying along its matched segment.
    """

    label: np.ndarray
    layer: np.ndarray
    outline: np.ndarray
    coverage: np.ndarray


def match_edges(edges: Edges, scene: Scene, *, tol_px: float | None = None, min_coverage: float = 0.6) -> EdgeTruth:
    """Label detected edges by the scene's outline segments they run along.

    An edge matches a segment when at least ``min_coverage`` of 9 points sampled along it lie
    within ``tol_px`` of the segment (default 3 px + 1 % of ``max_dx``) and the two run the same
    way (the cosine of their directions above 0.7: both have their higher side on the left);
    the segment covering most of the edge wins, and an edge matching none is noise.
    """
    n = len(edges)
    label = np.full(n, int(Label.NOISE), np.uint8)
    layer = np.full(n, -1, np.int64)
    outline = np.zeros(n, bool)
    coverage = np.zeros(n)
    if n == 0 or len(scene.segments) == 0:
        return EdgeTruth(label, layer, outline, coverage)
    tol = 3.0 + 0.01 * edges.max_dx if tol_px is None else tol_px
    t = np.linspace(0.0, 1.0, 9)
    e = edges.segments
    pts = e[:, None, 0, :] + t[None, :, None] * (e[:, None, 1, :] - e[:, None, 0, :])  # (N, 9, 2)
    s = scene.segments
    a, d = s[:, 0], s[:, 1] - s[:, 0]  # (M, 2)
    dd = np.maximum((d * d).sum(-1), 1e-12)
    rel = pts[:, :, None, :] - a[None, None, :, :]  # (N, 9, M, 2)
    u = np.clip((rel * d[None, None]).sum(-1) / dd[None, None], 0.0, 1.0)
    dist = np.hypot(*(rel - u[..., None] * d[None, None]).transpose(3, 0, 1, 2))  # (N, 9, M)
    cover = (dist <= tol).mean(axis=1)  # (N, M)
    de = e[:, 1] - e[:, 0]
    cos = (de @ d.T) / np.maximum(np.hypot(de[:, 0], de[:, 1])[:, None] * np.sqrt(dd)[None, :], 1e-12)
    cover = np.where(cos > 0.7, cover, 0.0)
    best = np.argmax(cover, axis=1)
    best_cover = cover[np.arange(n), best]
    ok = best_cover >= min_coverage
    label[ok] = scene.segment_labels[best[ok]]
    layer[ok] = scene.segment_layer[best[ok]]
    outline[ok] = scene.segment_outline[best[ok]]
    coverage[ok] = best_cover[ok]
    return EdgeTruth(label, layer, outline, coverage)


def _angle_between(edges: Edges, i: np.ndarray, j: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Angle (radians) at the meeting point between the directions of edges i and j away from it."""
    def away(k):
        seg = edges.segments[k]
        near0 = np.hypot(*(seg[:, 0] - centre).T) <= np.hypot(*(seg[:, 1] - centre).T)
        far = np.where(near0[:, None], seg[:, 1], seg[:, 0])
        v = far - centre
        return v / np.maximum(np.hypot(v[:, 0], v[:, 1])[:, None], 1e-12)

    return np.arccos(np.clip((away(i) * away(j)).sum(-1), -1.0, 1.0))


def junction_classes(junctions: Junctions, edges: Edges, truth: EdgeTruth, *, straight_deg: float = 150.0) -> tuple[np.ndarray, np.ndarray]:
    """Dictionary class of every triad, and the forest target of each of its three orderings.

    Returns
    -------
    class_id : (T,) int64
        Index into :data:`~foldsense.dictionary.JUNCTION_CLASSES`.
    targets : (T, 3) int64
        :func:`~foldsense.dictionary.ordering_label` of ordering k (starting at ``triads[:, k]``).
    """
    tri = junctions.triads
    t = len(tri)
    class_id = np.zeros(t, np.int64)
    canon = np.zeros(t, np.int64)  # position in the triad of the canonical first edge
    if t == 0:
        return class_id, np.zeros((0, 3), np.int64)
    lab = truth.label[tri]  # (T, 3) in clockwise order
    lay = truth.layer[tri]
    out = truth.outline[tri]
    A, U, L, N = int(Label.AXIS), int(Label.UPPER), int(Label.LOWER), int(Label.NOISE)
    cid = {name: i for i, name in enumerate(JUNCTION_CLASSES)}
    for k in range(t):
        lk, yk, ok = lab[k], lay[k], out[k]
        for first in range(3):  # try each edge as the canonical first, clockwise after it
            x, y, z = (first, (first + 1) % 3, (first + 2) % 3)
            if lk[x] == A and (lk[y], lk[z]) == (U, L) and yk[y] == yk[x]:
                class_id[k], canon[k] = cid["arrow-1"], first
            elif lk[x] == A and (lk[y], lk[z]) == (L, U) and yk[z] == yk[x]:
                class_id[k], canon[k] = cid["arrow-2"], first
            elif lk[x] == L and lk[y] == U and lk[z] == U and yk[y] == yk[z] and ok[y] != ok[z]:
                class_id[k], canon[k] = (cid["T-1"] if ok[y] else cid["T-2"]), first
            elif lk[x] == N and lk[y] != N and lk[z] != N and (yk[y] == yk[z]) and ((lk[y] == L) == (lk[z] == L)):
                straight = _angle_between(edges, tri[k : k + 1, y], tri[k : k + 1, z], junctions.centre[k : k + 1])[0]
                class_id[k] = cid["I+noise"] if np.degrees(straight) >= straight_deg else cid["L+noise"]
                canon[k] = first
            else:
                continue
            break
    rotation = (np.arange(3)[None, :] - canon[:, None]) % 3
    return class_id, ordering_label(np.repeat(class_id[:, None], 3, axis=1), rotation)


@dataclass(frozen=True, slots=True)
class LabelledScene:
    """A scene run through the low-level stages, with the truth of what they found.

    Attributes
    ----------
    scene : Scene
    edges : Edges
    junctions : Junctions
    edge_truth : EdgeTruth
    class_id : (T,) int64
        Dictionary class of each triad.
    targets : (T, 3) int64
        Forest target of each ordering.
    """

    scene: Scene
    edges: Edges
    junctions: Junctions
    edge_truth: EdgeTruth
    class_id: np.ndarray
    targets: np.ndarray


def label_scene(
    scene: Scene, *, edge_params: EdgeParams = EdgeParams(), junction_params: JunctionParams = JunctionParams()
) -> LabelledScene | None:
    """Run depth → edges → junctions on a scene and label the result; None if the depth stage refuses it."""
    try:
        frame = prepare_depth(scene.depth, intrinsics=scene.intrinsics)
    except FoldsenseError:
        return None
    edges = detect_edges(frame, edge_params)
    junctions = find_junctions(edges, junction_params)
    truth = match_edges(edges, scene)
    class_id, targets = junction_classes(junctions, edges, truth)
    return LabelledScene(scene, edges, junctions, truth, class_id, targets)
