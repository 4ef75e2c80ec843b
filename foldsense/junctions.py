"""Stage 3: edges → junction candidates and their features.

Two oriented edges ab, cd form a junction when the end of the first is near the start of the
second, ``dist(b, c) < λ·max_dx`` (paper, Eq. 2): since every edge has its higher side on its left,
this only links edges whose higher sides agree. An edge linked to two others at the same end
makes a *triad*. Two consecutive outline edges make an outline *corner*; an interior edge joins a corner
when the corner's tip lies near the edge's line, ``d_perp(a, b, c) < κ·max_dx`` (Eq. 3), and the
edge's nearer end is within ``corner_reach·max_dx`` of the tip.

Each triad gets the paper's ten features in its three cyclic orderings, the edges taken clockwise
as displayed from an initial edge (:data:`FEATURE_NAMES`):

* ``l12, l13`` — distance from the end of edge 1 to the start of edge 2 (3), Eq. 4;
* ``dl23 = l12 - l13``;
* ``a12, a13`` — the angle at b between a and c (or d when ``l12 ≤ l_min``), Eq. 5, radians;
* ``da23 = a12 - a13``;
* ``dD2 = D21 - D23`` — edge 2's mean height on the side facing edge 1 minus the side facing edge 3
  (heights above the table, metres: a nearer side is *higher*, where the paper's depths are
  smaller); ``dD3 = D31 - D32`` likewise;
* ``dD'2, dD'3`` — the same with table pixels at height 0.

Beyond the paper, :data:`EXTENDED_FEATURE_NAMES` adds scale-free and per-edge features (the
forests shipped with the package use them; ``PAPER_FEATURE_NAMES`` is the paper's ten, kept for
the ablation):

* ``l12/dx, l13/dx`` — the two distances over ``max_dx``;
* ``s12, s23, s31`` — the three clockwise sector angles at the meeting point between consecutive
  edges (radians, summing to 2π): unlike ``a12, a13`` they tell an L from an I whatever the order;
* ``h1, h2, h3`` — each edge's depth step (near minus far side height, millimetres);
* ``o1, o2, o3`` — each edge is an outline edge (its lower side is table), 0 or 1;
* ``n1, n2, n3`` — each edge's length over ``max_dx``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .edges import Edges
from .types import readonly

__all__ = [
    "JunctionParams",
    "Junctions",
    "FEATURE_NAMES",
    "PAPER_FEATURE_NAMES",
    "EXTENDED_FEATURE_NAMES",
    "find_junctions",
    "triad_features",
    "end_to_start_gaps",
]

PAPER_FEATURE_NAMES = ("l12", "l13", "dl23", "a12", "a13", "da23", "dD2", "dD3", "dD'2", "dD'3")
"""The paper's ten features (Sect. 3.1)."""

EXTENDED_FEATURE_NAMES = (
    "l12/dx", "l13/dx", "s12", "s23", "s31", "h1", "h2", "h3", "o1", "o2", "o3", "n1", "n2", "n3",
)
"""Features added to the paper's ten (see the module docstring)."""

FEATURE_NAMES = PAPER_FEATURE_NAMES + EXTENDED_FEATURE_NAMES
"""Columns of :attr:`Junctions.features`: the paper's ten, then the extended ones."""


@dataclass(frozen=True, slots=True)
class JunctionParams:
    """Junction criteria, as fractions of the garment's horizontal extent ``max_dx``.

    Attributes
    ----------
    lam : float
        λ of Eq. 2: the end of one edge and the start of the next are closer than ``λ·max_dx``.
    kappa : float
        κ of Eq. 3: a corner's tip is closer than ``κ·max_dx`` to an interior edge's line.
    corner_reach : float
        ... and the interior edge's nearer end is within ``corner_reach·max_dx`` of the tip.
    l_min_frac, l_min_px : float
        l_min of Eq. 5 (fraction of ``max_dx``, floor in pixels).
    """

    lam: float = 0.05
    kappa: float = 0.03
    corner_reach: float = 0.12
    l_min_frac: float = 0.01
    l_min_px: float = 3.0


