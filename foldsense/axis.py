"""Stage 5: fold axes from the classified outline corners (paper, Sect. 5.1).

Every outline corner (two consecutive outline edges, :attr:`Junctions.corners`) gets a type: with
no interior edge it is an **L** or an **I** by its angle; with one or more, the most probable
reading of the outline forest among its triads (arrow, T, or L/I + noise, which are an L or I
again). An **axis candidate** is a run of consecutive outline edges that

1. starts at a corner read as an arrow whose axis edge is the run's first edge, or an L (or I);
2. ends at a corner read as an arrow whose axis edge is the run's last edge, or an L (or I);
3. passes only T or I corners in between.

The paper states rules 1–2 as "arrow-1 or L" / "arrow-2 or L" with the axis drawn horizontally;
here the orientation of the edges (the garment on their left) fixes which end is which, and the
arrow's own reading names its axis edge, so the rule holds whatever the chirality convention.
Two readings are looser than the paper's, because the corners are noisier here than its rules
assume: an arrow naming the *other* edge as its axis bounds a run as an L would (and adds no arrow
to its features), and every corner leaving an edge is followed, not only the nearest (a fragment
beside the outline makes a second corner). Both together, with the SVM retrained, on training
seeds (dfs / graph): an unknown count's one-fold exact sets 68 / 66 → 72 / 70 of 100 (420,100–),
one fold at 1.0–1.3 m 70 / 70 → 72 / 72 (477,000–), the known-count rows as they were (±1), and
unfolded garments without an axis 134 / 135 → 130 / 134 of 150 (425,000–): the one row that lost.
Where no T or I corner continues an outline edge, a run also bridges the gap or jog to the next
outline edge along its line (:func:`_outline_bridges`): thin cloth's fold outline is found in
pieces that no corner joins. With the SVM and the edge classifier retrained (training seeds,
dfs / graph): axes right 452 / 451 → 456 / 456 over five folded sets (cameras at 1.0–1.3 m
73 / 73 → 76 / 75) and 347 / 346 → 350 / 349 over three more; unfolded garments without an
axis 140 / 142 → 138 / 142 of 150.
Candidates are ranked by an SVM (polynomial kernel of degree 5, (γ⟨x, y⟩ + 1)^5, Platt probabilities) on the
paper's four features and seven more (:data:`AXIS_FEATURE_NAMES`). With a known number of folds k
the top k are taken; with an unknown number every candidate is classified on its own. A candidate
that is another reading of a better one (sharing an outline edge with it, lying within 0.05·max_dx
of it, or along its line overlapping it: :meth:`AxisCandidates.same_axis`) is dropped.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from .dictionary import JUNCTION_CLASSES, JunctionBeliefs, decode_label
from .edges import Edges
from .errors import DepthShapeError, ModelError
from .junctions import Junctions
from .modelfile import array_digest, check_digest, read_model, shipped_model_path, write_model
from .raster import column_nanmedian, median, pixel_index, thinned_at

__all__ = [
    "CORNER_TYPES",
    "AXIS_FEATURE_NAMES",
    "CornerReading",
    "AxisCandidates",
    "Axes",
    "AxisModel",
    "read_corners",
    "outline_successors",
    "axis_candidates",
    "select_axes",
    "segment_hausdorff",
    "extend_along_outline",
    "extend_over_outline_edges",
    "lengthen_axis",
]

CORNER_TYPES = ("L", "I", "arrow", "T")
"""What an outline corner is read as."""

AXIS_FEATURE_NAMES = ("N_ar", "W_r", "L_a", "N_c", "P_ar", "H_r", "S", "B_r", "D_p", "H_b", "H_q")
"""The SVM's inputs. The paper's four: arrows at the candidate's ends (0–2); its mean depth step
over the largest candidate's; the distance between its ends over ``max_dx``; arrows at the ends of
other candidates. Seven more: the summed probability of the arrow readings at its ends; its mean
near-side height over the median of all outline edges' (a fold stands two layers high); the
largest distance of its run's corners from the straight segment, over the segment's length (an
axis is straight); the share of the outline lying beyond the candidate's line, on its table
side, by more than ``0.03·max_dx`` (folding along a line turns over all the cloth beyond it, so
the folded garment lies on one side of each fold line: 98 % of true axes have B_r ≤ 0.02, 40 % of
other candidates more; training seeds 100,000–100,079); and the distance to the nearest interior
edge running along it on the garment's side, over ``max_dx``, capped at 0.2 (an open side shows
both layers' edges a few pixels apart: within 0.06 for 12 % of wrong and 3 % of right candidates
among the five best of 300 one-fold training scenes); and the median height of the cloth in a band
10–25 px inside the candidate over the garment's median height, capped at 1.6 (a fold's flap doubles
the cloth beside it, an unfolded garment's straight side has one layer there; the band starts past
the step's blur and a hem standing high along the edge: median 1.25 for true axes, 1.00 for the
candidates of unfolded garments, training seeds 434,000–434,299). Over the lower quartile instead
the two lie further apart (1.86 / 1.19), but a real garment is not one even layer: the unfolded
pants of ``cloD00023.png`` stand 5–19 mm high (quartiles 5.0 / 8.1 / 12.2 mm), and their long
straight side read 1.79, a fold's value. Last, how evenly the cloth just inside it stands from end
to end (:func:`_double_layer_evenness`): a run going on past the fold's end along a straight
outline has one layer along part of it."""

_CID = {name: i for i, name in enumerate(JUNCTION_CLASSES)}
_STRAIGHT_DEG = 150.0  # a two-edge corner at least this open is an I


@dataclass(frozen=True, slots=True)
class CornerReading:
    """The type of every outline corner.

    Attributes
    ----------
    kind : (C,) int64
        Index into :data:`CORNER_TYPES`.
    triad : (C,) int64
        The corner triad the reading comes from, -1 for a bare two-edge corner.
    axis_edge : (C,) int64
        For an arrow: the edge its reading names as the axis; -1 otherwise.
    upper_edge : (C,) int64
        For an arrow: the edge it names as the flap's (upper layer's) edge; -1 otherwise.
    probability : (C,) float64
        Probability of the reading (1 for a bare corner).
    tip : (C, 2) float64
        The corner point (pixels): midway between the first edge's end and the second's start.
    """

    kind: np.ndarray
    triad: np.ndarray
    axis_edge: np.ndarray
    upper_edge: np.ndarray
    probability: np.ndarray
    tip: np.ndarray


def _corner_angle_deg(edges: Edges, corners: np.ndarray) -> np.ndarray:
    """Angle at each corner between its two edges, 180° for a straight continuation."""
    s = edges.segments
    u = s[corners[:, 0], 0] - s[corners[:, 0], 1]  # back along the first edge
    v = s[corners[:, 1], 1] - s[corners[:, 1], 0]  # on along the second
    cos = (u * v).sum(-1) / np.maximum(np.hypot(u[:, 0], u[:, 1]) * np.hypot(v[:, 0], v[:, 1]), 1e-12)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def read_corners(edges: Edges, junctions: Junctions, beliefs: JunctionBeliefs) -> CornerReading:
    """Type every outline corner by the outline forest's reading of its triads.

    Parameters
    ----------
    edges : Edges
    junctions : Junctions
    beliefs : JunctionBeliefs
        The dictionary's reading of ``junctions.triads``.

    Returns
    -------
    CornerReading
    """
    corners = junctions.corners
    c = len(corners)
    straight = _corner_angle_deg(edges, corners) >= _STRAIGHT_DEG if c else np.zeros(0, bool)
    kind = np.where(straight, CORNER_TYPES.index("I"), CORNER_TYPES.index("L")).astype(np.int64)
    triad = np.full(c, -1, np.int64)
    axis_edge = np.full(c, -1, np.int64)
    upper_edge = np.full(c, -1, np.int64)
    probability = np.ones(c)
    tip = (0.5 * (edges.segments[corners[:, 0], 1] + edges.segments[corners[:, 1], 0])) if c else np.zeros((0, 2))
    owners = np.flatnonzero(junctions.triad_corner >= 0)
    if len(owners):
        proba = beliefs.proba[owners]
        label = np.argmax(proba, axis=1)
        best_p = proba[np.arange(len(owners)), label]
        cls, rot = decode_label(label)
        # a corner with several interior edges keeps its most probable reading
        order = np.argsort(-best_p, kind="stable")
        seen = np.zeros(c, bool)
        for k in order:
            t = owners[k]
            ci = junctions.triad_corner[t]
            if seen[ci]:
                continue
            seen[ci] = True
            name = JUNCTION_CLASSES[cls[k]]
            tri = junctions.triads[t]
            if name in ("arrow-1", "arrow-2"):
                # canonical order: arrow-1 = (axis, upper, lower), arrow-2 = (axis, lower, upper);
                # the triad's first edge sits at canonical position r, so canonical p is triad
                # position (p - r) mod 3
                axis_pos = (0 - rot[k]) % 3
                upper_pos = ((1 if name == "arrow-1" else 2) - rot[k]) % 3
                a = int(tri[axis_pos])
                if a in corners[ci]:  # an arrow's axis is an outline edge of its corner
                    kind[ci] = CORNER_TYPES.index("arrow")
                    axis_edge[ci], upper_edge[ci] = a, int(tri[upper_pos])
                    triad[ci], probability[ci] = t, best_p[k]
            elif name in ("T-1", "T-2"):
                kind[ci] = CORNER_TYPES.index("T")
                triad[ci], probability[ci] = t, best_p[k]
            else:  # none, L + noise, I + noise: the corner is what its angle says
                triad[ci], probability[ci] = t, best_p[k]
    return CornerReading(kind, triad, axis_edge, upper_edge, probability, tip)


def _corner_gaps(edges: Edges, corners: np.ndarray) -> np.ndarray:
    """Distance (pixels) from each corner's first edge's end to its second edge's start."""
    if len(corners) == 0:
        return np.zeros(0)
    return np.hypot(*(edges.segments[corners[:, 0], 1] - edges.segments[corners[:, 1], 0]).T)


