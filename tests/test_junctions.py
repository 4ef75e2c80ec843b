"""Stage 3: junction candidates and their features, on constructed geometries."""

from __future__ import annotations

import numpy as np
import pytest

import foldsense as fs
from foldsense.edges import Edges, detect_edges
from foldsense.junctions import FEATURE_NAMES, JunctionParams, find_junctions


def _edges(segments, near=None, far=None, near_m=None, far_m=None, outline=None, max_dx=120.0) -> Edges:
    segs = np.asarray(segments, dtype=np.float64)
    n = len(segs)
    near = np.full(n, 0.01) if near is None else np.asarray(near, float)
    far = np.zeros(n) if far is None else np.asarray(far, float)
    return Edges(
        segments=segs,
        near_height=near,
        far_height=far,
        near_height_masked=near if near_m is None else np.asarray(near_m, float),
        far_height_masked=far if far_m is None else np.asarray(far_m, float),
        outline=np.zeros(n, bool) if outline is None else np.asarray(outline, bool),
        cluster=np.arange(n),
        max_dx=max_dx,
    )


def test_pair_needs_the_end_of_one_near_the_start_of_the_other():
    # λ·max_dx = 0.05 · 120 = 6 px
    edges = _edges([[[0, 0], [50, 0]], [[54, 0], [90, 30]], [[50, 10], [0, 10]], [[90, 60], [60, 60]]])
    j = find_junctions(edges)
    assert {tuple(p) for p in j.pairs.tolist()} == {(0, 1)}
    # edge 2 ends far from any start; edge 0's end is 10 px from edge 2's start: no link


def test_consecutive_edges_make_no_triad_but_a_shared_end_does():
    chain = _edges([[[0, 0], [50, 0]], [[52, 0], [80, 30]], [[82, 32], [82, 80]]])
    j = find_junctions(chain)
    assert len(j.pairs) == 2 and len(j.triads) == 0
    fork = _edges([[[0, 0], [50, 0]], [[52, 0], [80, 30]], [[52, 2], [52, 60]]])  # 0 ends at two starts
    j = find_junctions(fork)
    assert j.triads.shape == (1, 3) and sorted(j.triads[0].tolist()) == [0, 1, 2]
    assert (j.triad_corner == -1).all()


def test_interior_edge_joins_an_outline_corner_it_points_at():
    # outline corner at (100, 100); an interior edge pointing at it and one that misses it
    segs = [
        [[100, 20], [100, 98]],     # 0 outline, ends at the corner
        [[102, 100], [180, 100]],   # 1 outline, starts at the corner
        [[160, 160], [110, 110]],   # 2 interior, its line passes through the corner
        [[160, 160], [130, 100]],   # 3 interior, its line passes 30 px from the corner
    ]
    edges = _edges(segs, outline=[True, True, False, False])
    j = find_junctions(edges)
    assert j.corners.tolist() == [[0, 1]]
    corner = j.triads[j.triad_corner == 0]
    assert [sorted(t) for t in corner.tolist()] == [[0, 1, 2]]
    # κ is a fraction of max_dx: with a wide κ the second edge joins too
    wide = find_junctions(edges, JunctionParams(kappa=0.3, corner_reach=0.5))
    assert len(wide.triads[wide.triad_corner == 0]) == 2


