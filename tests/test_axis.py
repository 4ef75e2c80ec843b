"""Stage 5: axis candidates by the rules, on constructed outlines, and the SVM's file format."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.calibration import CalibratedClassifierCV
from sklearn.preprocessing import MinMaxScaler, StandardScaler
from sklearn.svm import SVC

from foldsense import DepthShapeError, ModelError
from foldsense.axis import (
    AXIS_FEATURE_NAMES,
    CORNER_TYPES,
    AxisModel,
    _double_layer_ratio,
    _outline_bridges,
    axis_candidates,
    extend_along_outline,
    extend_over_outline_edges,
    segment_hausdorff,
    select_axes,
)
from foldsense.dictionary import JUNCTION_CLASSES, N_LABELS, JunctionBeliefs, ordering_label
from foldsense.edges import Edges
from foldsense.junctions import FEATURE_NAMES, Junctions

from .conftest import one_layer_with_flap


def _edges(segments, outline, near=None) -> Edges:
    segs = np.asarray(segments, float)
    n = len(segs)
    near = np.full(n, 0.006) if near is None else np.asarray(near, float)
    return Edges(segs, near, np.zeros(n), near, np.zeros(n), np.asarray(outline, bool), np.arange(n), max_dx=100.0)


def _junctions(corners, triads=(), triad_corner=()) -> Junctions:
    t = len(triads)
    return Junctions(
        pairs=np.asarray(corners, np.int64).reshape(-1, 2), corners=np.asarray(corners, np.int64).reshape(-1, 2),
        triads=np.asarray(triads, np.int64).reshape(-1, 3), triad_corner=np.asarray(triad_corner, np.int64),
        centre=np.zeros((t, 2)), features=np.zeros((t, 3, len(FEATURE_NAMES))),
    )


def _beliefs(labels) -> JunctionBeliefs:
    proba = np.zeros((len(labels), N_LABELS))
    proba[np.arange(len(labels)), labels] = 1.0
    return JunctionBeliefs(proba, np.asarray(labels, np.int64))


# a rectangle, the garment on the left of each edge as displayed (y down): A → D → C → B → A
A, B, C, D = (0, 0), (100, 0), (100, 60), (0, 60)
RECT = [[A, D], [D, C], [C, B], [B, A]]
RECT_CORNERS = [[0, 1], [1, 2], [2, 3], [3, 0]]


def test_every_edge_between_two_l_corners_is_a_candidate():
    cand = axis_candidates(_edges(RECT, [True] * 4), _junctions(RECT_CORNERS), _beliefs([]))
    assert list(cand.corners.kind) == [CORNER_TYPES.index("L")] * 4
    assert sorted(cand.edges) == [(0,), (1,), (2,), (3,)]
    # each candidate runs from the tip before its edge to the tip after it
    k = cand.edges.index((1,))
    np.testing.assert_allclose(cand.segment[k], [D, C])
    assert cand.features.shape == (4, len(AXIS_FEATURE_NAMES))
    np.testing.assert_allclose(cand.features[k, AXIS_FEATURE_NAMES.index("L_a")], 1.0)  # 100 px over max_dx 100


def test_the_outline_beyond_a_candidates_line():
    # an L-shaped outline A → D → C → E → F → G → A: the garment lies on one side of each outer
    # edge's line, but reaches 40 px beyond the line of the inner edge E → F
    e, f, g = (100, 30), (160, 30), (160, 0)
    segs = [[A, D], [D, C], [C, e], [e, f], [f, g], [g, A]]
    corners = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0]]
    cand = axis_candidates(_edges(segs, [True] * 6), _junctions(corners), _beliefs([]))
    beyond = cand.features[:, AXIS_FEATURE_NAMES.index("B_r")]
    by_run = dict(zip(cand.edges, beyond, strict=True))
    assert by_run[(0,)] == 0 and by_run[(1,)] == 0 and by_run[(5,)] == 0
    # the line y = 30 of E → F: the garment's side is above (y < 30), A → D and D → C reach below
    assert 0.15 < by_run[(3,)] < 0.6


def test_an_interior_edge_along_a_candidate_on_the_garments_side():
    # the rectangle (max_dx 100) with interior edges: one 4 px inside D → C (y = 56) along most of
    # it, one 4 px outside A → D's line (x = -4, the table side), one down the middle (x = 50)
    inner = [[(10, 56), (90, 56)], [(-4, 10), (-4, 50)], [(50, 10), (50, 50)]]
    cand = axis_candidates(_edges(RECT + inner, [True] * 4 + [False] * 3), _junctions(RECT_CORNERS), _beliefs([]))
    gap = dict(zip(cand.edges, cand.features[:, AXIS_FEATURE_NAMES.index("D_p")], strict=True))
    np.testing.assert_allclose(gap[(1,)], 0.04)  # 4 px over max_dx
    # A → D: the edge on its table side does not count, the middle one is 50 px in; C → B sees
    # only the middle one: both capped at 0.2
    np.testing.assert_allclose([gap[(0,)], gap[(2,)]], 0.2)
    # B → A (y = 0) sees the edge at y = 56 along it, 56 px in: beyond the cap
    np.testing.assert_allclose(gap[(3,)], 0.2)


def test_h_b_reads_the_double_layer_beside_a_fold_and_skips_a_hem():
    # a 160 × 80 px garment of 3 mm cloth, doubled (6 mm) over its top 30 px as if folded along
    # B → A, with a 9 mm hem 6 px wide along D → C: 55 % of it one layer
    a, b, c, d = (20, 20), (180, 20), (180, 100), (20, 100)
    segs = [[a, d], [d, c], [c, b], [b, a]]
    edges = Edges(np.asarray(segs, float), np.full(4, 0.003), np.zeros(4), np.full(4, 0.003), np.zeros(4),
                  np.ones(4, bool), np.arange(4), max_dx=160.0)
    height = np.full((120, 200), np.nan, np.float32)
    mask = np.zeros((120, 200), bool)
    mask[20:100, 20:180] = True
    height[mask] = 0.003
    height[20:50, 20:180] = 0.006
    height[94:100, 20:180] = 0.009
    cand = axis_candidates(edges, _junctions(RECT_CORNERS), _beliefs([]), height=height, garment_mask=mask)
    h_b = dict(zip(cand.edges, cand.features[:, AXIS_FEATURE_NAMES.index("H_b")], strict=True))
    np.testing.assert_allclose(h_b[(3,)], 1.6, rtol=1e-6)  # the fold: twice the median (3 mm), at the cap
    uncapped = _double_layer_ratio(height, mask, cand.segment[[cand.edges.index((3,))]], cap=4.0)
    np.testing.assert_allclose(uncapped, 2.0, rtol=1e-6)
    np.testing.assert_allclose(h_b[(1,)], 1.0, rtol=1e-6)  # the hemmed side: one layer 10–25 px in
    assert 1.0 <= h_b[(0,)] <= 1.6  # a side crossing the flap's edge
    # without a height map the feature reads one layer
    bare = axis_candidates(edges, _junctions(RECT_CORNERS), _beliefs([]))
    np.testing.assert_array_equal(bare.features[:, AXIS_FEATURE_NAMES.index("H_b")], 1.0)
    np.testing.assert_array_equal(bare.features[:, :-2], cand.features[:, :-2])
    with pytest.raises(DepthShapeError, match="differ in shape"):
        axis_candidates(edges, _junctions(RECT_CORNERS), _beliefs([]), height=height, garment_mask=mask[:-1])


def test_h_q_reads_a_run_going_on_past_the_fold_as_uneven():
    # the same 160 × 80 px garment of 3 mm cloth; doubled (6 mm) 30 px deep along B → A over all
    # of it, then over its right 60 % only, as if the run along B → A went on past the fold's end
    a, b, c, d = (20, 20), (180, 20), (180, 100), (20, 100)
    segs = [[a, d], [d, c], [c, b], [b, a]]
    edges = Edges(np.asarray(segs, float), np.full(4, 0.003), np.zeros(4), np.full(4, 0.003), np.zeros(4),
                  np.ones(4, bool), np.arange(4), max_dx=160.0)
    mask = np.zeros((120, 200), bool)
    mask[20:100, 20:180] = True

    def h_q(fold_from_x: int) -> dict:
        height = np.full((120, 200), np.nan, np.float32)
        height[mask] = 0.003
        height[20:50, fold_from_x:180] = 0.006
        cand = axis_candidates(edges, _junctions(RECT_CORNERS), _beliefs([]), height=height, garment_mask=mask)
        return dict(zip(cand.edges, cand.features[:, AXIS_FEATURE_NAMES.index("H_q")], strict=True))

    whole, part = h_q(20), h_q(84)
    np.testing.assert_allclose(whole[(3,)], 1.0)  # doubled end to end
    np.testing.assert_allclose(part[(3,)], 0.5, rtol=1e-6)  # a lower fifth at one layer: 3 / 6 mm
    np.testing.assert_allclose(whole[(1,)], 1.0)  # one layer end to end is even too
    bare = axis_candidates(edges, _junctions(RECT_CORNERS), _beliefs([]))
    np.testing.assert_array_equal(bare.features[:, AXIS_FEATURE_NAMES.index("H_q")], 1.0)


def test_a_straight_corner_is_passed_and_may_end_a_run():
    # the edge D → C broken in two collinear pieces at M
    m = (50, 60)
    segs = [[A, D], [D, m], [m, C], [C, B], [B, A]]
    corners = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 0]]
    cand = axis_candidates(_edges(segs, [True] * 5), _junctions(corners), _beliefs([]))
    assert cand.corners.kind[1] == CORNER_TYPES.index("I")
    assert {(1,), (1, 2), (2,)} <= set(cand.edges)
    np.testing.assert_allclose(cand.segment[cand.edges.index((1, 2))], [D, C])


def test_an_arrow_counts_at_a_candidates_end_only_on_the_edge_it_names_as_axis():
    # corner 3 (edge 3 → edge 0, at A) with an interior edge 4 leaving A into the garment
    segs = RECT + [[A, (40, 30)]]
    arrow1 = JUNCTION_CLASSES.index("arrow-1")
    for axis_position, named in ((1, True), (0, False)):
        # the triad (3, 0, 4); arrow-1's canonical first edge (the axis) at triad position p has
        # rotation (0 - p) mod 3 as read from the triad's first edge
        label = int(ordering_label(arrow1, (0 - axis_position) % 3))
        j = _junctions(RECT_CORNERS, triads=[[3, 0, 4]], triad_corner=[3])
        cand = axis_candidates(_edges(segs, [True] * 4 + [False]), j, _beliefs([label]))
        assert cand.corners.kind[3] == CORNER_TYPES.index("arrow")
        assert cand.corners.axis_edge[3] == [3, 0, 4][axis_position]
        # edge 0 starts a candidate either way; naming the other edge, the arrow reads as an L
        n_ar = cand.features[cand.edges.index((0,)), AXIS_FEATURE_NAMES.index("N_ar")]
        p_ar = cand.features[cand.edges.index((0,)), AXIS_FEATURE_NAMES.index("P_ar")]
        assert (n_ar, p_ar) == ((1.0, 1.0) if named else (0.0, 0.0))
        # edge 3 ends at the arrow: it counts there only when the arrow names edge 3
        n_ar_3 = cand.features[cand.edges.index((3,)), AXIS_FEATURE_NAMES.index("N_ar")]
        assert n_ar_3 == (0.0 if named else 1.0)


def test_every_corner_leaving_an_edge_is_followed():
    # D → C broken at M, with a short fragment M → N beside the outline whose corner from D → M
    # is nearer than the outline's own continuation M' → C: both runs are candidates
    m, m2, n = (50, 60), (51, 60), (52, 62)
    segs = [[A, D], [D, m], [m2, C], [C, B], [B, A], [m, n]]
    corners = [[0, 1], [1, 5], [1, 2], [2, 3], [3, 4], [4, 0]]
    cand = axis_candidates(_edges(segs, [True] * 6), _junctions(corners), _beliefs([]))
    assert cand.corners.kind[2] == CORNER_TYPES.index("I")  # D → M → C runs straight on
    assert (1, 2) in cand.edges  # through the farther corner
    np.testing.assert_allclose(cand.segment[cand.edges.index((1, 2))], [D, C])
    assert (1, 5) not in cand.edges  # the fragment's corner (L) ends the run at edge 1
    assert (1,) in cand.edges


def test_a_run_bridges_a_jog_in_the_outline_along_its_line():
    # D → C found in two pieces on its line, D → M and M2 → C, with a jog M → J → M2 off the line
    # between them (thin cloth): the jog's two L corners end every run of corners at M, but the
    # run bridges from D → M to M2 → C; a perpendicular edge is never bridged
    m, j, m2 = (45, 60), (50, 52), (55, 60)
    segs = [[A, D], [D, m], [m, j], [j, m2], [m2, C], [C, B], [B, A]]
    corners = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 0]]
    edges, junctions = _edges(segs, [True] * 7), _junctions(corners)
    assert _outline_bridges(edges, junctions.corners) == {1: 4}
    cand = axis_candidates(edges, junctions, _beliefs([]))
    assert (1, 4) in cand.edges
    np.testing.assert_allclose(cand.segment[cand.edges.index((1, 4))], [D, C])
    plain = axis_candidates(edges, junctions, _beliefs([]), bridge=False)
    assert not any(1 in run and 4 in run for run in plain.edges)
    # one piece off the line by more than the offset (0.025 max_dx = 3 px here, at least 3 px) is not bridged
    off = [[A, D], [D, m], [m, j], [j, (55, 70)], [(55, 70), (100, 70)], [(100, 70), B], [B, A]]
    assert _outline_bridges(_edges(off, [True] * 7), junctions.corners) == {}


def test_no_bridge_leaves_an_edge_a_straight_corner_continues():
    # D → M runs straight on into M → M2 (an I corner), then a gap to M3 → C on the same line:
    # the run goes through the corner and bridges the gap from M → M2, never from D → M past it
    m, m2, m3 = (40, 60), (50, 60), (60, 60)
    segs = [[A, D], [D, m], [m, m2], [m3, C], [C, B], [B, A]]
    corners = [[0, 1], [1, 2], [3, 4], [4, 5], [5, 0]]
    edges, junctions = _edges(segs, [True] * 6), _junctions(corners)
    assert _outline_bridges(edges, junctions.corners) == {1: 3, 2: 3}
    cand = axis_candidates(edges, junctions, _beliefs([]))
    assert (1, 2, 3) in cand.edges and (1, 3) not in cand.edges
    np.testing.assert_allclose(cand.segment[cand.edges.index((1, 2, 3))], [D, C])


def test_the_candidate_guard_stops_starting_and_lengthening_runs():
    # the rectangle's four L corners start four runs of one edge; with the guard at 2, the first
    # two starts are followed and no more
    full = axis_candidates(_edges(RECT, [True] * 4), _junctions(RECT_CORNERS), _beliefs([]))
    capped = axis_candidates(_edges(RECT, [True] * 4), _junctions(RECT_CORNERS), _beliefs([]), max_candidates=2)
    assert len(full) == 4 and len(capped) == 2
    assert set(capped.edges) <= set(full.edges)


def test_hausdorff_of_segments():
    assert segment_hausdorff([(0, 0), (10, 0)], [(0, 0), (10, 0)]) == 0.0
    assert segment_hausdorff([(0, 0), (10, 0)], [(10, 0), (0, 0)]) == 0.0  # direction does not matter
    assert segment_hausdorff([(0, 0), (10, 0)], [(0, 3), (14, 3)]) == pytest.approx(5.0)  # (14, 3) to (10, 0)


@pytest.fixture(scope="module", params=[(0.0, StandardScaler), (1.0, StandardScaler), (1.0, MinMaxScaler)],
                ids=["coef0=0", "coef0=1", "coef0=1, min-max"])
def packed(request):
    coef0, scaler_type = request.param
    rng = np.random.default_rng(0)
    x = rng.normal(size=(300, len(AXIS_FEATURE_NAMES)))
    y = (x[:, 0] + 0.5 * x[:, 1] > 0.3).astype(int)
    scaler = scaler_type().fit(x)
    svm = CalibratedClassifierCV(SVC(kernel="poly", degree=5, C=1.0, coef0=coef0), method="sigmoid",
                                 ensemble=False, cv=3)
    svm.fit(scaler.transform(x), y)
    return AxisModel.from_sklearn(scaler, svm, {"note": "test"}), scaler, svm, x


def test_packed_svm_gives_scikit_learns_probabilities(packed):
    model, scaler, svm, x = packed
    np.testing.assert_allclose(model.probability(x), svm.predict_proba(scaler.transform(x))[:, 1], atol=1e-8)


def test_svm_inputs_are_clipped_to_its_training_range(packed, tmp_path):
    model, scaler, svm, x = packed
    low, high = np.percentile(x, [5, 95], axis=0)
    bounded = AxisModel.from_sklearn(scaler, svm, {}, feature_low=low, feature_high=high)
    far = x[:5] * 10.0  # far outside what the SVM saw
    np.testing.assert_allclose(bounded.probability(far), svm.predict_proba(scaler.transform(np.clip(far, low, high)))[:, 1],
                               atol=1e-8)
    back = AxisModel.load(bounded.save(tmp_path / "bounded.npz"))
    np.testing.assert_array_equal(back.probability(far), bounded.probability(far))
    with pytest.raises(ModelError, match="feature range"):
        AxisModel.from_sklearn(scaler, svm, {}, feature_low=high, feature_high=low)


def test_shipped_svm_is_the_training_configs():
    from foldsense.training import AxisTrainingConfig

    model, config = AxisModel.default(), AxisTrainingConfig()
    # (gamma <x, y> + 1)^5 holds every product of degree up to 5; with coef0 = 0 only those of degree 5
    assert model.degree == config.degree == 5 and model.coef0 == config.coef0 == 1.0
    assert model.metadata["training_config"]["coef0"] == config.coef0
    assert model.metadata["best_C"] in config.c_grid
    assert np.isfinite(model.feature_low).all() and (model.feature_low <= model.feature_high).all()


def test_svm_file_round_trip_and_tamper(packed, tmp_path):
    model, _, _, x = packed
    path = model.save(tmp_path / "axis.npz")
    back = AxisModel.load(path)
    np.testing.assert_array_equal(back.probability(x), model.probability(x))
    assert back.metadata == {"note": "test"}
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["dual_coef"] = arrays["dual_coef"] * 1.01
    np.savez(tmp_path / "changed.npz", **arrays)
    with pytest.raises(ModelError, match="SHA-256"):
        AxisModel.load(tmp_path / "changed.npz")
    np.save(tmp_path / "foreign.npy", np.zeros(3))
    with pytest.raises(ModelError):
        AxisModel.load(tmp_path / "foreign.npy")


def test_known_count_takes_the_best_and_unknown_thresholds(packed):
    model, *_ = packed
    cand = axis_candidates(_edges(RECT, [True] * 4), _junctions(RECT_CORNERS), _beliefs([]))
    p = model.probability(cand.features)
    one = select_axes(cand, 1, model)
    assert len(one) == 1 and one.chosen[0] == int(np.argmax(p))
    none = select_axes(cand, 0, model)
    assert len(none) == 0
    unknown = select_axes(cand, None, model)
    assert sorted(unknown.chosen.tolist()) == sorted(np.flatnonzero(p > 0.5).tolist())
    with pytest.raises(ValueError):
        select_axes(cand, -1, model)


class _FixedProbability:
    """An axis model that calls the candidates' probabilities what it is told."""

    def __init__(self, p):
        self.p = np.asarray(p, float)

    def probability(self, features):
        return self.p[: len(features)]


