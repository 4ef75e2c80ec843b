"""Stage 6–7: the depth-first upper-layer search on constructed graphs, flap polygons to masks, and
the flap read from the height map."""

from __future__ import annotations

import numpy as np
import pytest

from foldsense.axis import CORNER_TYPES, Axes, AxisCandidates, CornerReading
from foldsense.dictionary import N_LABELS, JunctionBeliefs, same_layer_positions
from foldsense.edges import Edges
from foldsense.junctions import FEATURE_NAMES, Junctions
from foldsense.layers import (
    chain_flap,
    double_layer_flap,
    edge_labels,
    edges_along,
    flap_polygon,
    flap_table_parts,
    lower_layer,
    mask_polygon,
    mirror_symmetry,
    nearer_to_axis,
    polygon_mask,
    reconcile_flap,
    snap_to_steps,
    unfolded_garment,
)
from foldsense.search import SearchParams, chain_score, layer_affinity, search_upper_layer
from foldsense.types import Label

from .conftest import one_layer_with_flap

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


def test_a_closed_chain_gives_the_flap_snapped_onto_its_height_step():
    edges, junctions, beliefs, axes = _setup()
    chain = search_upper_layer(edges, junctions, beliefs, axes)
    # the flap's cloth ends 3 px beyond the detected top edge (y = 40) and lies on the lower layer
    # below the axis (y = 100)
    flap_box = (slice(37, 101), slice(0, 101))
    height, garment = one_layer_with_flap((200, 200), (slice(37, 161), slice(0, 101)), flap_box)
    polygon, flap = chain_flap(chain.axis_segment, chain.chain, edges.segments, height, garment)
    assert polygon.shape == (8, 2)
    raw = polygon_mask(polygon, garment.shape, garment)
    assert not raw[37:40].any()  # the polygon through the edges stops short of the step
    truth = np.zeros_like(garment)
    truth[flap_box] = True
    assert (flap & truth).sum() / (flap | truth).sum() > 0.98
    assert not (flap & ~garment).any()


def test_with_several_closures_the_best_scoring_chain_wins_over_the_first_found():
    # edge 4 runs 10 px above the flap's top edge 2, leaving 10 px gaps at both ends; the
    # dictionary slightly prefers it after edge 1 (0.6 against 0.4), so it is found first
    detour = [[(100.0, 30.0), (0.0, 30.0)]]
    edges, junctions, _, axes = _setup(detour, extra_pairs=[[1, 4], [4, 3]], triads=[[1, 4, 2]], triad_labels=[0])
    proba = np.zeros((1, N_LABELS))
    proba[0, _label_joining(0, 1)] = 0.6  # edges 1 and 4 share a layer
    proba[0, _label_joining(0, 2)] = 0.4  # edges 1 and 2 share a layer
    beliefs = JunctionBeliefs(proba, np.array([_label_joining(0, 1)]))
    first = search_upper_layer(edges, junctions, beliefs, axes, params=SearchParams(closures=1))
    best = search_upper_layer(edges, junctions, beliefs, axes, params=SearchParams(closures=10))
    assert first.chain == (1, 4, 3)
    assert best.chain == (1, 2, 3)
    affinity = layer_affinity(junctions, beliefs)
    scores = [chain_score(c, best.axis_segment, edges.segments, affinity, edges.max_dx, 8.0) for c in ((1, 4, 3), (1, 2, 3))]
    assert scores[0] == pytest.approx(np.log(0.6) + np.log(0.5) - 8.0 * 20.0 / 200.0)
    assert scores[1] == pytest.approx(np.log(0.4) + np.log(0.5))


def _folded_rectangle(rng, thickness=0.004, noise=0.0005):
    """A 160 × 100 px garment one layer high, its left half's lower 60 rows doubled (the flap
    folded over the bottom axis y = 120, x 20 → 100), and a doubled pocket not touching it."""
    height = rng.normal(0.0, noise, (160, 220)).astype(np.float32)
    garment = np.zeros(height.shape, bool)
    garment[20:121, 20:181] = True
    height[garment] += thickness
    flap = np.zeros_like(garment)
    flap[60:121, 20:101] = True
    height[flap] += thickness
    height[30:51, 140:171] += thickness  # the pocket
    return height, garment, flap


