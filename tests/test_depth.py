"""The depth stage: validation, loading, table plane, height map, garment mask."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import foldsense as fs
from foldsense.depth import DEPTH_SCALE_TUM
from foldsense.synth import SceneConfig, SensorModel, make_scene

from .conftest import REAL_FRAMES, polygon_mask


def _flat_table(tilt_deg: float = 0.0, distance: float = 0.9) -> np.ndarray:
    k = fs.KINECT
    n = np.array([np.sin(np.radians(tilt_deg)), 0.0, np.cos(np.radians(tilt_deg))])
    return fs.TablePlane.from_normal_distance(n, distance, k).depth((k.height, k.width)).astype(np.float32)


def _table_with_box(height_m: float = 0.01, box=(200, 150, 440, 330)) -> np.ndarray:
    depth = _flat_table(3.0)
    x0, y0, x1, y1 = box
    depth[y0:y1, x0:x1] -= height_m
    return depth


# --- conversion and validation ------------------------------------------------------------


def test_float_metres_pass_through_with_missing_as_nan():
    depth = _table_with_box()
    depth[0, 0], depth[0, 1], depth[0, 2] = 0.0, np.nan, np.inf
    out = fs.as_depth_metres(depth)
    assert out.dtype == np.float32
    assert np.isnan(out[0, :3]).all()
    np.testing.assert_array_equal(out[1:], depth[1:])


@pytest.mark.parametrize(("scale", "dtype"), [(1000.0, np.uint16), (DEPTH_SCALE_TUM, np.uint16), (1000.0, np.int32)])
def test_integer_depth_is_divided_by_its_scale(scale, dtype):
    raw = np.full((48, 64), 4500, dtype=dtype)
    raw[0, 0] = 0
    out = fs.as_depth_metres(raw, depth_scale=scale)
    assert np.isnan(out[0, 0])
    assert out[1, 1] == pytest.approx(4500 / scale)


@pytest.mark.parametrize(
    ("depth", "error", "match"),
    [
        (np.zeros(100, np.float32), fs.DepthShapeError, "2-D"),
        (np.zeros((4, 48, 64), np.float32), fs.DepthShapeError, "2-D"),
        (np.ones((8, 640), np.float32), fs.DepthShapeError, "too small"),
        (np.zeros((0, 640), np.float32), fs.EmptyDepthError, "empty"),
        (np.ones((48, 64), dtype=bool), fs.DepthDtypeError, "dtype"),
        (np.ones((48, 64), dtype=complex), fs.DepthDtypeError, "dtype"),
        (np.full((48, 64), "1.0"), fs.DepthDtypeError, "dtype"),
        (np.full((48, 64), 1.0, dtype=object), fs.DepthDtypeError, "dtype"),
        (np.zeros((48, 64), np.uint16), fs.NoValidDepthError, "no valid"),
        (np.full((48, 64), np.nan, np.float32), fs.NoValidDepthError, "no valid"),
        (np.full((48, 64), -1.0, np.float32), fs.DepthValueError, "negative"),
        (np.full((48, 64), -5, np.int16), fs.DepthValueError, "negative"),
        (np.full((48, 64), 900.0, np.float32), fs.DepthValueError, "millimetres"),
    ],
)
def test_bad_depth_raises_its_own_error(depth, error, match):
    with pytest.raises(error, match=match):
        fs.as_depth_metres(depth)
    with pytest.raises(error, match=match):
        fs.prepare_depth(depth)


def test_errors_are_value_errors():
    assert issubclass(fs.DepthShapeError, ValueError)
    assert issubclass(fs.GarmentTouchesBorderError, fs.InputError)
    assert issubclass(fs.InputError, fs.FoldsenseError)


def test_too_few_valid_pixels():
    depth = _table_with_box()
    depth[:, 20:] = np.nan
    with pytest.raises(fs.NoValidDepthError, match="only"):
        fs.prepare_depth(depth)


@pytest.mark.parametrize("seed", range(4))
def test_bare_table_has_no_garment(seed):
    # noise, quantisation, warp and dead bands of the default sensor; strong sawtooth banding
    # can still raise a false "garment" on an empty table (3 in 40 frames, see the README)
    rng = np.random.default_rng(seed)
    depth = replace(SensorModel(), banding=False).apply(_flat_table(2.0 + 3 * seed).astype(np.float64), rng)
    with pytest.raises(fs.NoGarmentError, match="no garment"):
        fs.prepare_depth(depth)


def test_garment_cut_by_the_image_border():
    depth = _table_with_box(0.01, box=(0, 150, 300, 330))
    with pytest.raises(fs.GarmentTouchesBorderError, match=r"border.*the region found: \d+ px, table noise"):
        fs.prepare_depth(depth)


def test_table_patches_leading_to_the_border_do_not_refuse_the_garment():
    # with the camera square to the table, the sensor's quantisation levels lie on it in
    # patches above the plane; on this scene (training seed) they carried the first mask from the
    # garment to the image's border, and the frame was refused as cut by it
    scene = make_scene(480_226, n_folds=1, tilt_max_deg=0.0)
    frame = fs.prepare_depth(scene.depth)
    truth = scene.garment_mask
    assert (frame.garment_mask & truth).sum() / (frame.garment_mask | truth).sum() > 0.95


def test_garment_cut_by_the_dead_band():
    depth = _table_with_box(0.01, box=(20, 150, 300, 330))
    depth[:, :25] = np.nan  # a dead band that reaches into the garment
    with pytest.raises(fs.GarmentTouchesBorderError, match="dead band"):
        fs.prepare_depth(depth)


def test_garment_a_few_pixels_off_the_dead_band_is_analysed():
    # training seed: the garment lies 12 px below the top dead band; the smoothing carried its
    # height into the band, every threshold's region ran into it, and the frame was refused as cut
    scene = make_scene(478_257, n_folds=1)
    frame = fs.prepare_depth(scene.depth)
    truth = scene.garment_mask
    assert (frame.garment_mask & truth).sum() / (frame.garment_mask | truth).sum() > 0.9


def test_thin_garment_filling_a_warped_table_is_found_by_the_second_reading():
    # training seed: an unfolded 4.4 mm towel over 40 % of the image on a table whose warp and
    # bands stand as high; the default thresholds found no first mask and the warp fit took the
    # towel's height (mask IoU 0.05); the lower thresholds' reading leaves the flatter table
    scene = make_scene(425_026, n_folds=0)
    frame = fs.prepare_depth(scene.depth)
    truth = scene.garment_mask
    assert (frame.garment_mask & truth).sum() / (frame.garment_mask | truth).sum() > 0.9
    assert frame.second_reading
    alone = fs.prepare_depth(scene.depth, params=fs.DepthParams(retry_area_ratio=np.inf, grow_passes=0))
    assert not alone.second_reading
    assert (alone.garment_mask & truth).sum() / (alone.garment_mask | truth).sum() < 0.2  # the first reading alone
    # the third reading, grown from the first on the flattened map, finds the towel as well
    grown = fs.prepare_depth(scene.depth, params=fs.DepthParams(retry_area_ratio=np.inf))
    assert grown.grown_reading and (grown.garment_mask & truth).sum() / (grown.garment_mask | truth).sum() > 0.9


def test_thin_single_layer_the_warp_took_in_is_found_by_the_grown_reading():
    # training seed: 2.1 mm cloth folded once; both first masks held only the double layer, the
    # warp fit leaned on the single layer (1.1 mm high after it against 2.1 mm), and the mask
    # stopped at the flap's rim (IoU 0.40); grown on the flattened map, the table is quieter
    scene = make_scene(416_130, n_folds=1)
    truth = scene.garment_mask

    def iou(frame):
        return (frame.garment_mask & truth).sum() / (frame.garment_mask | truth).sum()

    frame = fs.prepare_depth(scene.depth)
    alone = fs.prepare_depth(scene.depth, params=fs.DepthParams(grow_passes=0))
    assert frame.grown_reading and not alone.grown_reading
    assert iou(frame) > 0.9 and iou(alone) < 0.5
    assert frame.noise_sigma < 0.975 * alone.noise_sigma
    single = truth & ~scene.layers[0] & ~cv2.dilate(scene.layers[0].astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
    assert np.nanmedian(frame.height[single]) > 0.75 * scene.thickness_m > np.nanmedian(alone.height[single])


def test_the_grown_reading_keeps_clear_of_table_relief_by_the_border():
    # training seed: the third reading's first form, growing with a full reading per pass and no
    # border check, took a table blob reaching the image's border through a neck (IoU 0.97 ->
    # 0.70, with a quieter table); the kept form leaves the frame as the first readings had it
    scene = make_scene(411_011, n_folds=2)
    frame = fs.prepare_depth(scene.depth)
    truth = scene.garment_mask
    assert not frame.grown_reading
    assert (frame.garment_mask & truth).sum() / (frame.garment_mask | truth).sum() > 0.95


@pytest.mark.parametrize("relief_to_the_border", [False, True])
def test_the_grown_reading_on_a_constructed_frame(relief_to_the_border):
    """A 2 mm single layer the reading so far left out of its mask (which holds only the 4 mm
    double layer) is grown into, and the table is quieter; a raised patch joined to it by a neck
    and reaching the image's border is table relief, and no growth is taken."""
    from foldsense.depth import _border_contact, _grown_reading, _table_noise

    rng = np.random.default_rng(0)
    height = rng.normal(0.0, 0.0005, (240, 320))
    height[60:181, 60:201] += 0.002  # the single layer
    height[60:121, 60:201] += 0.002  # the double layer
    if relief_to_the_border:
        height[100:141, 200:261] += 0.0015  # a neck ...
        height[40:201, 260:320] += 0.0015  # ... to a patch on the border
    valid = np.ones(height.shape, bool)
    mask = np.zeros(height.shape, bool)
    mask[60:121, 60:201] = True
    noise = _table_noise(height, valid, mask)
    grown = _grown_reading(height, valid, height, mask, noise, 0.8, fs.DepthParams())
    if relief_to_the_border:
        assert grown is None
    else:
        flat, garment, noise_after = grown
        single = np.zeros(height.shape, bool)
        single[60:181, 60:201] = True
        assert (garment & single).sum() / (garment | single).sum() > 0.95
        assert noise_after < 0.94 * noise and _border_contact(garment, valid)[0] == 0