def test_two_readings_of_one_fold_line_are_one_axis():
    """Two runs along the same line (no edge in common, e.g. either side of a break in the fold's
    outline) are one fold: the second axis is the next candidate off that line."""
    from foldsense.axis import AxisCandidates

    segments = np.array([[[0, 0], [100, 0]], [[1, 2], [99, 2]], [[0, 60], [100, 60]]], float)
    reading = axis_candidates(_edges(RECT, [True] * 4), _junctions(RECT_CORNERS), _beliefs([])).corners
    cand = AxisCandidates(((0,), (4,), (2,)), np.zeros(3, np.int64), np.zeros(3, np.int64), segments,
                          np.zeros((3, len(AXIS_FEATURE_NAMES))), reading, max_dx=100.0)
    assert cand.same_axis(0, 1) and not cand.same_axis(0, 2) and not cand.same_axis(1, 2)
    model = _FixedProbability([0.9, 0.8, 0.7])
    assert select_axes(cand, 2, model).chosen.tolist() == [0, 2]
    assert select_axes(cand, None, model).chosen.tolist() == [0, 2]
    # without the garment's scale only shared edges make two candidates one axis
    unscaled = AxisCandidates(cand.edges, cand.start_corner, cand.end_corner, segments, cand.features, reading)
    assert select_axes(unscaled, 2, model).chosen.tolist() == [0, 1]


