"""The synthetic scene generator: geometry invariants, ground truth, sensor switches."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest

import foldsense as fs
from foldsense.synth import GARMENT_TYPES, SceneConfig, SensorModel, load_scene, make_scene, save_scene, sensor_statistics
from foldsense.types import Label

SEEDS = range(200, 212)


def _boundary_distance(mask: np.ndarray) -> np.ndarray:
    """Distance (pixels) of every pixel to the mask's outline."""
    m = mask.astype(np.uint8)
    outline = m - cv2.erode(m, np.ones((3, 3), np.uint8))
    return cv2.distanceTransform((outline == 0).astype(np.uint8), cv2.DIST_L2, 5)


def test_deterministic_from_seed():
    a, b = make_scene(7, n_folds=2), make_scene(7, n_folds=2)
    np.testing.assert_array_equal(a.depth, b.depth)
    np.testing.assert_array_equal(a.layers, b.layers)
    np.testing.assert_array_equal(a.segments, b.segments)
    assert repr(a) == repr(b)
    c = make_scene(8, n_folds=2)
    assert not np.array_equal(np.nan_to_num(a.depth), np.nan_to_num(c.depth))


@pytest.mark.parametrize("seed", SEEDS)
def test_one_fold_invariants(seed):
    scene = make_scene(seed, n_folds=1)
    assert scene.n_folds == 1 and scene.layers.shape == (1, 480, 640)
    assert 0.2 <= scene.flap_fractions[0] <= 0.6
    _check_masks(scene)
    _check_axes_on_outline(scene)


@pytest.mark.parametrize("seed", SEEDS)
def test_two_fold_invariants(seed):
    scene = make_scene(seed, n_folds=2)
    assert scene.n_folds == 2
    assert ((0.12 <= scene.flap_fractions) & (scene.flap_fractions <= 0.4)).all()
    _check_masks(scene)
    _check_axes_on_outline(scene)
    # non-overlapping folds: both flaps are visible
    assert (scene.layers.sum(axis=(1, 2)) > 200).all()


def test_a_fold_line_geos_cannot_cut_is_redrawn():
    # seed 435,011's first fold leaves a footprint on which one of the second fold's lines raised
    # GEOS's TopologyException out of make_scene
    scene = make_scene(435_011, n_folds=2)
    assert scene.n_folds == 2
    _check_masks(scene)
    _check_axes_on_outline(scene)


def test_sequential_folds_may_overlap():
    for seed in range(300, 310):
        scene = make_scene(seed, n_folds=2, sequential=True)
        _check_masks(scene)
        assert scene.n_folds == 2


@pytest.mark.parametrize("kind", GARMENT_TYPES)
def test_every_garment_type(kind):
    scene = make_scene(11, n_folds=1, garment_types=(kind,))
    assert scene.garment_type == kind
    assert 0.25 * 0.5 <= scene.size_m <= 0.8  # shrunk at most a few times to fit the view
    _check_masks(scene)


def test_unfolded_garment():
    scene = make_scene(5, n_folds=0)
    assert scene.n_folds == 0 and scene.axes.shape == (0, 2, 2) and scene.layers.shape == (0, 480, 640)
    np.testing.assert_array_equal(scene.lower_mask, scene.garment_mask)
    assert set(scene.segment_labels.tolist()) == {int(Label.LOWER)}


def _check_masks(scene):
    g = scene.garment_mask
    stack = np.concatenate([scene.layers, scene.lower_mask[None]], axis=0)
    assert (stack.sum(axis=0) <= 1).all(), "layers and lower layer must be disjoint"
    np.testing.assert_array_equal(stack.any(axis=0), g)
    # inside the view, clear of the dead bands by the configured margin (less two pixels)
    top, bottom, left, right = scene.config.sensor.dead_band_px
    rows, cols = np.nonzero(g)
    m = scene.config.margin_px - 2
    assert rows.min() >= top + m and rows.max() < 480 - bottom - m
    assert cols.min() >= left + m and cols.max() < 640 - right - m


def _check_axes_on_outline(scene):
    dist = _boundary_distance(scene.garment_mask)
    for axis in scene.axes:
        for x, y in axis:
            assert dist[int(round(y)), int(round(x))] <= 2.5
        length = np.hypot(*(axis[1] - axis[0]))
        assert length > 20
        # an AXIS-labelled segment lies on each axis
        on_axis = [
            s for s, lab in zip(scene.segments, scene.segment_labels)
            if lab == Label.AXIS and _point_line_distance(s, axis).max() < 2.0
        ]
        assert sum(np.hypot(*(s[1] - s[0])) for s in on_axis) > 0.8 * length