def test_the_warp_is_fitted_again_where_the_garment_reaches_the_first_fits_table():
    # training seed: 2.0 mm cloth whose thin parts the first mask (before the bands were removed)
    # missed, so the first warp fit took some of the cloth for table; the garment found on the
    # flattened map reaches into that table, and the second fit around it finds more of the cloth
    scene = make_scene(405_025, n_folds=1)
    truth = scene.garment_mask

    def iou(frame):
        return (frame.garment_mask & truth).sum() / (frame.garment_mask | truth).sum()

    refit = iou(fs.prepare_depth(scene.depth))
    once = iou(fs.prepare_depth(scene.depth, params=fs.DepthParams(warp_refit_fraction=np.inf)))
    assert refit > 0.9 and refit > once + 0.03


def test_bad_depth_scale():
    with pytest.raises(fs.DepthValueError, match="depth_scale"):
        fs.as_depth_metres(np.ones((48, 64), np.uint16), depth_scale=0)


# --- files -----------------------------------------------------------------------------------


def test_npy_round_trip_metres_and_millimetres(tmp_path):
    depth = _table_with_box()
    np.save(tmp_path / "m.npy", depth)
    np.testing.assert_array_equal(fs.load_depth(tmp_path / "m.npy"), depth)
    mm = np.round(depth * 1000).astype(np.uint16)
    np.save(tmp_path / "mm.npy", mm)
    np.testing.assert_allclose(fs.load_depth(tmp_path / "mm.npy"), mm / 1000.0, atol=1e-6)