def test_one_fold_read_with_two_extents_is_one_axis():
    """Runs along one line whose extents overlap are one fold even when their ends are far apart
    (Hausdorff 60 px against 0.05·max_dx = 5 px); a parallel line 10 px off, a run beyond the
    first's end on its line and a line crossing it at 20° are other axes."""
    from foldsense.axis import AxisCandidates

    segments = np.array([
        [[0, 0], [100, 0]],
        [[30, 1], [160, 3]],  # along it, overlapping 30–100: the same fold
        [[30, 10], [160, 10]],  # parallel, 10 px off
        [[120, 0], [200, 0]],  # on its line, past its end
        [[20, 0], [120, 36.4]],  # from its line at 20°
    ], float)
    reading = axis_candidates(_edges(RECT, [True] * 4), _junctions(RECT_CORNERS), _beliefs([])).corners
    cand = AxisCandidates(tuple((k,) for k in range(5)), np.zeros(5, np.int64), np.zeros(5, np.int64), segments,
                          np.zeros((5, len(AXIS_FEATURE_NAMES))), reading, max_dx=100.0)
    assert cand.same_axis(0, 1) and cand.same_axis(1, 0)
    assert not any(cand.same_axis(0, j) or cand.same_axis(j, 0) for j in (2, 3, 4))
    assert select_axes(cand, 2, _FixedProbability([0.9, 0.8, 0.7, 0.6, 0.5])).chosen.tolist() == [0, 2]