@dataclass(frozen=True, slots=True)
class Junctions:
    """Junction candidates of one frame; edge indices refer to the :class:`Edges` they came from.

    Attributes
    ----------
    pairs : (P, 2) int64
        (i, j): the end of edge i is near the start of edge j.
    corners : (C, 2) int64
        Pairs of two outline edges: the garment's outline corners, in the pair's order.
    triads : (T, 3) int64
        Three edges, in clockwise order as displayed around their meeting point.
    triad_corner : (T,) int64
        For a corner triad (a corner plus an interior edge), the index into ``corners``; -1 for a
        triad of an edge linked to two others.
    centre : (T, 2) float64
        Each triad's meeting point (pixels).
    features : (T, 3, F) float64
        :data:`FEATURE_NAMES` of each triad in its three orderings: ordering k starts from
        ``triads[:, k]`` and goes on clockwise.
    params : JunctionParams
    """

    pairs: np.ndarray
    corners: np.ndarray
    triads: np.ndarray
    triad_corner: np.ndarray
    centre: np.ndarray
    features: np.ndarray
    params: JunctionParams = field(default_factory=JunctionParams)

    def orderings(self) -> np.ndarray:
        """(T, 3, 3) edge indices of each ordering: ordering k is the triad rotated by k."""
        idx = (np.arange(3)[:, None] + np.arange(3)[None, :]) % 3
        return self.triads[:, idx]

    def __repr__(self) -> str:
        return f"Junctions(pairs={len(self.pairs)}, corners={len(self.corners)}, triads={len(self.triads)})"