def test_npz_round_trip_and_missing_key(tmp_path):
    depth = _table_with_box()
    np.savez(tmp_path / "d.npz", depth=depth, other=np.zeros(3))
    np.testing.assert_array_equal(fs.load_depth(tmp_path / "d.npz"), depth)
    np.savez(tmp_path / "k.npz", frame=depth)
    np.testing.assert_array_equal(fs.load_depth(tmp_path / "k.npz", key="frame"), depth)
    with pytest.raises(fs.DepthFileError, match="no array 'depth'"):
        fs.load_depth(tmp_path / "k.npz")


@pytest.mark.parametrize("scale", [1000.0, DEPTH_SCALE_TUM])
def test_png_round_trip(tmp_path, scale):
    depth = _table_with_box()
    raw = np.round(depth * scale).astype(np.uint16)
    raw[5, 5] = 0
    assert cv2.imwrite(str(tmp_path / "d.png"), raw)
    out = fs.load_depth(tmp_path / "d.png", depth_scale=scale)
    assert np.isnan(out[5, 5])
    # 16-bit PNG keeps the integers exactly: the error is the rounding, half a unit
    assert np.nanmax(np.abs(out - depth)) <= 0.5 / scale + 1e-6


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("d.txt", b"1 2 3", "unknown depth file type"),
        ("d.png", b"not a png", "not a readable PNG"),
    ],
)
def test_bad_files(tmp_path, name, content, match):
    (tmp_path / name).write_bytes(content)
    with pytest.raises(fs.DepthFileError, match=match):
        fs.load_depth(tmp_path / name)


