"""Stage 6–7: the depth-first upper-layer search on constructed graphs, and flap polygons to masks."""

from __future__ import annotations

import numpy as np

from foldsense.axis import CORNER_TYPES, Axes, AxisCandidates, CornerReading
from foldsense.dictionary import N_LABELS, JunctionBeliefs, same_layer_positions
from foldsense.edges import Edges
from foldsense.junctions import FEATURE_NAMES, Junctions
from foldsense.layers import edge_labels, flap_polygon, lower_layer, polygon_mask
from foldsense.search import search_upper_layer
from foldsense.types import Label

# the axis p = (0, 100) → q = (100, 100); its left as displayed (y down) is up: the flap is
# the square above it, its outline q → (100, 40) → (0, 40) → p
P, Q, R, S = (0.0, 100.0), (100.0, 100.0), (100.0, 40.0), (0.0, 40.0)
FLAP = [[P, Q], [Q, R], [R, S], [S, P]]  # edges 0 (axis), 1, 2, 3


def _setup(extra_segments=(), extra_pairs=(), triads=(), triad_labels=()):
    segs = np.asarray(FLAP + list(extra_segments), float)
    n = len(segs)
    edges = Edges(segs, np.full(n, 0.01), np.zeros(n), np.full(n, 0.01), np.zeros(n), np.ones(n, bool),
                  np.arange(n), max_dx=200.0)
    corners = np.array([[3, 0], [0, 1]])  # at p (edge 3 → axis) and at q (axis → edge 1)
    pairs = np.array([[0, 1], [1, 2], [2, 3], [3, 0], *extra_pairs], np.int64)
    t = len(triads)
    junctions = Junctions(pairs, corners, np.asarray(triads, np.int64).reshape(-1, 3), np.full(t, -1), np.zeros((t, 2)),
                          np.zeros((t, 3, len(FEATURE_NAMES))))
    proba = np.zeros((t, N_LABELS))
    proba[np.arange(t), list(triad_labels)] = 1.0
    beliefs = JunctionBeliefs(proba, np.asarray(triad_labels, np.int64))
    ell = CORNER_TYPES.index("L")
    reading = CornerReading(np.array([ell, ell]), np.full(2, -1), np.full(2, -1), np.full(2, -1), np.ones(2), np.array([P, Q]))
    cand = AxisCandidates(((0,),), np.array([0]), np.array([1]), np.array([[P, Q]]), np.zeros((1, 7)), reading)
    return edges, junctions, beliefs, Axes(np.array([0]), np.array([0.9]), cand)


def _label_joining(first: int, second: int) -> int:
    """A dictionary target whose same-layer pair is triad positions (first, second)."""
    pos = same_layer_positions(np.arange(N_LABELS))
    return int(np.flatnonzero((pos[:, 0] == first) & (pos[:, 1] == second))[0])


def test_the_flap_of_a_clean_square():
    edges, junctions, beliefs, axes = _setup()
    chain = search_upper_layer(edges, junctions, beliefs, axes)
    assert chain.chain == (1, 2, 3) and chain.axis_edges == (0,)


def test_a_dead_end_is_refuted_and_the_search_backtracks():
    # edge 4 leaves R to the right and ends nowhere; the dictionary prefers it after edge 1
    decoy = [[R, (180.0, 40.0)]]
    triad_label = _label_joining(0, 1)  # triad (1, 4, 2): edges 1 and 4 share a layer
    edges, junctions, beliefs, axes = _setup(decoy, extra_pairs=[[1, 4]], triads=[[1, 4, 2]], triad_labels=[triad_label])
    chain = search_upper_layer(edges, junctions, beliefs, axes)
    assert chain.chain == (1, 2, 3)
    assert chain.expansions > 3  # the decoy was tried first


def test_a_self_intersecting_path_is_refuted():
    # edge 4 runs from R down across the axis and back up to S: a loop through the axis
    loop = [[R, (50.0, 160.0)], [(50.0, 160.0), S]]
    triad_label = _label_joining(0, 1)
    edges, junctions, beliefs, axes = _setup(loop, extra_pairs=[[1, 4], [4, 5], [5, 3]], triads=[[1, 4, 2]],
                                             triad_labels=[triad_label])
    chain = search_upper_layer(edges, junctions, beliefs, axes)
    assert chain.chain == (1, 2, 3)


def test_no_path_gives_an_empty_chain():
    edges, junctions, beliefs, axes = _setup()
    cut = Junctions(junctions.pairs[:1], junctions.corners, junctions.triads, junctions.triad_corner,
                    junctions.centre, junctions.features)  # only axis → edge 1
    far = Edges(edges.segments + np.array([[[0, 0], [0, 0]], [[0, 0], [0, 0]], [[0, 0], [0, 0]], [[0, -90], [0, 0]]]),
                edges.near_height, edges.far_height, edges.near_height_masked, edges.far_height_masked,
                edges.outline, edges.cluster, edges.max_dx)
    chain = search_upper_layer(far, cut, beliefs, axes)
    assert not chain.found and chain.chain == ()


def test_polygon_closure_to_masks():
    edges, junctions, beliefs, axes = _setup()
    chain = search_upper_layer(edges, junctions, beliefs, axes)
    polygon = flap_polygon(chain.axis_segment, chain.chain, edges.segments)
    assert polygon.shape == (8, 2)
    garment = np.zeros((200, 200), bool)
    garment[40:161, 0:101] = True  # the flap's square and the lower layer below the axis
    flap = polygon_mask(polygon, garment.shape, garment)
    assert abs(int(flap.sum()) - 101 * 61) <= 2 * 101  # 100 × 60 px, give or take the border rows
    assert flap[70, 50] and not flap[130, 50]
    lower = lower_layer(garment, [flap])
    assert not (lower & flap).any() and ((lower | flap) == garment).all()
    labels = edge_labels(4, edges.outline, [chain.axis_edges], [chain.chain])
    assert labels.tolist() == [Label.AXIS, Label.UPPER, Label.UPPER, Label.UPPER]
    assert flap_polygon(chain.axis_segment, (), edges.segments).shape == (0, 2)