def outline_successors(edges: Edges, junctions: Junctions) -> np.ndarray:
    """For every edge, the index of the corner leaving it along the outline (-1 if none).

    An outline edge may start more than one corner (a nearby fragment); the corner whose second
    edge starts nearest the first edge's end is the outline's continuation.
    """
    corners = junctions.corners
    succ = np.full(len(edges), -1, np.int64)
    if len(corners) == 0:
        return succ
    gap = _corner_gaps(edges, corners)
    for k in np.argsort(-gap):  # nearest last, so it wins
        succ[corners[k, 0]] = k
    return succ


@dataclass(frozen=True, slots=True)
class AxisCandidates:
    """Every run of outline edges the axis rules admit, with the SVM's features.

    Attributes
    ----------
    edges : tuple of tuple of int
        Each candidate's outline edges, in outline order.
    start_corner, end_corner : (A,) int64
        The corners at its two ends (indices into ``junctions.corners``).
    segment : (A, 2, 2) float64
        From the start corner's tip to the end corner's tip (pixels).
    features : (A, F) float64
        :data:`AXIS_FEATURE_NAMES`.
    corners : CornerReading
    max_dx : float
        The garment's horizontal extent (pixels), the scale of :meth:`same_axis`; 0 when unknown.
    """

    edges: tuple
    start_corner: np.ndarray
    end_corner: np.ndarray
    segment: np.ndarray
    features: np.ndarray
    corners: CornerReading
    max_dx: float = 0.0

    def __len__(self) -> int:
        return len(self.edges)

    def same_axis(self, i: int, j: int, tol_frac: float = 0.05, max_angle_deg: float = 10.0) -> bool:
        """Whether candidates i and j are two readings of one fold: they share an outline edge
        (runs ending at different corners of the same outline), their segments lie within
        ``tol_frac·max_dx`` of each other end to end (symmetric Hausdorff distance; one fold
        detected as two runs, e.g. either side of a break in its outline), or they lie along one
        line and overlap (within ``max_angle_deg``, each one's ends within ``tol_frac·max_dx`` of
        the other's line, their extents along it overlapping: one fold read with two extents,
        which the lengthening of the chosen axes then brings together). Two folds cannot share
        a line, so at most one of them is an axis."""
        if set(self.edges[i]) & set(self.edges[j]):
            return True
        if not self.max_dx > 0:
            return False
        a, b = np.asarray(self.segment[i], float), np.asarray(self.segment[j], float)
        if segment_hausdorff(a, b) < tol_frac * self.max_dx:
            return True
        return _overlap_along_one_line(a, b, max_angle_deg, tol_frac * self.max_dx)

    def distinct(self, order) -> Iterator[int]:
        """The candidates in ``order``, each skipped that is another reading of one yielded before
        (:meth:`same_axis`)."""
        kept: list[int] = []
        for i in order:
            i = int(i)
            if any(self.same_axis(i, j) for j in kept):
                continue
            kept.append(i)
            yield i