def test_missing_file_and_8_bit_png(tmp_path):
    with pytest.raises(fs.DepthFileError, match="no depth file"):
        fs.load_depth(tmp_path / "absent.png")
    cv2.imwrite(str(tmp_path / "rgb.png"), np.zeros((48, 64, 3), np.uint8))
    with pytest.raises(fs.DepthFileError, match="16-bit"):
        fs.load_depth(tmp_path / "rgb.png")


def test_pickled_npy_is_refused(tmp_path):
    np.save(tmp_path / "obj.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(ValueError, match="pickle"):
        fs.load_depth(tmp_path / "obj.npy")


# --- table plane -------------------------------------------------------------------------------


@pytest.mark.parametrize("tilt", [0.0, 3.0, 7.0, 12.0])
@pytest.mark.parametrize("seed", [1, 2])
def test_plane_fit_on_tilted_tables(tilt, seed):
    config = SceneConfig(n_folds=1, tilt_max_deg=tilt + 1e-9)
    scene = make_scene(seed, config)
    frame = fs.prepare_depth(scene.depth)
    # make_scene draws tilt = tilt_max * sqrt(u); compare with the scene's own truth
    assert frame.table.tilt_deg() == pytest.approx(scene.tilt_deg, abs=0.5)
    n_true, d_true = scene.table.normal_distance()
    n_fit, d_fit = frame.table.normal_distance()
    assert d_fit == pytest.approx(d_true, abs=0.005)
    assert np.degrees(np.arccos(np.clip(n_true @ n_fit, -1, 1))) < 0.5


def test_plane_fit_when_the_garment_covers_most_of_the_view():
    depth = _flat_table(6.0)
    depth[40:440, 60:580] -= 0.008  # 68 % of the image is 8 mm of cloth
    frame = fs.prepare_depth(depth)
    assert frame.table.tilt_deg() == pytest.approx(6.0, abs=0.05)
    assert frame.garment_mask[40:440, 60:580].mean() > 0.99
    assert frame.garment_mask.sum() < 1.01 * 400 * 520

@pytest.mark.parametrize("floor_share", [0.1, 0.4])
def test_the_floor_past_the_tables_edge_is_no_reading(scene_one_fold, floor_share):
    # the table ends in a straight line across the view, the floor 0.75 m further: even where the
    # floor is nearly half the view, the table is the plane, the floor no reading, and the garment
    # the one found on a table filling the view
    scene = scene_one_fold
    cols = np.nonzero(scene.garment_mask.any(axis=0))[0]
    width = int(floor_share * scene.depth.shape[1])
    floor = np.zeros(scene.depth.shape, bool)
    room_left, room_right = cols.min(), scene.depth.shape[1] - 1 - cols.max()
    assert max(room_left, room_right) > width + 10
    if room_left > room_right:
        floor[:, :width] = True
    else:
        floor[:, -width:] = True
    depth = scene.depth.copy()
    depth[floor] += 0.75
    plain, frame = fs.prepare_depth(scene.depth), fs.prepare_depth(depth)
    both = frame.valid & plain.valid
    assert np.quantile(np.abs(frame.height[both] - plain.height[both]), 0.99) < 5e-4
    assert not frame.valid[floor].any()
    assert np.isnan(frame.height[floor]).all()
    g, m = plain.garment_mask, frame.garment_mask
    assert (g & m).sum() / (g | m).sum() > 0.97
    assert frame.noise_sigma == pytest.approx(plain.noise_sigma, rel=0.1)



def test_inverse_depth_plane_is_exact():
    plane = fs.TablePlane.from_normal_distance(np.array([0.1, -0.05, 1.0]), 0.85)
    n, d = plane.normal_distance()
    assert d == pytest.approx(0.85)
    np.testing.assert_allclose(n, np.array([0.1, -0.05, 1.0]) / np.linalg.norm([0.1, -0.05, 1.0]))
    depth = _table_with_box(0.012)
    frame = fs.prepare_depth(depth)
    # a noise-free box of 12 mm on the table: heights exact to a small fraction of a mm
    assert np.nanmedian(frame.height[200:280, 250:400]) == pytest.approx(0.012, abs=2e-4)
    assert np.nanmedian(np.abs(frame.height[frame.valid & ~frame.garment_mask])) < 2e-4


def test_frame_arrays_are_read_only():
    frame = fs.prepare_depth(_table_with_box())
    for arr in (frame.depth, frame.height, frame.garment_mask, frame.valid):
        with pytest.raises(ValueError):
            arr[0, 0] = 1
    assert "DepthFrame(640x480" in repr(frame)


def test_garment_mask_on_synthetic_scene(scene_one_fold):
    frame = fs.prepare_depth(scene_one_fold.depth)
    g, m = scene_one_fold.garment_mask, frame.garment_mask
    assert (g & m).sum() / (g | m).sum() > 0.85
    assert frame.max_dx == pytest.approx(np.ptp(np.nonzero(g.any(axis=0))[0]) + 1, rel=0.05)


def test_band_orientation_is_checked():
    with pytest.raises(ValueError, match="band_orientation"):
        fs.DepthParams(band_orientation="diagonal")


# --- real frames -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", REAL_FRAMES)
def test_real_frames(real_dir, real_reference, name):
    depth = fs.load_depth(real_dir / name)
    frame = fs.prepare_depth(depth)
    ref = real_reference[name]
    core = polygon_mask(frame.shape, ref["core"])
    hull = polygon_mask(frame.shape, ref["hull"])
    m = frame.garment_mask
    assert (m & core).sum() / core.sum() > 0.9  # measured 0.99 (pants), 0.96 (polo)
    assert (m & ~hull).sum() / m.sum() < 0.05  # measured 0.03, 0.003
    # table residual below one quantisation step of the sensor at that depth (q·z², q = 2.9e-3 /m)
    z = float(np.nanmedian(frame.depth))
    assert frame.noise_sigma < 2.9e-3 * z * z  # measured 2.9 mm vs 4.1 mm; 2.1 mm vs 3.2 mm


def test_real_frame_tilts(real_dir):
    tilts = [fs.prepare_depth(fs.load_depth(real_dir / n)).table.tilt_deg() for n in REAL_FRAMES]
    # the pants' table slopes by ~0.5 mm per pixel (README): a tilt of about 10°; the polo's is nearly flat
    assert tilts[0] == pytest.approx(10.4, abs=0.5)
    assert tilts[1] == pytest.approx(1.7, abs=0.5)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_flattened_sigma_reads_the_noise_off_the_quadratic_surface(dtype):
    """The band check's sigma, read at the grid pixels the quadratic was fitted to, is the table's
    noise: within 3 % of the same estimate over every table pixel, cloth left out."""
    from foldsense.depth import _flattened_sigma, _quadratic_surface, _robust_sigma

    rng = np.random.default_rng(3)
    yy, xx = np.mgrid[0:240, 0:320]
    height = (1e-3 * (xx / 320.0) ** 2 - 2e-3 * (yy / 240.0) + rng.normal(0, 5e-4, xx.shape)).astype(dtype)
    height[100:140, 50:300] += 0.01  # "cloth" the table mask leaves out
    height[rng.random(xx.shape) < 0.05] = np.nan
    table = np.isfinite(height) & ~((yy >= 95) & (yy < 145))
    every_pixel = _robust_sigma((height - _quadratic_surface(height, table))[table])
    assert _flattened_sigma(height, table) == pytest.approx(every_pixel, rel=0.03)
    assert 4.5e-4 < every_pixel < 5.5e-4


def test_wide_smoothing_at_half_resolution_follows_the_full_one():
    """The segmentation's wide smoothing, run at half resolution and interpolated back, reads a
    5 mm step on correlated noise with holes within 1 % of the step everywhere (0.8 % measured);
    narrow smoothing is left to the full-resolution filter."""
    from foldsense.depth import _smooth, _smooth_wide

    rng = np.random.default_rng(5)
    height = cv2.GaussianBlur(rng.normal(0, 1e-3, (240, 320)).astype(np.float32), (0, 0), 3)
    height[60:180, 80:250] += 0.005
    height[100:140, 20:60] = np.nan  # a dead patch
    height[rng.random(height.shape) < 0.05] = np.nan
    full, wide = _smooth(height, 4.0), _smooth_wide(height, 4.0)
    both = np.isfinite(full) & np.isfinite(wide)
    assert both.sum() > 0.98 * both.size
    assert np.abs(full - wide)[both].max() < 0.01 * 0.005
    assert np.median(np.abs(full - wide)[both]) < 0.001 * 0.005
    np.testing.assert_array_equal(_smooth_wide(height, 2.0), _smooth(height, 2.0))


def test_border_contact_counts_outline_pixels_beside_the_border_and_dead_bands():
    from foldsense.depth import _border_contact

    mask = np.zeros((60, 80), bool)
    mask[10:30, 0:20] = True  # touches the left border along 20 rows
    valid = np.ones_like(mask)
    contact, length = _border_contact(mask, valid)
    # the outline's 20 pixels in column 0, and its top and bottom rows' pixels in column 1 (beside it)
    assert contact == 20 + 2 and length == 2 * 20 + 2 * 18
    away = np.roll(mask, 30, axis=1)  # columns 30-49
    assert _border_contact(away, valid) == (0, length)
    valid[:, 50:56] = False  # a dead band from the top border to the bottom, beside column 49
    assert _border_contact(away, valid) == (20, length)
    valid[:, 50:56] = True
    valid[20:40, 60:66] = False  # missing pixels that do not reach the border are not outside
    assert _border_contact(np.roll(away, 10, axis=1), valid) == (0, length)
    assert _border_contact(np.zeros_like(mask), valid) == (0, 0)


def test_thinned_at_takes_the_same_values_as_a_boolean_gather():
    from foldsense.raster import thinned, thinned_at

    rng = np.random.default_rng(0)
    image = rng.normal(size=(300, 400))
    for share in (0.01, 0.5, 1.0):
        selection = rng.random(image.shape) < share
        np.testing.assert_array_equal(thinned_at(image, selection), thinned(image[selection]))


@settings(max_examples=300, deadline=None)
@given(
    hnp.arrays(
        dtype=np.float64,
        shape=hnp.array_shapes(min_dims=1, max_dims=2, min_side=1, max_side=60),
        elements=st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, 0.5, np.nan])),
    ),
    st.sampled_from([np.float32, np.float64, np.int64]),
)
def test_median_is_numpys_bit_for_bit(values, dtype):
    from foldsense.raster import median

    values = np.nan_to_num(values).astype(dtype) if dtype is np.int64 else values.astype(dtype)
    got, want = median(values), np.median(values)
    assert type(got) is type(want)
    np.testing.assert_array_equal(got, want)


