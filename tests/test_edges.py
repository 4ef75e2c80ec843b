"""Stage 2: oriented edges from depth."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.cluster import DBSCAN

import foldsense as fs
from foldsense.edges import EdgeParams, cluster_edge_pixels, detect_edges, side_heights


def _frame(step_inner: float | None = None) -> fs.DepthFrame:
    """A noise-free tilted table with a 10 mm box; optionally a 5 mm-high window inside it."""
    k = fs.KINECT
    n = np.array([np.sin(np.radians(4.0)), 0.0, np.cos(np.radians(4.0))])
    depth = fs.TablePlane.from_normal_distance(n, 0.9, k).depth((k.height, k.width)).astype(np.float32)
    depth[150:330, 200:440] -= 0.010
    if step_inner is not None:
        depth[200:280, 270:370] += step_inner  # the window's floor is lower than the box
    return fs.prepare_depth(depth)


def _left_higher(frame: fs.DepthFrame, edges) -> np.ndarray:
    left, right = side_heights(frame.height, edges.segments, 6.0, 2.0)
    return left > right


def test_box_outline_is_walked_counter_clockwise_on_screen():
    frame = _frame()
    edges = detect_edges(frame)
    assert len(edges) >= 4
    assert _left_higher(frame, edges).all()
    assert edges.outline.all()
    # the box's centre is on the left of every edge: cross(pq, centre - p) < 0 in y-down coordinates
    centre = np.array([319.5, 239.5])
    p, q = edges.segments[:, 0], edges.segments[:, 1]
    d, c = q - p, centre - p
    assert (d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0] < 0).all()
    np.testing.assert_allclose(edges.step, 0.010, atol=0.0015)
    np.testing.assert_allclose(edges.far_height, 0.0, atol=0.001)


def test_a_lower_window_inside_is_walked_the_other_way():
    frame = _frame(step_inner=0.005)
    edges = detect_edges(frame)
    mid = edges.segments.mean(axis=1)
    inner = (mid[:, 0] > 260) & (mid[:, 0] < 380) & (mid[:, 1] > 190) & (mid[:, 1] < 290)
    assert inner.sum() >= 4 and (~inner).sum() >= 4
    assert _left_higher(frame, edges).all()
    centre = np.array([319.5, 239.5])
    p, q = edges.segments[inner, 0], edges.segments[inner, 1]
    d, c = q - p, centre - p
    assert (d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0] > 0).all()  # clockwise round the lower window
    assert not edges.outline[inner].any() and edges.outline[~inner].all()
    np.testing.assert_allclose(edges.step[inner], 0.005, atol=0.001)
    np.testing.assert_allclose(edges.near_height_masked[inner], edges.near_height[inner], atol=1e-6)


def test_primed_heights_set_the_table_to_zero(scene_one_fold):
    frame = fs.prepare_depth(scene_one_fold.depth)
    edges = detect_edges(frame)
    assert len(edges) > 5
    out = edges.outline
    assert np.abs(edges.far_height_masked[out]).max() < 0.002  # mostly table: close to zero
    assert (edges.step[out] > 0).all()


def test_grid_dbscan_equals_dbscan():
    rng = np.random.default_rng(0)
    mask = rng.random((60, 80)) < 0.25
    labels = cluster_edge_pixels(mask, 1.5, 2)
    ys, xs = np.nonzero(mask)
    ref = DBSCAN(eps=1.5, min_samples=2).fit_predict(np.stack([xs, ys], axis=1))
    ours = labels[ys, xs]
    assert ((ours < 0) == (ref < 0)).all()
    core = ref >= 0
    # same partition (cluster ids may differ): a bijection between the label sets
    pairs = set(zip(ours[core].tolist(), ref[core].tolist()))
    assert len(pairs) == len(set(ours[core].tolist())) == len(set(ref[core].tolist()))


def test_short_segments_are_dropped_relative_to_the_garment():
    frame = _frame()
    long_only = detect_edges(frame, EdgeParams(min_length_frac=0.8))
    # a 240 x 180 px box: only its two long sides reach 0.8 of the garment's width (192 px)
    assert len(long_only) == 2
    assert (long_only.length >= 0.8 * long_only.max_dx).all()


def test_edges_stay_on_the_garment(real_dir):
    frame = fs.prepare_depth(fs.load_depth(real_dir / "cloD00023.png"))
    edges = detect_edges(frame)
    grown = np.zeros_like(frame.garment_mask)
    ys, xs = np.nonzero(frame.garment_mask)
    grown[max(ys.min() - 8, 0) : ys.max() + 9, max(xs.min() - 8, 0) : xs.max() + 9] = True
    ends = np.round(edges.segments.reshape(-1, 2)).astype(int)
    assert grown[ends[:, 1], ends[:, 0]].all()


@pytest.mark.parametrize(("kwargs", "match"), [({"dbscan_eps_px": 3.0}, "dbscan_eps_px"), ({"canny_low_m_per_px": 0.01}, "canny_low")])
def test_params_are_checked(kwargs, match):
    with pytest.raises(ValueError, match=match):
        EdgeParams(**kwargs)


def test_a_side_with_no_reading_takes_its_masked_height():
    # the table beside one side of the garment has no reading (a sensor shadow)
    from foldsense.synth import SensorModel, make_scene

    scene = make_scene(11, n_folds=1, sensor=SensorModel.ideal())
    depth = scene.depth.copy()
    frame = fs.prepare_depth(depth)
    edges = fs.detect_edges(frame)
    assert np.isfinite(edges.near_height).all() and np.isfinite(edges.far_height).all()
    rows, cols = np.nonzero(frame.garment_mask)
    # blank a wide band of table beside the garment's left side
    middle = (rows.min() + rows.max()) // 2
    left = cols[rows == middle].min()
    band = (slice(middle - 30, middle + 31), slice(left - 20, left - 1))
    depth[band] = np.nan
    holed = fs.detect_edges(fs.prepare_depth(depth))
    assert np.isfinite(holed.near_height).all() and np.isfinite(holed.far_height).all()
    assert np.isfinite(holed.step).all()


def test_missing_pixels_on_the_cloth_make_no_edges():
    # blobs with no reading inside the box (dark or shiny cloth) are filled from around them, so
    # the box's outline is all the edge stage finds, as without them
    k = fs.KINECT
    n = np.array([np.sin(np.radians(4.0)), 0.0, np.cos(np.radians(4.0))])
    depth = fs.TablePlane.from_normal_distance(n, 0.9, k).depth((k.height, k.width)).astype(np.float32)
    depth[150:330, 200:440] -= 0.010
    full = detect_edges(fs.prepare_depth(depth))
    holed_depth = depth.copy()
    for r, c in ((190, 250), (240, 330), (290, 400), (200, 380)):
        holed_depth[r - 6 : r + 7, c - 8 : c + 9] = np.nan  # 13×17 px holes, well inside the box
    holed = detect_edges(fs.prepare_depth(holed_depth))
    assert len(holed) == len(full) and holed.outline.all()
    np.testing.assert_allclose(holed.segments, full.segments, atol=1.0)