def _overlap_along_one_line(a: np.ndarray, b: np.ndarray, max_angle_deg: float, offset_px: float) -> bool:
    """Whether segments a and b (2, 2) are within ``max_angle_deg`` of parallel, each one's ends
    within ``offset_px`` of the other's line, and their extents along a's line overlap. In plain
    floats: it runs for every pair of candidates the axis choice and the graph's pool compare."""
    (ax, ay), (bx, by) = a[0].tolist(), a[1].tolist()
    (cx, cy), (dx, dy) = b[0].tolist(), b[1].tolist()
    ux, uy, vx, vy = bx - ax, by - ay, dx - cx, dy - cy
    la, lb = math.hypot(ux, uy), math.hypot(vx, vy)
    if la < 1e-9 or lb < 1e-9 or abs(ux * vx + uy * vy) < math.cos(math.radians(max_angle_deg)) * la * lb:
        return False
    ux, uy, vx, vy = ux / la, uy / la, vx / lb, vy / lb
    off_b = max(abs((cx - ax) * uy - (cy - ay) * ux), abs((dx - ax) * uy - (dy - ay) * ux))
    off_a = max(abs((ax - cx) * vy - (ay - cy) * vx), abs((bx - cx) * vy - (by - cy) * vx))
    if max(off_a, off_b) > offset_px:
        return False
    along_c, along_d = (cx - ax) * ux + (cy - ay) * uy, (dx - ax) * ux + (dy - ay) * uy
    return max(along_c, along_d) > 0.0 and min(along_c, along_d) < la


def axis_candidates(
    edges: Edges,
    junctions: Junctions,
    beliefs: JunctionBeliefs,
    *,
    height: np.ndarray | None = None,
    garment_mask: np.ndarray | None = None,
    max_run: int = 8,
    max_candidates: int = 2000,
    bridge: bool = True,
) -> AxisCandidates:
    """Axis candidates by the rules of Sect. 5.1, and their SVM features.

    Parameters
    ----------
    edges, junctions, beliefs
        The outputs of the edge, junction and dictionary stages.
    height : (H, W) float, optional
        Height above the table (metres, NaN where unknown): the depth stage's ``DepthFrame.height``.
    garment_mask : (H, W) bool, optional
        The depth stage's ``DepthFrame.garment_mask``. With ``height`` it gives the feature
        ``H_b``; without them ``H_b`` reads 1 (one layer: no double layer measured), which the
        shipped SVM was not trained on.
    max_run : int
        Longest run of outline edges one candidate may span.
    max_candidates : int
        No run is started or lengthened once this many are found (a guard for frames whose
        outline breaks into many fragments; a 640×480 frame of the training seeds has 25–40 on
        average, 0.7–1.0 m and 1.0–1.3 m above the table).
    bridge : bool
        Runs also pass from an outline edge that no T or I corner continues to the next one along
        its line, across a gap or a jog of the outline (:func:`_outline_bridges`).
    """
    reading = read_corners(edges, junctions, beliefs)
    corners = junctions.corners
    arrow, ell, eye = CORNER_TYPES.index("arrow"), CORNER_TYPES.index("L"), CORNER_TYPES.index("I")
    passable = np.isin(reading.kind, [CORNER_TYPES.index("T"), CORNER_TYPES.index("I")])
    # An arrow whose reading names its other edge as the axis may still start or end a run: read
    # as an L corner then (it adds no arrow to the run's features). On far frames the outline
    # forest misreads the fold's own arrow so (training seed 477,065: p = 0.78 for the wrong edge).
    may_bound = np.isin(reading.kind, [ell, eye, arrow])
    # Every corner leaving an outline edge is followed, nearest first: a short fragment along the
    # outline makes a second corner whose gap can be the smaller one (seed 477,045: the fold's
    # edge turns into a 10 px jog instead of running straight on).
    leaving: dict[int, list[int]] = {}
    for k in np.argsort(_corner_gaps(edges, corners), kind="stable"):
        leaving.setdefault(int(corners[k, 0]), []).append(int(k))

    # an outline edge no corner leads into (a gap in the outline) may start a run, one no corner
    # leaves may end it: a missed junction is more likely than a missing axis
    has_pred = np.zeros(len(edges), bool)
    has_pred[corners[:, 1]] = True
    bridges = _outline_bridges(edges, corners) if bridge else {}
    # a bridge only where no corner runs on from the edge (elsewhere the runs through the corners
    # follow the outline already): 267 candidates on that real frame, and on the one-fold
    # training scenes the same candidates near the true axes as bridging every edge
    for k in np.flatnonzero(passable):
        bridges.pop(int(corners[k, 0]), None)
    openings = [(-1, int(i)) for i in np.flatnonzero(edges.outline & ~has_pred)]
    runs, starts, ends, segs = [], [], [], []
    for s, first in [(int(k), int(corners[k, 1])) for k in range(len(corners))] + openings:
        if s >= 0 and not may_bound[s]:
            continue
        start_tip = reading.tip[s] if s >= 0 else edges.segments[first, 0]
        frontier = [[first]]  # runs one edge longer each round (shortest first, as before branching)
        while frontier and len(runs) < max_candidates:
            grown = []
            for run in frontier:
                for c in leaving.get(run[-1], [-1]):
                    if c < 0 or may_bound[c]:
                        runs.append(tuple(run))
                        starts.append(s)
                        ends.append(c)
                        segs.append([start_tip, reading.tip[c] if c >= 0 else edges.segments[run[-1], 1]])
                    if c >= 0 and passable[c] and len(run) < max_run and int(corners[c, 1]) not in run:
                        grown.append(run + [int(corners[c, 1])])
                j = bridges.get(run[-1], -1)
                if j >= 0 and len(run) < max_run and j not in run:
                    grown.append(run + [j])
            frontier = grown
    starts_a, ends_a = np.asarray(starts, np.int64), np.asarray(ends, np.int64)
    segment = np.asarray(segs, float).reshape(-1, 2, 2)
    features = _axis_features(edges, reading, runs, starts_a, ends_a, segment)
    features = np.column_stack([features, _double_layer_ratio(height, garment_mask, segment),
                                _double_layer_evenness(height, garment_mask, segment)])
    return AxisCandidates(tuple(runs), starts_a, ends_a, segment, features, reading, float(edges.max_dx))