def test_fill_holes_matches_scipy():
    from scipy import ndimage

    from foldsense.raster import fill_holes

    rng = np.random.default_rng(0)
    for share in (0.2, 0.5, 0.8):
        mask = rng.random((90, 120)) < share
        mask[:, 0] = True  # a region reaching the border
        np.testing.assert_array_equal(fill_holes(mask), ndimage.binary_fill_holes(mask))
        view = mask[5:80:2, 3:110]  # not contiguous
        np.testing.assert_array_equal(fill_holes(view), ndimage.binary_fill_holes(view))


def test_column_trimmed_mean_matches_scipy():
    from scipy.stats import trim_mean

    from foldsense.raster import column_trimmed_mean

    rng = np.random.default_rng(0)
    values = rng.normal(size=(70, 40))
    values[rng.random(values.shape) < 0.3] = np.nan
    values[:, 3] = np.nan
    got = column_trimmed_mean(values, 0.2)
    for j, column in enumerate(values.T):
        finite = column[np.isfinite(column)]
        if finite.size:
            assert got[j] == pytest.approx(trim_mean(finite, 0.2), abs=1e-12)
        else:
            assert np.isnan(got[j])


@pytest.mark.parametrize("seed", range(3))
def test_band_jumps_under_one_quantisation_step_are_removed(seed):
    # the default sensor at 0.8 m: its sawtooth's jumps (2.6 mm · z², ±30 %: 1.2–2.2 mm) are
    # smaller than one quantisation step (1.9 mm); a median of the quantised columns snaps to a
    # whole step or none, so the jumps must be read from trimmed means
    from foldsense.depth import _band_profile

    depth = SensorModel().apply(_flat_table(2.0, 0.8).astype(np.float64), np.random.default_rng(seed))
    valid = np.isfinite(depth)
    plane = fs.fit_table_plane(depth)
    height = np.where(valid, plane.height(np.nan_to_num(depth, nan=0.8), fs.KINECT), np.nan)

    def worst_jump(h: np.ndarray) -> float:
        # the largest change of the column means over 8 columns, off the dead bands; without
        # banding 0.58-0.67 mm (the noise) on these frames
        columns = np.nanmean(h[100:380, 15:-35], axis=0)
        smooth = np.convolve(columns, np.ones(5) / 5, mode="valid")
        return float(np.abs(smooth[8:] - smooth[:-8]).max())

    profile = _band_profile(height, valid, 0, fs.DepthParams().band_jump_m)
    before, after = worst_jump(height), worst_jump(height - profile[None, :])
    assert before > 1.4e-3
    assert after < 1.0e-3 and after < 0.5 * before