def test_the_double_layer_attached_to_the_axis_is_the_flap():
    height, garment, flap = _folded_rectangle(np.random.default_rng(3))
    found = double_layer_flap(height, garment, np.array([[20.0, 120.0], [100.0, 120.0]]))
    iou = (found & flap).sum() / (found | flap).sum()
    assert iou > 0.85  # the smoothing rounds the flap's corners off ...
    snapped = snap_to_steps(found, height, garment)  # ... and analyze puts them back on the steps
    assert (snapped & flap).sum() / (snapped | flap).sum() > 0.98
    assert not found[30:51, 140:171].any()  # the pocket is double too, but not attached
    # the axis's direction does not matter, nor do missing readings
    height[70:75, 50:55] = np.nan
    again = double_layer_flap(height, garment, np.array([[100.0, 120.0], [20.0, 120.0]]))
    assert (again & flap).sum() / (again | flap).sum() > 0.85
    assert np.array_equal(again, double_layer_flap(height, garment, np.array([[20.0, 120.0], [100.0, 120.0]])))
    polygon = mask_polygon(snapped)
    assert polygon.shape[1] == 2 and 4 <= len(polygon) <= 12
    assert abs(polygon[:, 0].min() - 20) <= 2 and abs(polygon[:, 1].min() - 60) <= 3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_watershed_moves_a_double_layer_cut_short_by_a_slope_onto_the_flap_s_rim(seed):
    # one 2 mm layer, the flap a second one; the whole garment sinks by 0.02 mm a pixel away from
    # the axis (the relief the band and warp removal leave): the flap's far part stands no higher
    # than the single layer beside the axis, so levels cut it, but its rim is one step everywhere
    rng = np.random.default_rng(seed)
    height = rng.normal(0.0, 0.0004, (160, 220)).astype(np.float32)
    garment = np.zeros(height.shape, bool)
    garment[20:121, 20:181] = True
    flap = np.zeros_like(garment)
    flap[50:121, 20:101] = True
    rows = np.broadcast_to(np.arange(160, dtype=np.float32)[:, None], height.shape)
    height[garment] += 0.002 - 2e-5 * (120 - rows[garment])
    height[flap] += 0.002
    axis = np.array([[20.0, 120.0], [100.0, 120.0]])
    levels = snap_to_steps(double_layer_flap(height, garment, axis, watershed=False), height, garment)
    moved = snap_to_steps(double_layer_flap(height, garment, axis), height, garment)

    def iou(mask):
        return (mask & flap).sum() / (mask | flap).sum()

    assert iou(levels) < 0.9 and iou(moved) > 0.98


def test_no_double_layer_gives_an_empty_flap():
    rng = np.random.default_rng(4)
    height = rng.normal(0.0, 0.0005, (160, 220)).astype(np.float32)
    garment = np.zeros(height.shape, bool)
    garment[20:121, 20:181] = True
    height[garment] += 0.004  # one layer everywhere: the band inside the axis is the garment itself
    found = double_layer_flap(height, garment, np.array([[20.0, 120.0], [100.0, 120.0]]))
    # the band is one layer high, so the whole (one-layer) garment on the axis's side is "double"
    # but its rim, which the smoothing pulls toward the table: the height alone cannot tell
    assert found.sum() >= 0.85 * garment.sum()
    assert found[40:101, 40:161].all()
    away = double_layer_flap(height, garment, np.array([[20.0, 150.0], [100.0, 150.0]]))  # no garment by the axis
    assert not away.any() and mask_polygon(away).shape == (0, 2)


def test_a_chain_flap_that_disagrees_with_the_double_layer_is_cut_to_it():
    height, garment, flap = _folded_rectangle(np.random.default_rng(5))
    double = snap_to_steps(double_layer_flap(height, garment, np.array([[20.0, 120.0], [100.0, 120.0]])), height, garment)
    # a chain that closed the flap right stands as it is, pixel for pixel
    right = flap.copy()
    right[60:63, 20:101] = False  # a polygon a few pixels short of the step
    assert np.array_equal(reconcile_flap(right, double), right)
    # a chain that walked on around the single-layer cloth to the right: cut back to the flap
    walked = np.zeros_like(garment)
    walked[60:121, 20:141] = True
    assert (walked & flap).sum() / (walked | flap).sum() < 0.7
    cut = reconcile_flap(walked, double)
    assert (cut & flap).sum() / (cut | flap).sum() > 0.95
    assert not (cut & ~walked).any()  # only ever what the chain's flap holds
    # no double layer by the axis: nothing to check against
    none = np.zeros_like(garment)
    assert np.array_equal(reconcile_flap(walked, none), walked)
    with pytest.raises(ValueError, match="shape"):
        reconcile_flap(walked, none[:-1])