def _outline_bridges(edges: Edges, corners: np.ndarray, *, max_gap_frac: float = 0.2, max_angle_deg: float = 15.0,
                     offset_frac: float = 0.025, min_offset_px: float = 3.0) -> dict[int, int]:
    """For each outline edge, the nearest outline edge continuing its line further on.

    On thin cloth a fold's outline is found in pieces: where its step fades under the noise the
    edge stops, or the contour jogs off the line for a few pixels, and no corner (or only an L)
    joins the pieces, so no run of corners spans the fold. Edge j continues edge i when both lie
    within ``max_angle_deg`` of the line from i's start to j's end, i's end and j's start lie
    within ``max(min_offset_px, offset_frac·max_dx)`` of that line, and j starts ahead of i's end
    by at most ``max_gap_frac·max_dx`` (or overlaps it by no more than that offset). The line
    through the pair's far ends, not i's own direction, is the reference: a short piece's
    direction is off by several degrees. Pairs a corner joins already are left out. Only the
    nearest continuation is kept: on a noisy real frame's outline (``cloD00023.png``, 114 edges)
    every continuation made 870 candidates against 233 without bridges, the nearest 586.
    """
    idx = np.flatnonzero(edges.outline)
    out: dict[int, list] = {}
    if len(idx) < 2 or not edges.max_dx > 0:
        return out
    seg = edges.segments[idx]
    d = seg[:, 1] - seg[:, 0]
    u = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None]
    offset = max(min_offset_px, offset_frac * edges.max_dx)
    span = seg[None, :, 1, :] - seg[:, None, 0, :]  # (I, J): from i's start to j's end
    span_len = np.maximum(np.hypot(span[..., 0], span[..., 1]), 1e-9)
    w = span / span_len[..., None]
    cos_max = math.cos(math.radians(max_angle_deg))
    aligned = (np.einsum("ijk,ik->ij", w, u) >= cos_max) & (np.einsum("ijk,jk->ij", w, u) >= cos_max)

    def across(points: np.ndarray) -> np.ndarray:  # distance of (I, J, 2) points from the span's line
        rel = points - seg[:, None, 0, :]
        return np.abs(rel[..., 0] * w[..., 1] - rel[..., 1] * w[..., 0])

    i_end = np.broadcast_to(seg[:, None, 1, :], span.shape)
    j_start = np.broadcast_to(seg[None, :, 0, :], span.shape)
    gap = np.einsum("ijk,ijk->ij", j_start - i_end, w)
    ok = aligned & (across(i_end) <= offset) & (across(j_start) <= offset) & (gap >= -offset) \
        & (gap <= max_gap_frac * edges.max_dx)
    np.fill_diagonal(ok, False)
    joined = {(int(a), int(b)) for a, b in corners}
    for a, b in zip(*np.nonzero(ok), strict=True):
        i, j = int(idx[a]), int(idx[b])
        if (i, j) not in joined:
            out.setdefault(i, []).append((float(gap[a, b]), j))
    return {i: min(v)[1] for i, v in out.items()}


def _axis_features(edges, reading, runs, starts, ends, segment) -> np.ndarray:
    a = len(runs)
    if a == 0:
        return np.zeros((0, len(AXIS_FEATURE_NAMES)))
    arrow = CORNER_TYPES.index("arrow")
    kind = np.append(reading.kind, -1)  # index -1 (an open end) reads the sentinel
    named = np.append(reading.axis_edge, -1)
    # an arrow counts at a run's end only when it names the run's own edge as the axis
    is_arrow_start = (kind[starts] == arrow) & (named[starts] == np.array([r[0] for r in runs]))
    is_arrow_end = (kind[ends] == arrow) & (named[ends] == np.array([r[-1] for r in runs]))
    n_ar = is_arrow_start.astype(float) + is_arrow_end
    step = edges.step
    length = edges.length
    width = np.array([np.average(step[list(r)], weights=np.maximum(length[list(r)], 1e-9)) for r in runs])
    w_r = width / max(float(width.max()), 1e-9)
    l_a = np.hypot(*(segment[:, 1] - segment[:, 0]).T) / max(float(edges.max_dx), 1.0)
    # arrows at the ends of the other candidates (each corner counted once)
    arrow_corners = set(starts[is_arrow_start].tolist()) | set(ends[is_arrow_end].tolist())
    own = [{int(s), int(e)} & arrow_corners for s, e in zip(starts, ends, strict=True)]
    n_c = np.array([len(arrow_corners - o) for o in own], float)
    prob = np.append(reading.probability, 0.0)
    p_ar = np.where(is_arrow_start, prob[starts], 0.0) + np.where(is_arrow_end, prob[ends], 0.0)
    near = edges.near_height
    reference = max(float(median(near[edges.outline])) if edges.outline.any() else 0.0, 1e-4)
    h_r = np.array([np.average(near[list(r)], weights=np.maximum(length[list(r)], 1e-9)) for r in runs]) / reference
    straight = np.zeros(a)
    for k, r in enumerate(runs):
        if len(r) > 1:
            pts = edges.segments[list(r), 0][1:]  # the run's inner corners
            d = segment[k, 1] - segment[k, 0]
            norm = max(float(np.hypot(*d)), 1e-9)
            rel = pts - segment[k, 0]
            straight[k] = float(np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]).max()) / norm**2
    return np.stack([n_ar, w_r, l_a, n_c, p_ar, h_r, straight, _beyond_share(edges, segment), _parallel_inner_gap(edges, segment)],
                    axis=1)


def _parallel_inner_gap(edges: Edges, segment: np.ndarray, max_angle_deg: float = 15.0, min_overlap: float = 0.2,
                        cap_frac: float = 0.2) -> np.ndarray:
    """Per candidate: the distance from its line to the nearest interior edge running along it on
    the garment's side (within ``max_angle_deg``, overlapping at least ``min_overlap`` of its
    length), over ``max_dx`` and capped at ``cap_frac``. Along an open side the two layers' edges
    run side by side, a few pixels apart; a fold has one outline (its flap's far edge lies a flap's
    width away)."""
    inner = edges.segments[~edges.outline]
    out = np.full(len(segment), cap_frac)
    if len(inner) == 0 or len(segment) == 0 or not edges.max_dx > 0:
        return out
    d = segment[:, 1] - segment[:, 0]  # (A, 2)
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
    u = d / length[:, None]
    e = inner[:, 1] - inner[:, 0]  # (M, 2)
    e_len = np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-9)
    aligned = np.abs(u @ e.T) / e_len[None, :] >= np.cos(np.radians(max_angle_deg))  # (A, M)
    rel = 0.5 * (inner[:, 0] + inner[:, 1])[None, :, :] - segment[:, None, 0, :]  # (A, M, 2)
    # the garment lies left of p → q as displayed (y down): the cross product is negative there
    offset = -(u[:, None, 0] * rel[..., 1] - u[:, None, 1] * rel[..., 0])
    t0 = np.einsum("amk,ak->am", inner[None, :, 0, :] - segment[:, None, 0, :], u)
    t1 = np.einsum("amk,ak->am", inner[None, :, 1, :] - segment[:, None, 0, :], u)
    overlap = (np.minimum(np.maximum(t0, t1), length[:, None]) - np.maximum(np.minimum(t0, t1), 0.0)) / length[:, None]
    near = aligned & (offset > 0) & (overlap >= min_overlap)
    gap = np.where(near, offset / edges.max_dx, np.inf).min(axis=1)
    return np.minimum(gap, cap_frac)