def _point_line_distance(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    d = line[1] - line[0]
    n = np.array([-d[1], d[0]]) / np.hypot(*d)
    return np.abs((points - line[0]) @ n)


@pytest.mark.parametrize("seed", [20, 21, 22, 23])
def test_segments_are_oriented_higher_side_left(seed):
    """Walking p→q, the side on the left (as displayed, y down) is nearer the camera."""
    scene = make_scene(seed, n_folds=1 + seed % 2, thickness_range=(0.006, 0.012), sensor=SensorModel.ideal())
    height = scene.table.height(scene.depth_true)
    own = np.concatenate([scene.layers, scene.lower_mask[None]], axis=0)
    checked = 0
    for (p, q), layer in zip(scene.segments, scene.segment_layer):
        d = q - p
        length = np.hypot(*d)
        if length < 15:
            continue
        left = np.array([d[1], -d[0]]) / length  # left of the walking direction on screen
        for t in (0.3, 0.5, 0.7):
            a = np.round(p + t * d + 4 * left).astype(int)
            b = np.round(p + t * d - 4 * left).astype(int)
            if not own[layer, a[1], a[0]]:
                continue  # a sliver of its layer narrower than the probe: nothing to compare
            assert height[a[1], a[0]] > height[b[1], b[0]], f"segment {p}->{q} has its higher side on the right"
            checked += 1
    assert checked >= 10


def test_segments_cover_the_outline():
    scene = make_scene(31, n_folds=1)
    outline_len = cv2.arcLength(
        max(cv2.findContours(scene.garment_mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)[0], key=len), True
    )
    seg_len = np.hypot(*(scene.segments[:, 1] - scene.segments[:, 0]).T)[scene.segment_outline].sum()
    assert seg_len == pytest.approx(outline_len, rel=0.15)
    assert {int(Label.AXIS), int(Label.UPPER), int(Label.LOWER)} <= set(scene.segment_labels.tolist())
    assert ((scene.segment_layer >= 0) == (scene.segment_labels != Label.LOWER)).all()


# --- sensor switches -----------------------------------------------------------------------------


def test_ideal_sensor_reports_the_truth():
    scene = make_scene(3, sensor=SensorModel.ideal())
    assert np.isfinite(scene.depth).all()
    np.testing.assert_array_equal(scene.depth, scene.depth_true)


def test_dead_bands():
    sensor = replace(SensorModel.ideal(), dead_bands=True)
    scene = make_scene(3, sensor=sensor)
    missing = np.isnan(scene.depth)
    assert missing[:12].all() and missing[-15:].all() and missing[:, :9].all() and missing[:, -30:].all()
    assert not missing[20:-20, 20:-40].any()
    assert missing.mean() == pytest.approx(0.123, abs=0.01)  # the real frames: 12.2 % and 12.3 %


def test_missing_blobs_and_discontinuities():
    base = SensorModel.ideal()
    blobs = make_scene(3, sensor=replace(base, missing_fraction=0.1))
    assert np.isnan(blobs.depth).mean() == pytest.approx(0.1, abs=0.01)
    edges = make_scene(3, sensor=replace(base, discontinuity_dropout=1.0), thickness_range=(0.01, 0.012))
    lost = np.isnan(edges.depth)
    assert lost.any()
    # only pixels on a depth step of more than 4 mm are dropped
    z = edges.depth_true.astype(np.float64)
    step = cv2.dilate(z, np.ones((3, 3))) - cv2.erode(z, np.ones((3, 3)))
    assert (step[lost] > 0.004).all()


def test_quantisation_on_the_inverse_depth_grid():
    sensor = replace(SensorModel.ideal(), quantisation=True)
    scene = make_scene(3, sensor=sensor)
    units = 1.0 / (scene.depth.astype(np.float64) * sensor.inverse_depth_step)
    np.testing.assert_allclose(units, np.round(units), atol=2e-3)  # float32 storage
    mm = make_scene(3, sensor=replace(sensor, output_resolution_m=0.001)).depth.astype(np.float64) * 1000
    np.testing.assert_allclose(mm, np.round(mm), atol=1e-3)


def test_noise_scales_with_the_factor_and_depth_squared():
    only_noise = replace(SensorModel.ideal(), noise=True)
    stds = []
    for factor in (1.0, 2.0):
        scene = make_scene(3, sensor=only_noise.scaled(factor))
        table = ~scene.garment_mask
        err = (scene.depth - scene.depth_true)[table]
        z = scene.depth_true[table]
        stds.append(np.std(err / (z / 0.8) ** 2))
    assert stds[0] == pytest.approx(only_noise.noise_sigma_m, rel=0.15)
    assert stds[1] / stds[0] == pytest.approx(2.0, rel=0.05)


@pytest.mark.parametrize("orientation", ["vertical", "horizontal"])
def test_banding_orientation(orientation):
    sensor = replace(SensorModel.ideal(), banding=True, band_orientation=orientation)
    scene = make_scene(3, sensor=sensor)
    offset = (scene.depth - scene.depth_true) / scene.depth_true**2
    along = 0 if orientation == "vertical" else 1  # constant down each column, or along each row
    assert np.ptp(offset, axis=along).max() < 1e-5
    assert np.ptp(offset) > 0.002


def test_sensor_model_validates():
    with pytest.raises(ValueError, match="band_orientation"):
        SensorModel(band_orientation="diagonal")
    with pytest.raises(ValueError, match="missing_fraction"):
        SensorModel(missing_fraction=1.5)


def test_default_sensor_matches_the_real_frames(real_dir):
    """The generator's defaults reproduce what the real frames show (measured in the README)."""
    real = [sensor_statistics(fs.prepare_depth(fs.load_depth(real_dir / n))) for n in ("cloD00023.png", "cloD01158.png")]
    synth = []
    for seed in range(40, 46):
        scene = make_scene(seed, distance_range=(1.0, 1.15), thickness_range=(0.004, 0.01))
        try:
            synth.append(sensor_statistics(fs.prepare_depth(scene.depth)))
        except fs.FoldsenseError:
            continue
    assert len(synth) >= 4

    def mean(rows, key):
        return float(np.mean([r[key] for r in rows]))

    # real: 0.867 and 0.872 of table neighbours read the same value
    assert mean(synth, "same_neighbour_fraction") == pytest.approx(mean(real, "same_neighbour_fraction"), abs=0.04)
    # real: 2.94e-3 and 2.83e-3 per metre between distinct readings
    assert mean(synth, "step_inverse_m") == pytest.approx(mean(real, "step_inverse_m"), rel=0.1)
    # real: 0.84 and 1.10 mm
    assert 0.6 < mean(synth, "neighbour_diff_mm") < 1.3
    # real: 2.3 and 3.5 mm before artefact removal
    assert 1.5 < mean(synth, "table_sigma_mm") < 4.0
    assert mean(synth, "inner_missing_fraction") < 0.01  # real: none inside the dead bands


# --- files and config ---------------------------------------------------------------------------


def test_save_load_round_trip(tmp_path):
    scene = make_scene(9, n_folds=2)
    path = save_scene(scene, tmp_path / "s.npz")
    with np.load(path, allow_pickle=False) as z:
        for key in ("depth", "garment_mask", "layers", "lower_mask", "axes", "n_folds"):
            assert key in z.files
        assert z["depth"].dtype == np.float32 and z["layers"].shape == (2, 480, 640) and z["axes"].shape == (2, 2, 2)
        assert int(z["n_folds"]) == 2
    back = load_scene(path)
    np.testing.assert_array_equal(back.depth, scene.depth)
    np.testing.assert_array_equal(back.segments, scene.segments)
    assert back.config == scene.config and back.seed == 9 and back.table == scene.table
    assert [s.kind for s in back.noise_sources] == [s.kind for s in scene.noise_sources]
    assert not list(tmp_path.glob("*.part"))


def test_scene_arrays_are_read_only(scene_one_fold):
    with pytest.raises(ValueError):
        scene_one_fold.depth[0, 0] = 0.0


@pytest.mark.parametrize(
    ("overrides", "match"),
    [({"n_folds": 3}, "n_folds"), ({"garment_types": ("cape",)}, "garment_types"), ({"garment_types": ()}, "garment_types")],
)
def test_config_validation(overrides, match):
    with pytest.raises(ValueError, match=match):
        SceneConfig(**overrides)