def test_edges_along_a_mask_rim():
    mask = np.zeros((100, 100), bool)
    mask[20:61, 20:61] = True
    segments = np.array([[[20, 20], [60, 20]], [[60, 60], [60, 20]], [[30, 40], [50, 40]], [[20, 80], [60, 80]]], float)
    assert edges_along(mask, segments) == (0, 1)
    assert edges_along(np.zeros_like(mask), segments) == ()
    # 2 px outside the rim is within the 3 px tolerance, 5 px is not (the distances are read on
    # the mask's box grown past the tolerance); a mask on the image's border and a segment's end
    # beyond the image (clamped to it)
    near = np.array([[[18, 25], [18, 55]], [[15, 25], [15, 55]]], float)
    assert edges_along(mask, near) == (0,)
    border = np.zeros((100, 100), bool)
    border[0:40, 0:40] = True
    along = np.array([[[39, 0], [39, 39]], [[-5, 39], [39, 39]], [[70, 70], [90, 90]]], float)
    assert edges_along(border, along) == (0, 1)


def test_a_flap_boundary_moves_onto_its_height_step_and_nowhere_else():
    # one 3 mm layer; a 6 mm flap over it on rows 100-199, columns 100-299; the mask given is the
    # flap shrunk by 3 px on every side (a polygon through edges found inside the step)
    height, garment = one_layer_with_flap((300, 400), np.s_[50:250, 50:350], np.s_[100:200, 100:300])
    truth = np.zeros_like(garment)
    truth[100:200, 100:300] = True
    shrunk = np.zeros_like(garment)
    shrunk[103:197, 103:297] = True

    def iou(a, b):
        return (a & b).sum() / (a | b).sum()

    snapped = snap_to_steps(shrunk, height, garment)
    assert iou(shrunk, truth) < 0.95
    assert iou(snapped, truth) > 0.98
    # a boundary drawn across flat cloth (no step) stays where it is
    flat = np.zeros_like(garment)
    flat[60:90, 60:200] = True  # on the single layer only
    assert iou(snap_to_steps(flat, height, garment), flat) > 0.97
    assert not snap_to_steps(np.zeros_like(garment), height, garment).any()


def test_a_double_layer_is_split_between_two_axes_by_nearness():
    mask = np.zeros((100, 200), bool)
    mask[20:81, 10:191] = True  # two flaps' double layers touching along x = 100
    left = np.array([[10.0, 80.0], [10.0, 20.0]])  # each flap's axis at an end of the region
    right = np.array([[190.0, 20.0], [190.0, 80.0]])
    own = nearer_to_axis(mask, [left, right], 0)
    other = nearer_to_axis(mask, [left, right], 1)
    assert own[:, :100].sum() == mask[:, :100].sum() and not own[:, 101:].any()
    assert not (own & other)[:, :100].any() and (own | other).sum() == mask.sum()
    assert np.array_equal(nearer_to_axis(mask, [left], 0), mask)  # one axis: nothing to split
    # with the axes' own double layers: only a pixel the other one also holds can be lost to it
    claim = np.zeros_like(mask)
    claim[20:81, 150:191] = True  # the right axis's double layer holds only its own end
    kept = nearer_to_axis(mask, [left, right], 0, [mask, claim])
    assert np.array_equal(kept, mask & ~claim)


def _folded(outline, a, b, shape=(360, 480)):
    """A flat garment ``outline`` (pixels) folded along the line a → b, its smaller side turned over:
    (garment mask, double layer, flap, lower layer) as the camera sees them from straight above."""
    import cv2
    from shapely.affinity import affine_transform
    from shapely.geometry import LineString, Polygon
    from shapely.ops import split

    a, b = np.asarray(a, float), np.asarray(b, float)
    d = (b - a) / np.linalg.norm(b - a)
    stay, moved = sorted(split(Polygon(outline), LineString([a - 1000 * d, a + 1000 * d])).geoms, key=lambda g: -g.area)
    r = np.array([[d[0] ** 2 - d[1] ** 2, 2 * d[0] * d[1]], [2 * d[0] * d[1], d[1] ** 2 - d[0] ** 2]])
    t = a - r @ a
    turned = affine_transform(moved, [r[0, 0], r[0, 1], r[1, 0], r[1, 1], t[0], t[1]])

    def raster(g):
        m = np.zeros(shape, np.uint8)
        cv2.fillPoly(m, [np.round(np.asarray(g.exterior.coords)).astype(np.int32)], 1)
        return m.astype(bool)

    lower, flap = raster(stay), raster(turned)
    return lower | flap, lower & flap, flap, lower