def test_the_shipped_svm_loads():
    model = AxisModel.default()
    assert model.degree == 5 and model.support_vectors.shape[1] == len(AXIS_FEATURE_NAMES)
    assert model.metadata["training_config"]["first_seed"] >= 0


def test_an_axis_is_lengthened_along_the_fold_and_no_further():
    # a garment of one 3 mm layer; along its top outline (y = 100) a flap doubles it from
    # x = 100 to x = 300, and the single layer's outline runs on in line with it to x = 400
    height, garment = one_layer_with_flap((300, 500), np.s_[100:250, 50:400], np.s_[100:180, 100:300])
    short = np.array([[150.0, 100.0], [230.0, 100.0]])  # the chosen candidate: part of the fold
    out = extend_along_outline(height, garment, short, max_dx=350.0)
    np.testing.assert_allclose(out[:, 1], 100.0)
    assert abs(out[0, 0] - 100) <= 8 and abs(out[1, 0] - 300) <= 8
    # an axis already spanning the fold stays as it is
    full = np.array([[100.0, 100.0], [300.0, 100.0]])
    assert np.abs(extend_along_outline(height, garment, full, max_dx=350.0) - full).max() <= 8
    # where the outline turns away (the garment's corner at x = 400) the line stops
    lower = np.array([[330.0, 100.0], [370.0, 100.0]])
    out = extend_along_outline(height, garment, lower, max_dx=350.0)
    assert 390 <= out[1, 0] <= 400