def end_to_start_gaps(edges: Edges) -> np.ndarray:
    """(N, N) distance (pixels) from the end of edge i to the start of edge j; inf on the diagonal."""
    b = edges.segments[:, 1]
    a = edges.segments[:, 0]
    dist = np.hypot(*(b[:, None, :] - a[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(dist, np.inf)
    return dist


def _pairs(edges: Edges, threshold: float) -> np.ndarray:
    return np.argwhere(end_to_start_gaps(edges) < threshold)


def _chain_triads(pairs: np.ndarray, n: int) -> np.ndarray:
    """Triads of an edge linked to two others *at the same end*.

    Either its end is near the starts of two edges (i → j, i → k) or its start is near the ends
    of two (j → i, k → i): three edges meeting at one point. (A predecessor and a successor meet
    the edge at its two different ends: consecutive edges of one outline, not a junction.)
    """
    triads = []
    if len(pairs):
        adj = np.zeros((n, n), dtype=bool)
        adj[pairs[:, 0], pairs[:, 1]] = True
        for links in (adj, adj.T):  # outgoing at the end, incoming at the start
            for i in np.flatnonzero(links.sum(axis=1) >= 2):  # a loop over edges, not edge pairs
                nb = np.flatnonzero(links[i])
                j, k = np.triu_indices(len(nb), 1)
                triads.append(np.stack([np.full(len(j), i), nb[j], nb[k]], axis=1))
    if not triads:
        return np.zeros((0, 3), np.int64)
    return np.unique(np.sort(np.concatenate(triads), axis=1), axis=0)


def _corner_triads(edges: Edges, corners: np.ndarray, params: JunctionParams) -> tuple[np.ndarray, np.ndarray]:
    if len(corners) == 0:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    tip = 0.5 * (edges.segments[corners[:, 0], 1] + edges.segments[corners[:, 1], 0])  # (C, 2)
    inner = np.flatnonzero(~edges.outline)
    if len(inner) == 0:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    a, b = edges.segments[inner, 0], edges.segments[inner, 1]
    d = b - a
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
    rel = tip[:, None, :] - a[None, :, :]  # (C, K, 2)
    perp = np.abs(rel[..., 0] * d[None, :, 1] - rel[..., 1] * d[None, :, 0]) / length[None, :]
    reach = np.minimum(np.hypot(*rel.transpose(2, 0, 1)), np.hypot(*(tip[:, None, :] - b[None, :, :]).transpose(2, 0, 1)))
    ok = (perp < params.kappa * edges.max_dx) & (reach < params.corner_reach * edges.max_dx)
    c_idx, k_idx = np.nonzero(ok)
    triads = np.stack([corners[c_idx, 0], corners[c_idx, 1], inner[k_idx]], axis=1)
    return triads, c_idx


def _clockwise(edges: Edges, triads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sort each triad clockwise (as displayed) around its meeting point; return it and the point."""
    ends = edges.segments[triads]  # (T, 3, 2 ends, 2)
    # the meeting point: the choice of one end per edge with the smallest spread (8 choices)
    choice = np.array(np.meshgrid([0, 1], [0, 1], [0, 1], indexing="ij")).reshape(3, -1).T  # (8, 3)
    picked = ends[:, np.arange(3)[None, :], choice, :]  # (T, 8, 3, 2)
    spread = ((picked - picked.mean(axis=2, keepdims=True)) ** 2).sum(axis=(2, 3))
    best = np.argmin(spread, axis=1)
    near = picked[np.arange(len(triads)), best]  # (T, 3, 2)
    centre = near.mean(axis=1)
    far_end = 1 - choice[best]  # (T, 3)
    far = ends[np.arange(len(triads))[:, None], np.arange(3)[None, :], far_end]
    direction = far - centre[:, None, :]
    angle = np.arctan2(direction[..., 1], direction[..., 0])  # y down: increasing = clockwise on screen
    order = np.argsort(angle, axis=1)
    return np.take_along_axis(triads, order, axis=1), centre


def _angle_at(vertex: np.ndarray, p: np.ndarray, r: np.ndarray) -> np.ndarray:
    u, v = p - vertex, r - vertex
    cos = (u * v).sum(-1) / np.maximum(np.hypot(u[..., 0], u[..., 1]) * np.hypot(v[..., 0], v[..., 1]), 1e-12)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def triad_features(edges: Edges, triads: np.ndarray, centre: np.ndarray, l_min: float) -> np.ndarray:
    """:data:`FEATURE_NAMES` of every triad in its three cyclic orderings, shape (T, 3, F).

    Parameters
    ----------
    edges : Edges
    triads : (T, 3) int
        Edge indices in clockwise order around ``centre``.
    centre : (T, 2) float
        Meeting points (pixels).
    l_min : float
        Eq. 5's l_min (pixels).
    """
    t = len(triads)
    if t == 0:
        return np.zeros((0, 3, len(FEATURE_NAMES)))
    rot = (np.arange(3)[:, None] + np.arange(3)[None, :]) % 3
    order = triads[:, rot]  # (T, 3 orderings, 3 edges)
    seg = edges.segments[order]  # (T, 3, 3, 2, 2)
    a1, b1 = seg[:, :, 0, 0], seg[:, :, 0, 1]
    a2, b2 = seg[:, :, 1, 0], seg[:, :, 1, 1]
    a3, b3 = seg[:, :, 2, 0], seg[:, :, 2, 1]
    l12 = np.hypot(*(b1 - a2).transpose(2, 0, 1))
    l13 = np.hypot(*(b1 - a3).transpose(2, 0, 1))
    a12 = np.where(l12 > l_min, _angle_at(b1, a1, a2), _angle_at(b1, a1, b2))
    a13 = np.where(l13 > l_min, _angle_at(b1, a1, a3), _angle_at(b1, a1, b3))

    c = centre[:, None, :]

    def away(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """+1 where the edge's p → q walks away from the meeting point, else -1."""
        return np.where(np.hypot(*(a - c).transpose(2, 0, 1)) <= np.hypot(*(b - c).transpose(2, 0, 1)), 1.0, -1.0)

    # walking away from the centre, the counter-clockwise side (towards the previous edge) is on
    # the left as displayed; an edge's left is its near (higher) side when p → q walks away
    def side_difference(k: int, near: np.ndarray, far: np.ndarray, toward_previous: bool) -> np.ndarray:
        e = order[:, :, k]
        step = near[e] - far[e]
        sign = away(seg[:, :, k, 0], seg[:, :, k, 1])
        return sign * step if toward_previous else -sign * step

    dd2 = side_difference(1, edges.near_height, edges.far_height, True)
    dd3 = side_difference(2, edges.near_height, edges.far_height, False)
    dd2m = side_difference(1, edges.near_height_masked, edges.far_height_masked, True)
    dd3m = side_difference(2, edges.near_height_masked, edges.far_height_masked, False)
    paper = [l12, l13, l12 - l13, a12, a13, a12 - a13, dd2, dd3, dd2m, dd3m]

    # the direction of each edge away from the meeting point; clockwise sector angles between them
    far = np.where(
        (np.hypot(*(seg[..., 0, :] - c[:, :, None, :]).transpose(3, 0, 1, 2))
         <= np.hypot(*(seg[..., 1, :] - c[:, :, None, :]).transpose(3, 0, 1, 2)))[..., None],
        seg[..., 1, :], seg[..., 0, :],
    )  # (T, 3, 3, 2)
    theta = np.arctan2(far[..., 1] - c[:, :, None, 1], far[..., 0] - c[:, :, None, 0])
    sector = (np.roll(theta, -1, axis=-1) - theta) % (2 * np.pi)  # edge k → edge k+1, clockwise
    scale = max(float(edges.max_dx), 1.0)
    step_mm = 1e3 * edges.step[order]
    outline = edges.outline[order].astype(np.float64)
    rel_length = edges.length[order] / scale
    extended = [l12 / scale, l13 / scale, *np.moveaxis(sector, -1, 0), *np.moveaxis(step_mm, -1, 0),
                *np.moveaxis(outline, -1, 0), *np.moveaxis(rel_length, -1, 0)]
    return np.stack(paper + extended, axis=-1)


def find_junctions(edges: Edges, /, params: JunctionParams = JunctionParams()) -> Junctions:
    """Junction candidates and features of a frame's oriented edges.

    Parameters
    ----------
    edges : Edges
        The output of :func:`foldsense.detect_edges`.
    params : JunctionParams

    Returns
    -------
    Junctions
    """
    n = len(edges)
    scale = edges.max_dx
    pairs = _pairs(edges, params.lam * scale) if n else np.zeros((0, 2), np.int64)
    outline = edges.outline
    corners = pairs[outline[pairs[:, 0]] & outline[pairs[:, 1]]] if len(pairs) else np.zeros((0, 2), np.int64)
    chain = _chain_triads(pairs, n)
    corner_triads, corner_idx = _corner_triads(edges, corners, params)
    triads = np.concatenate([chain, corner_triads]).astype(np.int64)
    triad_corner = np.concatenate([np.full(len(chain), -1), corner_idx]).astype(np.int64)
    # a corner triad may repeat a chain triad: keep the corner's
    if len(triads):
        key = np.sort(triads, axis=1)
        _, first = np.unique(key[::-1], axis=0, return_index=True)
        keep = np.sort(len(triads) - 1 - first)
        triads, triad_corner = triads[keep], triad_corner[keep]
        triads, centre = _clockwise(edges, triads)
    else:
        centre = np.zeros((0, 2))
    l_min = max(params.l_min_px, params.l_min_frac * scale)
    features = triad_features(edges, triads, centre, l_min)
    return Junctions(
        pairs=readonly(pairs.astype(np.int64)),
        corners=readonly(np.asarray(corners, np.int64).reshape(-1, 2)),
        triads=readonly(triads),
        triad_corner=readonly(triad_corner),
        centre=readonly(centre),
        features=readonly(features),
        params=params,
    )