def test_feature_values_on_a_constructed_triad():
    segs = [
        [[40, 100], [98, 100]],    # e1 arrives from the west
        [[102, 100], [160, 100]],  # e2 leaves to the east
        [[100, 103], [100, 160]],  # e3 leaves downwards (south on screen)
    ]
    edges = _edges(
        segs, near=[0.012, 0.010, 0.008], far=[0.0, 0.005, 0.002],
        near_m=[0.012, 0.010, 0.008], far_m=[0.0, 0.0, 0.0], outline=[True, False, False],
    )
    j = find_junctions(edges)
    assert len(j.triads) == 1
    # clockwise as displayed (y down): e2 (east, 0), e3 (south, π/2), e1 (west, π), in some rotation
    assert j.triads[0].tolist() in ([1, 2, 0], [2, 0, 1], [0, 1, 2])
    # the meeting point: mean of the three near ends (98,100), (102,100), (100,103)
    np.testing.assert_allclose(j.centre[0], [100.0, 101.0], atol=1e-9)
    k = int(np.flatnonzero(j.triads[0] == 0)[0])  # the ordering that starts at e1: (e1, e2, e3)
    assert j.orderings()[0, k].tolist() == [0, 1, 2]
    f = dict(zip(FEATURE_NAMES, j.features[0, k]))
    # l12 = |b1 - a2| = |(98,100) - (102,100)| = 4;  l13 = |(98,100) - (100,103)| = √13
    assert f["l12"] == pytest.approx(4.0)
    assert f["l13"] == pytest.approx(np.sqrt(13))
    assert f["dl23"] == pytest.approx(4.0 - np.sqrt(13))
    # both distances exceed l_min = 3 px: a12 = ∠(a1, b1, a2) = π, a13 = ∠(a1, b1, a3) = π - atan(3/2)
    assert f["a12"] == pytest.approx(np.pi)
    assert f["a13"] == pytest.approx(np.pi - np.arctan2(3, 2))
    assert f["da23"] == pytest.approx(np.arctan2(3, 2))
    # e2 walks away from the centre, its higher side on its left faces e1: dD2 = 0.010 - 0.005
    assert f["dD2"] == pytest.approx(0.005)
    # e3 walks away too; e1 lies clockwise of it, on its right, its lower side: dD3 = 0.002 - 0.008
    assert f["dD3"] == pytest.approx(-0.006)
    assert f["dD'2"] == pytest.approx(0.010)
    assert f["dD'3"] == pytest.approx(-0.008)
    # extended: distances over max_dx = 120; clockwise sectors between the directions away from the
    # centre (100, 101): e1 west, tilted up by atan(1/60), e2 east tilted up likewise, e3 south
    assert f["l12/dx"] == pytest.approx(4.0 / 120) and f["l13/dx"] == pytest.approx(np.sqrt(13) / 120)
    tilt = np.arctan2(1, 60)
    assert f["s12"] == pytest.approx(np.pi - 2 * tilt)
    assert f["s23"] == pytest.approx(np.pi / 2 + tilt)
    assert f["s31"] == pytest.approx(np.pi / 2 + tilt)
    assert [f["h1"], f["h2"], f["h3"]] == pytest.approx([12.0, 5.0, 6.0])
    assert [f["o1"], f["o2"], f["o3"]] == [1.0, 0.0, 0.0]
    assert [f["n1"], f["n2"], f["n3"]] == pytest.approx([58 / 120, 58 / 120, 57 / 120])
    # the three orderings are rotations of each other
    assert {tuple(o) for o in j.orderings()[0].tolist()} == {(1, 2, 0), (2, 0, 1), (0, 1, 2)}


def test_close_edges_use_the_far_end_for_the_angle():
    segs = [[[40, 100], [99, 100]], [[100, 100], [160, 130]], [[100, 101], [100, 160]]]
    j = find_junctions(_edges(segs))
    k = int(np.flatnonzero(j.triads[0] == 0)[0])
    f = dict(zip(FEATURE_NAMES, j.features[0, k]))
    # l12 = 1 px < l_min: the angle is taken to e2's far end d = (160, 130)
    assert f["l12"] == pytest.approx(1.0)
    assert f["a12"] == pytest.approx(np.pi - np.arctan2(30, 61))


def test_on_a_synthetic_scene(scene_one_fold):
    edges = detect_edges(fs.prepare_depth(scene_one_fold.depth))
    j = find_junctions(edges)
    assert len(j.corners) >= 3 and len(j.triads) >= 1
    assert j.features.shape == (len(j.triads), 3, len(FEATURE_NAMES)) and np.isfinite(j.features).all()
    assert (j.triads < len(edges)).all()
    assert "Junctions(" in repr(j)