def test_an_axis_lengthened_on_the_height_map_stops_where_the_outline_bends_away():
    # doubled cloth (6 mm) everywhere, so only the outline's course can stop the line; max_dx 350
    shape = (300, 500)
    rows, cols = np.mgrid[: shape[0], : shape[1]]
    # the top outline runs along y = 100 to x = 300, then slopes into the garment (0.2 px per px)
    top = np.where(cols <= 300, 100.0, 100.0 + 0.2 * (cols - 300))
    garment = (rows >= top) & (rows < 250) & (cols >= 50) & (cols < 450)
    height = np.where(garment, np.float32(0.006), np.float32(0.0))
    axis = np.array([[150.0, 100.0], [250.0, 100.0]])
    out = extend_along_outline(height, garment, axis, max_dx=350.0)
    np.testing.assert_allclose(out[:, 1], 100.0)
    assert abs(out[0, 0] - 50) <= 3  # the garment's corner
    # 2 px inside the line leaves the garment 10 px past the bend; the bands' test alone (cloth
    # anywhere 3–13 px inside) runs on to x = 335
    assert 300 <= out[1, 0] <= 315
    assert extend_along_outline(height, garment, axis, max_dx=350.0, hug_px=0.0)[1, 0] > 330
    # on a straight outline, a notch 15 px wide and 4 px deep (under hug_gap_frac·max_dx = 35 px)
    # does not stop it: the line runs on to the garment's far corner
    notched = (rows >= 100) & (rows < 250) & (cols >= 50) & (cols < 450) & ~((rows < 104) & (cols >= 200) & (cols < 215))
    out = extend_along_outline(np.where(notched, np.float32(0.006), np.float32(0.0)), notched,
                               np.array([[250.0, 100.0], [330.0, 100.0]]), max_dx=350.0)
    assert 445 <= out[1, 0] <= 450
    assert extend_along_outline(np.where(notched, np.float32(0.006), np.float32(0.0)), notched,
                                np.array([[150.0, 100.0], [190.0, 100.0]]), max_dx=350.0, hug_gap_frac=0.0)[1, 0] < 200