# --- a garment mask passed in ---------------------------------------------------------------


def test_given_garment_mask_replaces_the_segmentation_and_the_table_is_still_fitted():
    depth = _table_with_box(0.01)
    mask = np.zeros(depth.shape, np.uint8)
    mask[160:320, 210:430] = 255  # a caller's 8-bit mask, a little inside the box
    frame = fs.prepare_depth(depth, garment_mask=mask)
    assert np.array_equal(frame.garment_mask, mask > 0)
    assert not frame.garment_mask.flags.writeable
    mask[:] = 0  # the frame holds its own copy
    assert frame.garment_mask.sum() == 160 * 220
    # the plane is fitted as without the mask: the box stands 10 mm high, the table at 0
    assert np.nanmedian(frame.height[200:300, 250:400]) == pytest.approx(0.01, abs=0.0005)
    assert abs(np.nanmedian(frame.height[:100, :100])) < 0.0005
    assert frame.table == fs.prepare_depth(depth).table


@pytest.mark.parametrize(
    "mask, error, match",
    [
        (np.ones((10, 10), bool), fs.GarmentMaskError, "shape"),
        (np.ones((480, 640, 3), np.uint8), fs.GarmentMaskError, "shape"),
        (np.full((480, 640), 0.7), fs.GarmentMaskError, "boolean or integer"),
        (np.zeros((480, 640), bool), fs.NoGarmentError, "mask passed in has 0 px"),
    ],
)
def test_unusable_given_garment_mask(mask, error, match):
    with pytest.raises(error, match=match):
        fs.prepare_depth(_table_with_box(0.01), garment_mask=mask)
    assert issubclass(fs.GarmentMaskError, ValueError)