def _inner_band_heights(height: np.ndarray, garment_mask: np.ndarray, segment: np.ndarray, along_frac: np.ndarray,
                        depth_px: np.ndarray) -> np.ndarray:
    """(A, T, S) heights of the garment's pixels at fractions ``along_frac`` (T) of each candidate's
    length and ``depth_px`` (S) pixels inside its line (the garment's side: left of p → q as
    displayed); NaN off the garment."""
    d = segment[:, 1] - segment[:, 0]  # (A, 2)
    u = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None]
    normal = np.stack([u[:, 1], -u[:, 0]], axis=1)
    along = segment[:, None, 0, :] + along_frac[None, :, None] * d[:, None, :]  # (A, T, 2)
    inward = depth_px[None, :, None] * normal[:, None, :]  # (A, S, 2)
    rows, cols = pixel_index(along[:, :, None, :] + inward[:, None, :, :], garment_mask.shape)  # (A, T, S)
    flat = rows * garment_mask.shape[1] + cols
    return np.where(garment_mask.ravel()[flat], height.ravel()[flat], np.nan)


def _double_layer_ratio(height: np.ndarray | None, garment_mask: np.ndarray | None, segment: np.ndarray,
                        band_px: tuple[float, float] = (10.0, 25.0), cap: float = 1.6) -> np.ndarray:
    """Per candidate: the median height of the garment's pixels in a band ``band_px`` inside its
    line, along its middle 80 %, over the garment's median height (the lower middle value of the
    cloth's pixels); 1 without a height map or where the band holds no cloth; at most ``cap``.

    The band is in pixels because what it must clear is: the step's blur at the outline (the
    sensor's and the depth stage's few pixels) and a hem standing high along the edge. (As a
    fraction of ``max_dx`` instead, 0.03–0.12 of it, the SVM's cross-validated F1 was 0.02–0.07
    lower on 600 training scenes.) The cap keeps the SVM inside the values it was trained on: a
    small flap lies on a garment whose median is one layer, so its axis reads 2–2.5, which few
    training axes do (2 % above 2.0), and the degree-5 polynomial, extrapolating, put such axes
    at P ≈ 0 even with arrows at both ends (capped at 4, one-fold scenes with 0.1–0.25 of the
    garment folded: 39 axes right of 60 against 48 without the feature; capped at 1.5–1.6 the
    cross-validated F1 was also 0.02 higher)."""
    out = np.ones(len(segment))
    if height is None or garment_mask is None or len(segment) == 0:
        return out
    if height.shape != garment_mask.shape:
        raise DepthShapeError(f"height {height.shape} and garment_mask {garment_mask.shape} differ in shape")
    cloth = thinned_at(height, garment_mask)
    cloth = cloth[np.isfinite(cloth)]
    if cloth.size == 0:
        return out
    middle = (cloth.size - 1) // 2
    reference = max(float(np.partition(cloth, middle)[middle]), 1e-4)
    values = _inner_band_heights(height, garment_mask, segment, np.linspace(0.1, 0.9, 24),
                                 np.linspace(*band_px, 8)).reshape(len(segment), -1)
    level = column_nanmedian(values.T)
    has = np.isfinite(values).any(axis=1)
    out[has] = level[has] / reference
    return np.minimum(np.maximum(out, 0.0), cap)


