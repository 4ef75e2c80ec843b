"""Stage 6 (baseline): the upper layer by depth-first search over edges (paper, Sect. 5.2).

The search is the tuple ⟨E, A, T⟩ of the paper:

* **state space E**: every detected edge except the axis's;
* **start and goal**: from the junctions at the axis's ends. Edges are oriented with their higher
  side on the left, so the flap's outline runs on from the axis's end q and comes back to its start
  p. At an arrow the start (at q) and the goal (at p) are the edges its reading names as the
  flap's; at an L (or a bare corner, or a gap in the outline) the outline edge that is not the
  axis's;
* **actions A**: the junction criteria — from edge i to every edge j whose start lies within
  ``λ·max_dx`` of i's end (:attr:`Junctions.pairs`); where there is none (a gap in the detected
  outline), the few edges starting nearest i's end within ``bridge_frac·max_dx``;
* **transition T**: the most probable junction: each action is scored by the dictionary's
  probability that i and j share a layer in a triad holding both (0.5 where no triad does), and
  actions are tried best first;
* **search**: depth first. A path that cannot be extended (a dead end) or whose polygon with the
  axis intersects itself is refuted, and the search returns to the last branch and takes its next
  action, never the refuted edge again on that branch. Three additions to the paper: a closed
  polygon covering (almost) the whole garment is refuted too; when the named start leads
  nowhere the other edges leaving the axis's end are tried; and the search goes on after the
  first closed chain, keeping the best of the first few by :func:`chain_score` (the most
  probable transitions with the smallest gaps) rather than the first found.

The found chain plus the axis closes the flap's polygon (:mod:`foldsense.layers`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .axis import Axes, CORNER_TYPES
from .dictionary import JunctionBeliefs, same_layer_positions
from .edges import Edges
from .junctions import Junctions, end_to_start_gaps

__all__ = ["FlapChain", "SearchParams", "chain_score", "layer_affinity", "search_upper_layer", "upper_layer_ends"]


@dataclass(frozen=True, slots=True)
class SearchParams:
    """Limits of the depth-first search.

    Attributes
    ----------
    max_edges : int
        Longest chain of upper-layer edges.
    max_expansions : int
        Edges the search may push before it gives up (a frame is never allowed to hang). On 150
        one-fold training scenes (seeds 400,000–400,149) 2,000 gave the same axes and flaps as
        5,000 with either method, while noisy frames that close no chain spent seconds on 5,000
        (a search that found a chain pushed 45 edges at the median, 425 at the 90th percentile).
    close_frac : float
        The chain may also close on an edge whose end lies within this fraction of ``max_dx`` of
        the axis's start, when the goal edge itself is missed.
    bridge_frac : float
        An edge with no junction action (a gap wider than ``λ·max_dx`` in the detected outline)
        takes as actions the edges starting within this fraction of ``max_dx`` of its end,
        nearest first (at most ``bridge_options``).
    bridge_options : int
    start_frac : float
        Besides the start edge the axis-end junction names, the search may start on any edge
        beginning within this fraction of ``max_dx`` of the axis's end (nearest first), when
        the named start leads nowhere.
    max_flap_fraction : float
        A closed chain whose polygon covers more than this fraction of the garment is refuted:
        something of the lower layer stays visible (it is the walk around the whole outline that
        a wrong start at an L corner makes).
    closures : int
        Closed chains to collect before choosing (1: the first found, as in the paper). With
        more, the search goes on after a closure and keeps the chain of best
        :func:`chain_score` (on 58 one-fold training scenes, 10 gave 29 right flaps where 1 gave 26).
    gap_weight : float
        Weight of the chain's summed gaps (over ``max_dx``) in :func:`chain_score`.
    open_close_frac : float
        ``close_frac`` where the axis's start has no goal edge (an open end at a gap in the
        detected outline).
    """

    max_edges: int = 40
    max_expansions: int = 2000
    close_frac: float = 0.05
    bridge_frac: float = 0.15
    bridge_options: int = 3
    start_frac: float = 0.1
    max_flap_fraction: float = 0.95
    closures: int = 10
    gap_weight: float = 8.0
    open_close_frac: float = 0.12


@dataclass(frozen=True, slots=True)
class FlapChain:
    """The upper layer of one axis, as found by the search.

    Attributes
    ----------
    axis_edges : tuple of int
        The axis's outline edges, in outline order.
    axis_segment : (2, 2) float64
        The axis from its start p to its end q (pixels).
    chain : tuple of int
        The flap's edges from the axis's end back to its start; empty when the search failed.
    expansions : int
        Edges the search pushed.
    alternatives : tuple of (float, tuple)
        Every closed chain the search collected with its :func:`chain_score`, best first
        (``chain`` is the first's).
    """

    axis_edges: tuple
    axis_segment: np.ndarray
    chain: tuple
    expansions: int
    alternatives: tuple = ()

    @property
    def found(self) -> bool:
        return len(self.chain) > 0


def layer_affinity(junctions: Junctions, beliefs: JunctionBeliefs) -> dict[tuple[int, int], float]:
    """For every pair of edges held by a triad: the probability that they share a layer.

    Summed over the dictionary's targets whose same-layer positions are the pair's (the forest's
    "none" puts its mass nowhere); where several triads hold one pair, the largest.
    """
    out: dict[tuple[int, int], float] = {}
    if len(junctions.triads) == 0:
        return out
    pos = same_layer_positions(np.arange(beliefs.proba.shape[1]))  # (L, 2) positions in the ordering-0 frame
    position_pairs = ((0, 1), (0, 2), (1, 2))
    # P(the triad's edges at positions a, b share a layer), every triad at once: (T, 3)
    shared = np.stack([beliefs.proba[:, (pos[:, 0] == a) & (pos[:, 1] == b)].sum(axis=1) for a, b in position_pairs], axis=1)
    for tri, row in zip(junctions.triads.tolist(), shared.tolist(), strict=True):
        for (a, b), p in zip(position_pairs, row, strict=True):
            key = (min(tri[a], tri[b]), max(tri[a], tri[b]))
            out[key] = max(out.get(key, 0.0), p)
    return out


def upper_layer_ends(axes: Axes, k: int, junctions: Junctions) -> tuple[int, int]:
    """Start and goal edges of the search for the chosen axis ``k`` (-1 where none is known)."""
    cand = axes.candidates
    i = int(axes.chosen[k])
    reading = cand.corners
    arrow = CORNER_TYPES.index("arrow")

    def end_edge(c: int, outline_edge: int) -> int:
        if c < 0:
            return -1
        if reading.kind[c] == arrow:
            return int(reading.upper_edge[c])
        return outline_edge

    e_corner, s_corner = int(cand.end_corner[i]), int(cand.start_corner[i])
    start = end_edge(e_corner, int(junctions.corners[e_corner, 1]) if e_corner >= 0 else -1)
    goal = end_edge(s_corner, int(junctions.corners[s_corner, 0]) if s_corner >= 0 else -1)
    return start, goal


def _crosses_path(points: list, new_pts: list, tol_px: float = 3.0) -> bool:
    """Whether the polyline ``points`` extended by ``new_pts`` intersects itself.

    Each new piece is tested against every older, non-adjacent piece; two pieces cross when they
    meet more than ``tol_px`` from all four of their ends (detected ends meeting at a junction
    overshoot each other by a pixel or two; such touches are no self-intersection). Plain float
    arithmetic: a chain holds at most a few dozen points, where NumPy's per-call overhead cost
    4-12x more (the search calls this for every edge it pushes).
    """
    full = [(float(x), float(y)) for x, y in points] + [(float(x), float(y)) for x, y in new_pts]
    for k in range(max(len(points) - 1, 2), len(full) - 1):
        p1x, p1y = full[k]
        r0, r1 = full[k + 1][0] - p1x, full[k + 1][1] - p1y
        et = tol_px / max(math.hypot(r0, r1), 1e-9)
        for m in range(k - 1):  # the older pieces m = 0 … k-2
            q1x, q1y = full[m]
            d0, d1 = full[m + 1][0] - q1x, full[m + 1][1] - q1y
            denom = r0 * d1 - r1 * d0
            if abs(denom) < 1e-12:
                continue
            w0, w1 = q1x - p1x, q1y - p1y
            t = (w0 * d1 - w1 * d0) / denom
            if not et < t < 1 - et:
                continue
            u = (w0 * r1 - w1 * r0) / denom
            eu = tol_px / max(math.hypot(d0, d1), 1e-9)
            if eu < u < 1 - eu:
                return True
    return False


def search_upper_layer(
    edges: Edges,
    junctions: Junctions,
    beliefs: JunctionBeliefs,
    axes: Axes,
    k: int = 0,
    params: SearchParams = SearchParams(),
    affinity: dict | None = None,
    garment_area_px: float | None = None,
    allowed: set | None = None,
) -> FlapChain:
    """Depth-first search for the flap of chosen axis ``k``.

    Parameters
    ----------
    edges, junctions, beliefs
        The low-level stages' outputs.
    axes : Axes
        The axis stage's output; ``k`` indexes ``axes.chosen``.
    params : SearchParams
    affinity : dict, optional
        :func:`layer_affinity`, when already computed for the frame.
    garment_area_px : float, optional
        The garment's area (pixels), for ``params.max_flap_fraction``; no limit when None.
    allowed : set of int, optional
        Only these edges may be on the chain (the factor graph's upper edges); all when None.

    Returns
    -------
    FlapChain
        With an empty ``chain`` when no path joins the axis's ends.
    """
    cand = axes.candidates
    axis_edges = tuple(cand.edges[int(axes.chosen[k])])
    segment = np.asarray(cand.segment[int(axes.chosen[k])], float)
    start, goal = upper_layer_ends(axes, k, junctions)
    affinity = layer_affinity(junctions, beliefs) if affinity is None else affinity
    succ: dict[int, list[int]] = {}
    for i, j in junctions.pairs.tolist():
        succ.setdefault(i, []).append(j)
    banned = set(axis_edges)
    if allowed is not None:
        banned |= set(range(len(edges))) - set(allowed)
    seg = edges.segments
    p_axis, q_axis = segment[0], segment[1]
    close = params.close_frac * edges.max_dx

    if goal < 0:
        close = params.open_close_frac * edges.max_dx

    end_to_axis_start = np.hypot(*(seg[:, 1] - p_axis).T) if len(seg) else np.zeros(0)

    def closes(i: int) -> bool:
        return i == goal or end_to_axis_start[i] < close

    gap = end_to_start_gaps(edges)
    bridge = params.bridge_frac * edges.max_dx

    def ranked(i: int, path: set) -> list[int]:
        options = [j for j in succ.get(i, []) if j not in banned and j not in path]
        score = {j: affinity.get((min(i, j), max(i, j)), 0.5) for j in options}
        if options:
            return sorted(options, key=lambda j: -score[j])
        # no junction action: the nearest starts across a gap in the detected outline
        near = [int(j) for j in np.argsort(gap[i]) if gap[i, j] < bridge and j not in banned and j not in path]
        return near[: params.bridge_options]

    # starts: the named edge, then the other edges leaving the axis's end, nearest first
    from_q = np.hypot(*(seg[:, 0] - q_axis).T)
    others = [int(j) for j in np.argsort(from_q, kind="stable")
              if from_q[j] < params.start_frac * edges.max_dx and j not in banned and j != start]
    first = ([start] if start >= 0 and start not in banned else []) + others
    max_area = np.inf if garment_area_px is None else params.max_flap_fraction * garment_area_px

    def acceptable(points: list) -> bool:
        if _crosses_path(points, [tuple(p_axis)]):
            return False
        xy = np.asarray(points)
        area = 0.5 * abs(float(np.dot(xy[:, 0], np.roll(xy[:, 1], -1)) - np.dot(xy[:, 1], np.roll(xy[:, 0], -1))))
        return area <= max_area

    expansions = 0
    found: list[tuple[float, tuple]] = []
    for s in first:
        # stack of (path, points, remaining options at the last edge)
        path = [s]
        points = [tuple(p_axis), tuple(q_axis), tuple(seg[s, 0]), tuple(seg[s, 1])]
        if _crosses_path(points[:2], points[2:]):
            continue
        stack = [ranked(s, set(path))]
        expansions += 1
        while path and expansions < params.max_expansions and len(found) < params.closures:
            if closes(path[-1]) and acceptable(points):
                found.append((chain_score(tuple(path), segment, seg, affinity, edges.max_dx, params.gap_weight), tuple(path)))
                if len(found) >= params.closures:
                    break
                stack[-1] = []  # collected: look for other chains
            if closes(path[-1]) and path[-1] == goal:
                stack[-1] = []  # the goal closes a polygon the flap cannot be: refute it
            if len(path) >= params.max_edges or not stack[-1]:
                path.pop()  # dead end: refute the last edge and return to the previous branch
                stack.pop()
                del points[-2:]
                continue
            j = stack[-1].pop(0)
            new = [tuple(seg[j, 0]), tuple(seg[j, 1])]
            expansions += 1
            if _crosses_path(points, new):
                continue  # a self-intersecting path is refuted like a dead end
            path.append(j)
            points.extend(new)
            stack.append(ranked(j, set(path)))
        if found:
            break  # chains from the named start (or the nearest other start) are preferred
    if found:
        ranked_chains = tuple(sorted(found, key=lambda f: -f[0]))
        return FlapChain(axis_edges, segment, ranked_chains[0][1], expansions, ranked_chains)
    return FlapChain(axis_edges, segment, (), expansions)


def chain_score(chain: tuple, axis_segment: np.ndarray, segments: np.ndarray, affinity: dict, max_dx: float,
                gap_weight: float) -> float:
    """Log-score of a closed flap chain: its transitions' summed log same-layer probability
    (0.5 where no triad holds the pair) minus ``gap_weight`` × its summed gaps over ``max_dx``
    (from the axis's end q to the first edge, between edges, from the last edge to p)."""
    ends = np.vstack([axis_segment[1], segments[list(chain)].reshape(-1, 2), axis_segment[0]])
    gaps = np.hypot(*(ends[1::2] - ends[0::2]).T).sum()  # q → first start, each end → next start, last end → p
    log_p = sum(np.log(max(affinity.get((min(i, j), max(i, j)), 0.5), 1e-6)) for i, j in zip(chain[:-1], chain[1:]))
    return float(log_p - gap_weight * gaps / max(max_dx, 1e-9))