def test_given_garment_mask_reaching_the_border_is_refused():
    mask = np.zeros((480, 640), bool)
    mask[150:330, 0:300] = True
    with pytest.raises(fs.GarmentTouchesBorderError, match="border"):
        fs.prepare_depth(_table_with_box(0.01), garment_mask=mask)


def test_load_mask_png_and_npy(tmp_path):
    mask = np.zeros((480, 640), bool)
    mask[100:200, 150:300] = True
    cv2.imwrite(str(tmp_path / "m.png"), mask.astype(np.uint8) * 255)
    np.save(tmp_path / "m.npy", mask)
    assert np.array_equal(fs.load_mask(tmp_path / "m.png"), mask)
    assert np.array_equal(fs.load_mask(tmp_path / "m.npy"), mask)
    cv2.imwrite(str(tmp_path / "rgb.png"), np.zeros((4, 4, 3), np.uint8))
    np.save(tmp_path / "f.npy", mask.astype(float))
    for name, match in (("rgb.png", "single-channel"), ("f.npy", "boolean or integer"), ("none.png", "no mask file")):
        with pytest.raises(fs.GarmentMaskError, match=match):
            fs.load_mask(tmp_path / name)
    (tmp_path / "m.txt").write_text("1")
    with pytest.raises(fs.GarmentMaskError, match="unknown mask file type"):
        fs.load_mask(tmp_path / "m.txt")


def test_binning_averages_the_readings_of_each_block_and_drops_sparse_ones():
    depth = np.ones((32, 34), np.float32)
    depth[:4, :4] = [[1, 1, 2, 2], [1, np.nan, 2, 2], [np.nan, np.nan, 3, 3], [np.nan, 1, 3, 3]]
    binned, camera = fs.bin_depth(depth, 2, intrinsics=fs.Intrinsics(cx=16.5, cy=15.5, width=34, height=32))
    assert binned.shape == (16, 17) and binned.dtype == np.float32
    # three readings of four average; one of four (under half) is no reading
    np.testing.assert_array_equal(binned[:2, :2], [[1, 2], [np.nan, 3]])
    assert (camera.fx, camera.fy, camera.cx, camera.cy, camera.width, camera.height) == (262.5, 262.5, 8.0, 7.5, 17, 16)
    # uint16 millimetres in, metres out; the columns past the last whole block are dropped
    mm, _ = fs.bin_depth(np.full((33, 33), 900, np.uint16), 2)
    assert mm.shape == (16, 16) and np.allclose(mm, 0.9)