def _double_layer_evenness(height: np.ndarray | None, garment_mask: np.ndarray | None, segment: np.ndarray,
                           band_px: tuple[float, float] = (4.0, 14.0), positions: int = 32, share: float = 0.2) -> np.ndarray:
    """Per candidate: how evenly the cloth just inside it stands, from end to end — the lower
    ``share`` quantile of the heights along it (each position's median over a band ``band_px``
    inside its line, over 3–97 % of its length) over their median, in [0, 1]; 1 without a height
    map or with fewer than five positions on the garment.

    A fold doubles the cloth along all of its length; a run that goes on past the fold's end
    along a straight outline, or a straight side of an unfolded garment partly under a flap, has
    one layer along part of it.
    """
    out = np.ones(len(segment))
    if height is None or garment_mask is None or len(segment) == 0:
        return out
    values = _inner_band_heights(height, garment_mask, segment, np.linspace(0.03, 0.97, positions),
                                 np.linspace(*band_px, 6))
    a, n_t, n_s = values.shape
    with np.errstate(invalid="ignore"):
        per_position = column_nanmedian(values.reshape(a * n_t, n_s).T).reshape(a, n_t)
    # each candidate's lower quantile and median over its finite positions, by one sort (NaN last)
    ordered = np.sort(per_position, axis=1)
    count = np.isfinite(per_position).sum(axis=1)
    rows_a = np.arange(a)
    low = ordered[rows_a, np.maximum(np.floor(share * (count - 1)).astype(int), 0)]
    middle = ordered[rows_a, np.maximum((count - 1) // 2, 0)]
    ok = (count >= 5) & (middle > 0)
    out[ok] = low[ok] / middle[ok]
    return np.clip(out, 0.0, 1.0)


def _beyond_share(edges: Edges, segment: np.ndarray, margin_frac: float = 0.03) -> np.ndarray:
    """Per candidate: the share of points sampled along the outline edges lying on the table side
    of its line (the right of p → q) by more than ``margin_frac·max_dx``."""
    outline = edges.segments[edges.outline]
    if len(outline) == 0:
        return np.zeros(len(segment))
    t = np.linspace(0.0, 1.0, 9)[None, :, None]
    points = (outline[:, :1] * (1 - t) + outline[:, 1:] * t).reshape(-1, 2)  # (M, 2)
    d = segment[:, 1] - segment[:, 0]  # (A, 2)
    norm = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
    rel_x = points[None, :, 0] - segment[:, None, 0, 0]
    rel_y = points[None, :, 1] - segment[:, None, 0, 1]
    beyond = (d[:, None, 0] * rel_y - d[:, None, 1] * rel_x) / norm[:, None]  # > 0: the table side
    return (beyond > margin_frac * edges.max_dx).mean(axis=1)


def segment_hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric Hausdorff distance between two segments ((x1, y1), (x2, y2)), pixels.

    For segments it is reached at an end, so the larger of the four end-to-segment distances.
    """
    # plain floats: NumPy's per-call overhead on 2-vectors cost ~10× the arithmetic (the axis
    # stage and the graph's hypotheses compare candidates pairwise)
    (ax1, ay1), (ax2, ay2) = np.asarray(a, float).tolist()
    (bx1, by1), (bx2, by2) = np.asarray(b, float).tolist()

    def point_to_segment(px, py, x1, y1, x2, y2):
        dx, dy = x2 - x1, y2 - y1
        u = min(max(((px - x1) * dx + (py - y1) * dy) / max(dx * dx + dy * dy, 1e-12), 0.0), 1.0)
        return math.hypot(px - x1 - u * dx, py - y1 - u * dy)

    return max(point_to_segment(ax1, ay1, bx1, by1, bx2, by2), point_to_segment(ax2, ay2, bx1, by1, bx2, by2),
               point_to_segment(bx1, by1, ax1, ay1, ax2, ay2), point_to_segment(bx2, by2, ax1, ay1, ax2, ay2))


# --- the SVM, as plain arrays ----------------------------------------------------------------------

AXIS_MODEL_VERSION = 3  # 3: the scaler's offset (was "mean": a min-max scaler's is its low end)
_SVM_ARRAYS = ("offset", "scale", "support_vectors", "dual_coef", "feature_low", "feature_high")
_SVM_SCALARS = ("intercept", "gamma", "coef0", "degree", "prob_a", "prob_b")


@dataclass(frozen=True, slots=True, eq=False)
class AxisModel:
    """The axis SVM (polynomial kernel, Platt probabilities) as plain arrays: safe to store.

    ``P(axis | x) = 1 / (1 + exp(prob_a · f(z) + prob_b))`` with ``z = (clip(x) - offset) / scale`` and
    ``f(z) = Σ_i dual_coef_i (gamma ⟨sv_i, z⟩ + coef0)^degree + intercept``, the decision value of
    scikit-learn's ``SVC`` for the "axis" class. ``clip`` holds each feature within
    [``feature_low``, ``feature_high``], the range the SVM was trained on (0.5–99.5 % of the
    training candidates): a degree-5 polynomial extrapolates wildly past its data (``H_b`` above
    its training axes' values sent a perfect candidate to P ≈ 0), and another scene or sensor can
    push any feature there. The shipped SVM's scaler maps that range onto [0, 1] (``offset`` =
    ``feature_low``, ``scale`` = ``feature_high - feature_low``), so the polynomial is only ever
    evaluated inside the unit box its support vectors fill.
    """

    offset: np.ndarray
    scale: np.ndarray
    support_vectors: np.ndarray
    dual_coef: np.ndarray
    intercept: float
    gamma: float
    coef0: float
    degree: int
    prob_a: float
    prob_b: float
    feature_low: np.ndarray | None = None
    feature_high: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.offset)
        low = np.full(n, -np.inf) if self.feature_low is None else np.asarray(self.feature_low, float)
        high = np.full(n, np.inf) if self.feature_high is None else np.asarray(self.feature_high, float)
        if low.shape != (n,) or high.shape != (n,) or (low > high).any():
            raise ModelError("the axis SVM's feature range must be one low <= high pair per feature")
        object.__setattr__(self, "feature_low", low)
        object.__setattr__(self, "feature_high", high)

    @classmethod
    def from_sklearn(cls, scaler, calibrated, metadata: dict | None = None, feature_low=None, feature_high=None) -> "AxisModel":
        """Pack a fitted ``MinMaxScaler`` (or ``StandardScaler``) and
        ``CalibratedClassifierCV(SVC(kernel="poly"), method="sigmoid", ensemble=False)`` over the
        classes 0 (edge) and 1 (axis), with the feature range its inputs are clipped to (default:
        none)."""
        inner = calibrated.calibrated_classifiers_
        if len(inner) != 1 or list(calibrated.classes_) != [0, 1]:
            raise ModelError("the axis SVM must be one sigmoid-calibrated SVC over the classes 0 (edge) and 1 (axis)")
        svc, platt = inner[0].estimator, inner[0].calibrators[0]
        if svc.kernel != "poly":
            raise ModelError("the axis SVM must have a polynomial kernel")
        if hasattr(scaler, "min_"):  # MinMaxScaler: z = x · scale_ + min_
            offset, scale = -np.asarray(scaler.min_, float) / scaler.scale_, 1.0 / np.asarray(scaler.scale_, float)
        else:  # StandardScaler: z = (x - mean_) / scale_
            offset, scale = np.asarray(scaler.mean_, float), np.asarray(scaler.scale_, float)
        return cls(
            offset=offset, scale=scale,
            support_vectors=np.asarray(svc.support_vectors_, float), dual_coef=np.asarray(svc.dual_coef_[0], float),
            intercept=float(svc.intercept_[0]), gamma=float(svc._gamma), coef0=float(svc.coef0), degree=int(svc.degree),
            prob_a=float(platt.a_), prob_b=float(platt.b_), feature_low=feature_low, feature_high=feature_high,
            metadata=dict(metadata or {}),
        )

    def decision(self, x: np.ndarray) -> np.ndarray:
        """SVM decision values (> 0: axis) of feature rows ``x`` (n, len(AXIS_FEATURE_NAMES))."""
        x = np.clip(np.asarray(x, float).reshape(-1, len(self.offset)), self.feature_low, self.feature_high)
        z = (x - self.offset) / self.scale
        base = self.gamma * z @ self.support_vectors.T + self.coef0
        kernel = base
        for _ in range(self.degree - 1):  # repeated products: several times faster than ** on floats
            kernel = kernel * base
        return kernel @ self.dual_coef + self.intercept

    def probability(self, x: np.ndarray) -> np.ndarray:
        """Platt probability that each candidate is an axis."""
        f = self.decision(x)
        return 1.0 / (1.0 + np.exp(np.clip(self.prob_a * f + self.prob_b, -500, 500)))

    def _digest(self) -> str:
        return array_digest({k: np.asarray(getattr(self, k), np.float64) for k in _SVM_ARRAYS},
                            {k: getattr(self, k) for k in _SVM_SCALARS})

    def save(self, path: str | Path) -> Path:
        """Write the model as a compressed ``.npz`` of plain arrays (no pickles), atomically."""
        header = {
            "format": "foldsense.AxisModel", "format_version": AXIS_MODEL_VERSION,
            "feature_names": list(AXIS_FEATURE_NAMES), "sha256": self._digest(), "metadata": self.metadata,
            **{k: getattr(self, k) for k in _SVM_SCALARS},
        }
        return write_model(path, header, {k: getattr(self, k) for k in _SVM_ARRAYS})

    @classmethod
    def load(cls, path: str | Path) -> "AxisModel":
        """Read a model written by :meth:`save`; anything else, or a changed file, is a :class:`ModelError`."""
        path = Path(path)
        header, arrays = read_model(path, "foldsense.AxisModel", AXIS_MODEL_VERSION, _SVM_ARRAYS, "axis model")
        arrays = {k: np.asarray(v, float) for k, v in arrays.items()}
        if header.get("feature_names") != list(AXIS_FEATURE_NAMES):
            raise ModelError(f"{path.name} was trained on other features than this foldsense uses")
        n = len(AXIS_FEATURE_NAMES)
        sv = arrays["support_vectors"]
        if sv.ndim != 2 or sv.shape[1] != n or len(arrays["dual_coef"]) != len(sv) or arrays["offset"].shape != (n,):
            raise ModelError(f"{path.name} has arrays of the wrong shape")
        try:
            model = cls(**arrays, **{k: header[k] for k in _SVM_SCALARS}, metadata=header.get("metadata", {}))
        except KeyError as exc:
            raise ModelError(f"{path.name} lacks the SVM's {exc}") from exc
        check_digest(path, model._digest(), header)
        return model

    @classmethod
    def default(cls) -> "AxisModel":
        """The SVM shipped inside the package (``foldsense train --what axis`` reproduces it), read once."""
        return _default_axis_model()


AXIS_MODEL_FILE = "axis_svm.npz"


@functools.lru_cache(maxsize=1)
def _default_axis_model() -> AxisModel:
    return AxisModel.load(shipped_model_path(AXIS_MODEL_FILE, "axis SVM", "foldsense train --what axis"))


# --- selection -------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Axes:
    """The fold axes chosen among the candidates.

    Attributes
    ----------
    chosen : (K,) int64
        Indices into the candidates, most probable first.
    probability : (A,) float64
        The SVM's probability for every candidate.
    candidates : AxisCandidates
    """

    chosen: np.ndarray
    probability: np.ndarray
    candidates: AxisCandidates

    @property
    def segments(self) -> np.ndarray:
        """(K, 2, 2) pixel segments of the chosen axes."""
        return self.candidates.segment[self.chosen]

    def __len__(self) -> int:
        return len(self.chosen)


def select_axes(candidates: AxisCandidates, n_folds: int | None = None, model: AxisModel | None = None) -> Axes:
    """Rank the candidates with the SVM and keep the axes.

    Parameters
    ----------
    candidates : AxisCandidates
    n_folds : int or None
        Known number of folds: the ``n_folds`` most probable candidates; None: every candidate
        the SVM calls an axis (probability above 0.5). Either way a candidate that is another
        reading of a more probable chosen one (:meth:`AxisCandidates.same_axis`) is skipped.
    model : AxisModel, optional
        Defaults to the SVM shipped with the package.
    """
    if n_folds is not None and n_folds < 0:
        raise ValueError(f"n_folds must be None or at least 0, not {n_folds}")
    model = model or AxisModel.default()
    p = model.probability(candidates.features) if len(candidates) else np.zeros(0)
    order = np.argsort(-p, kind="stable")
    if n_folds is None:
        order = order[p[order] > 0.5]
    chosen = list(itertools.islice(candidates.distinct(order), n_folds))  # n_folds None: all of them
    return Axes(np.asarray(chosen, np.int64), p, candidates)


def extend_along_outline(
    height: np.ndarray,
    garment_mask: np.ndarray,
    segment: np.ndarray,
    max_dx: float,
    *,
    ratio: float = 0.75,
    reach_frac: float = 0.4,
    inner_band_px: tuple[float, float] = (3.0, 13.0),
    outer_band_px: tuple[float, float] = (4.0, 10.0),
    max_outer_share: float = 0.8,
    hug_px: float = 2.0,
    hug_gap_frac: float = 0.1,
    window_frac: float = 0.03,
    end_share: float = 0.25,
) -> np.ndarray:
    """Lengthen an axis along its own line as far as the fold continues past its end corners.

    A straight fold is often cut into several outline edges (noise, a small bend, a fragment at
    a corner), and the chosen candidate may cover only some of them. The axis is a stretch of the
    outline where the cloth just inside is the doubled fold: walking out along the axis's line
    from each end, the fold goes on while the band just inside lies on the garment, the line
    still hugs the outline (the garment goes on ``hug_px`` inside it, notches shorter than
    ``hug_gap_frac·max_dx`` bridged: past the fold's end, an outline bending away by a few
    degrees still passes the bands' tests for tens of pixels), the band just
    outside does not, and the inside height (averaged over a ``window_frac·max_dx`` window)
    stays above ``ratio`` times its median over the last ``end_share`` of the axis. Where the
    outline turns away, or the lower layer's single thickness continues the line, that fails.
    The axis is never shortened: heights along one fold vary too much (bulges, hems, pockets) to
    cut it from inside.

    Parameters
    ----------
    height : (H, W) float
        Height above the table (metres), NaN where unknown.
    garment_mask : (H, W) bool
    segment : (2, 2) float
        The axis ((x1, y1), (x2, y2)) in pixels.
    max_dx : float
        The garment's horizontal extent (pixels).
    ratio, reach_frac, inner_band_px, outer_band_px, max_outer_share, hug_px, hug_gap_frac, window_frac, end_share
        The tests above: the inside height's share of the end's; how far out to look (a fraction
        of ``max_dx``); the bands inside and outside the line (pixels from it); the largest
        garment share of the outside band; the hug test's distance inside the line (pixels; 0 =
        off) and the longest gap it bridges (a fraction of ``max_dx``); the averaging window (a fraction of ``max_dx``); the
        part of the axis the reference height comes from.

    Returns
    -------
    (2, 2) float
        The axis, its ends moved out along its line (or as it was).
    """
    p, q = np.asarray(segment, float)
    d = q - p
    length = float(np.hypot(*d))
    if length < 1.0:
        return np.array([p, q])
    u = d / length
    normal = np.array([u[1], -u[0]])
    h_img, w_img = garment_mask.shape

    def garment_at(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x, y = points[..., 0], points[..., 1]
        inside = (x >= 0) & (x <= w_img - 1) & (y >= 0) & (y <= h_img - 1)
        yi, xi = pixel_index(points, garment_mask.shape)
        return yi, xi, inside & garment_mask[yi, xi]

    middle = p + 0.5 * d
    probe = np.arange(3.0, 12.0)[:, None]
    if garment_at(middle + probe * normal)[2].mean() < garment_at(middle - probe * normal)[2].mean():
        normal = -normal  # the garment lies on this side
    extra = reach_frac * max_dx
    s = np.arange(-extra, length + extra + 1e-9, 1.0)
    line = p + s[:, None] * u
    inner = np.linspace(*inner_band_px, 6)
    yi, xi, on = garment_at(line[:, None, :] + inner[None, :, None] * normal)
    values = np.where(on, height[yi, xi], np.nan)
    finite = np.isfinite(values)
    inner_share = on.mean(axis=1)
    # the line hugs the outline: the garment goes on ``hug_px`` inside it, but for short notches
    hug = np.ones(len(s), bool)
    if hug_px > 0:
        bridge = max(1, int(round(hug_gap_frac * max_dx)))
        hug = garment_at(line + hug_px * normal)[2].astype(np.uint8)
        hug = ndimage.minimum_filter1d(ndimage.maximum_filter1d(hug, bridge), bridge).astype(bool)
    outer = np.linspace(*outer_band_px, 4)
    outer_share = garment_at(line[:, None, :] - outer[None, :, None] * normal)[2].mean(axis=1)
    window = max(5, int(round(window_frac * max_dx)) | 1)
    total = ndimage.uniform_filter1d(np.where(finite, values, 0.0).sum(axis=1), window, mode="constant")
    count = ndimage.uniform_filter1d(finite.sum(axis=1).astype(float), window, mode="constant")
    inside_height = np.where(count > 0.5, total / np.maximum(count, 1e-9), 0.0)
    first, last = int(np.searchsorted(s, 0.0)), int(np.searchsorted(s, length)) - 1
    tail = max(3, int(end_share * (last - first + 1)))
    ends = [0.0, length]
    walks = ((0, first, slice(first, first + tail), -1), (1, last, slice(last - tail + 1, last + 1), 1))
    for side, start, reference, step in walks:
        level = float(median(inside_height[reference]))
        if not level > 0:
            continue
        i = start
        while 0 <= i + step < len(s):
            j = i + step
            if inner_share[j] <= 0.5 or not hug[j] or outer_share[j] >= max_outer_share or inside_height[j] < ratio * level:
                break
            i = j
        if i != start:
            ends[side] = float(s[i])
    return np.array([p + ends[0] * u, p + ends[1] * u])


def extend_over_outline_edges(
    edges: Edges,
    segment: np.ndarray,
    *,
    max_angle_deg: float = 10.0,
    offset_frac: float = 0.03,
    gap_frac: float = 0.15,
    ratio: float = 0.75,
) -> np.ndarray:
    """Lengthen an axis over the detected outline edges that continue its line.

    The fold's outline is often found in pieces, and where a piece ends at a short fragment or a
    corner the dictionary misreads, the axis rules stop the candidate's run there: the chosen axis
    then covers part of the fold. Every outline edge lying along the axis's line (within
    ``max_angle_deg`` of its direction, both ends within ``offset_frac·max_dx`` of the line) whose
    near side stands at least ``ratio`` times as high as that of the edges along the axis itself
    (the doubled cloth of a fold goes on; the single layer of the garment's side does not)
    lengthens it, as long as the pieces overlap or leave gaps under ``gap_frac·max_dx``. Unlike
    :func:`extend_along_outline`, this reads the edges, not the height map, so it bridges stretches
    whose height or mask is broken. The axis is never shortened.

    Parameters
    ----------
    edges : Edges
        The edge stage's output (its outline flags, near-side heights and ``max_dx``).
    segment : (2, 2) float
        The axis ((x1, y1), (x2, y2)) in pixels.
    max_angle_deg, offset_frac, gap_frac, ratio
        The tests above.

    Returns
    -------
    (2, 2) float
        The axis, its ends moved out along its line (or as it was).
    """
    p, q = np.asarray(segment, float)
    length = float(np.hypot(*(q - p)))
    outline = np.flatnonzero(edges.outline)
    if length < 1.0 or len(outline) == 0 or not edges.max_dx > 0:
        return np.array([p, q])
    u = (q - p) / length
    normal = np.array([-u[1], u[0]])
    ends = edges.segments[outline] - p  # (M, 2 ends, 2)
    along = ends @ u  # (M, 2): position of each end along the line
    offset = np.abs(ends @ normal).max(axis=1)
    direction = ends[:, 1] - ends[:, 0]
    piece = np.maximum(np.hypot(direction[:, 0], direction[:, 1]), 1e-9)
    aligned = np.abs(direction @ u) / piece >= np.cos(np.radians(max_angle_deg))
    on_line = aligned & (offset < offset_frac * edges.max_dx)
    lo, hi = along.min(axis=1), along.max(axis=1)
    inside = on_line & (hi > 0.0) & (lo < length)
    if not inside.any():
        return np.array([p, q])
    near = edges.near_height[outline]
    reference = float(np.average(near[inside], weights=piece[inside]))
    usable = np.flatnonzero(on_line & (near >= ratio * reference))
    start, end, gap = 0.0, length, gap_frac * edges.max_dx
    changed = True
    while changed:  # a piece reached may bring the next within reach
        changed = False
        for k in usable:
            if hi[k] > end and lo[k] <= end + gap:
                end, changed = float(hi[k]), True
            if lo[k] < start and hi[k] >= start - gap:
                start, changed = float(lo[k]), True
    return np.array([p + start * u, p + end * u])


def lengthen_axis(height: np.ndarray, garment_mask: np.ndarray, edges: Edges, segment: np.ndarray) -> np.ndarray:
    """An axis lengthened where the fold runs on past its run's corners: by the height map's
    doubled cloth along its line (:func:`extend_along_outline`), then over the outline edges
    continuing it (:func:`extend_over_outline_edges`). What :func:`foldsense.analyze` reports.

    Parameters
    ----------
    height : (H, W) float
        Height above the table (metres), NaN where unknown.
    garment_mask : (H, W) bool
    edges : Edges
        The edge stage's output (its outline edges and ``max_dx``).
    segment : (2, 2) float
        The axis ((x1, y1), (x2, y2)) in pixels.

    Returns
    -------
    (2, 2) float
    """
    along = extend_along_outline(height, garment_mask, segment, edges.max_dx)
    return extend_over_outline_edges(edges, along)