def test_an_axis_is_lengthened_over_the_outline_edges_continuing_it():
    # max_dx = 100 px: pieces along y = 50 within 3 px and 10 degrees of the line, gaps under 15 px
    segments = [
        [[20.0, 50.0], [40.0, 50.0]],  # the chosen axis's own edge (near side 6 mm)
        [[45.0, 51.0], [70.0, 50.0]],  # continues it across a 5 px gap
        [[80.0, 50.0], [95.0, 52.0]],  # 10 px beyond that: reached through the previous piece
        [[120.0, 50.0], [140.0, 50.0]],  # 25 px beyond: out of reach
        [[0.0, 50.0], [15.0, 50.0]],  # before the start, but a single layer (3 mm): the side goes on
        [[40.0, 60.0], [60.0, 60.0]],  # parallel, 10 px off the line
        [[30.0, 50.0], [30.0, 90.0]],  # across it
        [[100.0, 50.0], [110.0, 50.0]],  # along it but interior
    ]
    near = [0.006, 0.006, 0.005, 0.006, 0.003, 0.006, 0.006, 0.006]
    edges = _edges(segments, [True] * 7 + [False], near)
    out = extend_over_outline_edges(edges, np.array([[20.0, 50.0], [40.0, 50.0]]))
    np.testing.assert_allclose(out, [[20.0, 50.0], [95.0, 50.0]], atol=0.1)
    # reversed, the same stretch: the axis's direction does not matter
    back = extend_over_outline_edges(edges, np.array([[40.0, 50.0], [20.0, 50.0]]))
    np.testing.assert_allclose(back, [[95.0, 50.0], [20.0, 50.0]], atol=0.1)
    # an interior edge along the line is no outline: made one, it reaches the piece beyond it
    outline_too = _edges(segments, [True] * 8, near)
    np.testing.assert_allclose(extend_over_outline_edges(outline_too, segments[0])[1], [140.0, 50.0], atol=0.1)