def _iou(a, b):
    return (a & b).sum() / (a | b).sum()


def test_mirror_symmetry_of_symmetric_and_lopsided_regions():
    rect = np.zeros((200, 300), bool)
    rect[50:150, 40:260] = True
    assert mirror_symmetry(rect) > 0.99
    ell = rect.copy()
    ell[50:110, 120:260] = False  # an L: symmetric about no axis
    assert mirror_symmetry(ell) < 0.75
    assert mirror_symmetry(np.zeros((10, 10), bool)) == 0.0


def test_the_unfolded_garment_is_the_lower_layer_and_the_flap_turned_back():
    towel = [(60, 80), (400, 80), (400, 260), (60, 260)]
    garment, double, flap, lower = _folded(towel, (300, 60), (330, 300))
    unfolded = unfolded_garment(lower, flap, np.array([[300.0, 60.0], [330.0, 300.0]]))
    assert abs(int(unfolded.sum()) - 340 * 180) < 0.02 * 340 * 180  # the towel's area
    assert mirror_symmetry(unfolded) > 0.97


def test_a_flap_reaching_onto_the_table_gets_its_part_there():
    # a towel folded along an oblique line: 13 % of the flap lies past the lower layer on the
    # table, one layer high like the lower layer's bare part; read as the double layer, the flap
    # misses it, and the towel unfolds lopsided until that part is the flap's
    towel = [(60, 80), (400, 80), (400, 260), (60, 260)]
    axis = np.array([[250.0, 60.0], [330.0, 300.0]])
    garment, double, flap, _ = _folded(towel, *axis)
    assert (flap & ~double).sum() > 0.1 * flap.sum()
    parts = flap_table_parts(garment, double, axis)
    assert _iou(double | parts, flap) > 0.98 and _iou(double, flap) < 0.9
    # turning over the lower layer's bare part instead unfolds into the towel's mirror image, as
    # symmetric; but then the flap would be most of the garment
    assert not (parts & ~flap).any()


def test_a_flap_lying_wholly_on_the_lower_layer_gets_nothing():
    towel = [(60, 80), (400, 80), (400, 260), (60, 260)]
    axis = np.array([[320.0, 60.0], [340.0, 300.0]])
    garment, double, flap, _ = _folded(towel, *axis)
    assert _iou(double, flap) > 0.97
    assert not flap_table_parts(garment, double, axis).any()


def test_flap_table_parts_on_the_table_plane_of_a_tilted_camera():
    # the same fold seen by a camera tilted 10 degrees about the image's x axis: symmetry and the
    # turning back are measured on the table plane, where the towel is a rectangle again
    from foldsense.types import KINECT, TablePlane

    towel = [(60, 80), (400, 80), (400, 260), (60, 260)]
    axis = np.array([[250.0, 60.0], [330.0, 300.0]])
    garment, double, flap, _ = _folded(towel, *axis)
    tilt = np.deg2rad(10.0)
    normal = np.array([0.0, np.sin(tilt), np.cos(tilt)])  # n·X = d, seen from 0.8 m
    n_over_d = normal / 0.8
    b = n_over_d[1] / KINECT.fy
    a_ = n_over_d[0] / KINECT.fx
    c = n_over_d[2] - a_ * KINECT.cx - b * KINECT.cy
    table = TablePlane(a_, b, c)
    assert table.tilt_deg() == pytest.approx(10.0, abs=0.01)
    # the masks drawn above are the table plane's own picture: map them into the tilted camera
    import cv2

    from foldsense.layers import _table_grid

    box = (slice(0, 360), slice(0, 480))
    to_table, size = _table_grid(table, KINECT, box, 1)
    to_image = np.linalg.inv(to_table)

    def seen(mask):
        return cv2.warpPerspective(mask.astype(np.float32), to_image, (480, 360)) > 0.5

    # place the flat picture on the table grid (1 px a cell) and look at it through the camera
    g, d, f = seen(garment), seen(double), seen(flap)
    axis_seen = cv2.perspectiveTransform(axis.reshape(1, 2, 2), to_image)[0]
    parts = flap_table_parts(g, d, axis_seen, table=table, intrinsics=KINECT)
    assert _iou(d | parts, f) > 0.95 and _iou(d, f) < 0.9