def test_the_binned_camera_projects_a_point_where_the_binned_grid_has_it():
    k = fs.Intrinsics(fx=600.0, fy=610.0, cx=640.3, cy=361.7, width=1280, height=720)
    _, b = fs.bin_depth(np.ones((720, 1280), np.float32), 2, intrinsics=k)
    point = np.array([0.12, -0.07, 0.95])
    u, v = k.fx * point[0] / point[2] + k.cx, k.fy * point[1] / point[2] + k.cy
    np.testing.assert_allclose([b.fx * point[0] / point[2] + b.cx, b.fy * point[1] / point[2] + b.cy],
                               [(u + 0.5) / 2 - 0.5, (v + 0.5) / 2 - 0.5])


@pytest.mark.parametrize("factor", [0, -2, 1.5, True, "2"])
def test_a_bad_binning_factor_raises_its_own_error(factor):
    with pytest.raises(fs.DepthBinningError, match="factor"):
        fs.bin_depth(np.ones((64, 64), np.float32), factor)


def test_binning_into_blocks_larger_than_the_image_allows_raises():
    with pytest.raises(fs.DepthBinningError, match="leaves 12 x 12 px"):
        fs.bin_depth(np.ones((50, 50), np.float32), 4)
    with pytest.raises(fs.DepthBinningError, match="min_valid_share"):
        fs.bin_depth(np.ones((64, 64), np.float32), 2, min_valid_share=0.0)


def test_a_double_size_frame_binned_is_the_frame_again_and_analysed_alike(scene_one_fold):
    scene = scene_one_fold
    big = np.repeat(np.repeat(scene.depth, 2, axis=0), 2, axis=1)
    k = scene.intrinsics
    big_camera = replace(k, fx=2 * k.fx, fy=2 * k.fy, cx=2 * k.cx + 0.5, cy=2 * k.cy + 0.5, width=2 * k.width,
                         height=2 * k.height)
    binned, camera = fs.bin_depth(big, 2, intrinsics=big_camera)
    np.testing.assert_array_equal(binned, scene.depth)
    np.testing.assert_allclose([camera.fx, camera.fy, camera.cx, camera.cy], [k.fx, k.fy, k.cx, k.cy])
    res = fs.analyze(binned, n_folds=1, method="dfs", intrinsics=camera)
    np.testing.assert_allclose(res.axes, fs.analyze(scene.depth, n_folds=1, method="dfs", intrinsics=k).axes)


def test_a_mask_is_binned_by_the_majority_of_each_block():
    mask = np.zeros((33, 34), np.uint8)
    mask[:2, :2] = [[1, 1], [1, 0]]  # three of four: garment
    mask[:2, 2:4] = [[1, 0], [0, 0]]  # one of four: not
    mask[2:4, :2] = [[1, 1], [0, 0]]  # half: garment
    binned = fs.bin_mask(mask, 2, shape=(33, 34))
    assert binned.shape == (16, 17) and binned.dtype == bool
    assert binned[0, 0] and not binned[0, 1] and binned[1, 0] and binned.sum() == 2
    with pytest.raises(fs.GarmentMaskError, match="shape"):
        fs.bin_mask(mask, 2, shape=(32, 34))
    with pytest.raises(fs.GarmentMaskError, match="boolean or integer"):
        fs.bin_mask(mask.astype(float), 2)
    with pytest.raises(fs.DepthBinningError, match="factor"):
        fs.bin_mask(mask, 0)


def test_an_image_on_a_binned_grid_goes_back_onto_the_full_grid():
    from foldsense.raster import blocks, unbinned, unbinned_points

    small = np.arange(6, dtype=np.uint8).reshape(2, 3)
    # a 5 x 7 frame binned by 2 is 2 x 3: the last row and column were dropped and come back zero
    big = unbinned(small, 2, (5, 7))
    assert big.shape == (5, 7) and big[4].sum() == 0 and big[:, 6].sum() == 0
    np.testing.assert_array_equal(blocks(big, 2)[:, 0, :, 0], small)
    # three channels, and a full grid smaller than the repeat: cut
    rgb = unbinned(np.ones((2, 3, 3), np.uint8), 2, (3, 5))
    assert rgb.shape == (3, 5, 3) and rgb.all()
    np.testing.assert_allclose(unbinned_points([[0.0, 0.0], [1.0, 2.0]], 2), [[0.5, 0.5], [2.5, 4.5]])
