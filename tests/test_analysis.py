"""The public call ``foldsense.analyze``: its result contract, clean scenes end to end, bad input."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

import foldsense as fs
from foldsense.cli import main
from foldsense.evaluate import score_scene
from foldsense.synth import make_scene


@pytest.fixture(scope="module")
def clean_scenes():
    """Flat, pocket-free cloth of 4–10 mm, seeds apart from every training and evaluation range."""
    return [make_scene(s, n_folds=1, thickness_range=(0.004, 0.010), wrinkles=0.0, pocket_probability=0.0)
            for s in range(500_000, 500_012)]


@pytest.fixture(scope="module")
def result(scene_one_fold):
    return fs.analyze(scene_one_fold.depth, n_folds=1, method="dfs")


def test_result_contract(result, scene_one_fold):
    h, w = scene_one_fold.depth.shape
    n = len(result.edges)
    assert result.method == "dfs" and result.n_folds == 1
    assert result.upper_prob.dtype == np.float32 and ((result.upper_prob > 0.5) == result.upper_mask).all()
    assert len(result.axes) == 1 and len(result.layers) == 1 and len(result.axis_probability) == 1
    (x1, y1), (x2, y2) = result.axes[0]
    assert all(isinstance(v, float) for v in (x1, y1, x2, y2))
    for mask in (*result.layers, result.upper_mask, result.lower_mask, result.garment_mask):
        assert mask.shape == (h, w) and mask.dtype == bool
    assert not (result.upper_mask & result.lower_mask).any()
    assert ((result.upper_mask | result.lower_mask) == result.garment_mask).all()
    assert result.edges.shape == (n, 2, 2) and len(result.labels) == n
    assert set(result.labels) <= set(fs.LABEL_NAMES) and fs.LABEL_NAMES == ("axis", "upper", "lower", "noise")
    assert result.marginals.shape == (n, 4)
    np.testing.assert_allclose(result.marginals.sum(axis=1), 1.0)
    assert [fs.LABEL_NAMES[i] for i in result.marginals.argmax(axis=1)] == list(result.labels)
    assert isinstance(result.junctions, fs.Junctions)
    assert {"depth", "edges", "junctions", "dictionary", "axis", "search", "layers", "total"} <= set(result.timings_ms)
    assert result.timings_ms["total"] >= result.timings_ms["depth"] > 0
    json.dumps(result.to_dict())  # JSON-ready


@pytest.mark.parametrize(("method", "min_axes", "min_flaps"), [("dfs", 12, 10), ("graph", 12, 10)])
def test_clean_scenes_end_to_end(clean_scenes, method, min_axes, min_flaps):
    outcomes = []
    for scene in clean_scenes:
        try:
            outcomes.append(score_scene(scene, fs.analyze(scene.depth, n_folds=1, method=method)))
        except fs.GarmentTouchesBorderError:
            continue
    axes = sum(o.axes_matched for o in outcomes)
    flaps = sum(o.flaps_correct for o in outcomes)
    # the floors are the last measurement (the models trained on 1000 scenes, the edges' 3 px
    # Douglas-Peucker floor, the bands' jumps read from trimmed means, the depth stage's thinner
    # sampling, one warp fit and squares for its ellipses, the models retrained on it): 12
    # analysed; dfs 12 axes right and 10 flaps with IoU >= 0.8, graph 12 and 10 (with the thinner
    # sampling alone dfs and graph 9, 500,003 at 0.787; before it dfs 10; with the bands' medians
    # dfs 9 and graph 10, graph's 500,003 at 0.822; with the 2 px floor dfs 10 and graph 9; with the
    # 300-scene models graph 8)
    assert len(outcomes) >= 12
    assert axes >= min_axes
    assert flaps >= min_flaps


@pytest.mark.parametrize("method", ["dfs", "graph"])
def test_a_chain_flap_off_the_double_layer_is_cut_back_to_it(method):
    # a training scene whose chain walks on around the lower layer's single cloth beside the flap
    # (its flap alone: IoU 0.62 with the true one); the double layer cuts it back
    scene = make_scene(400_021, n_folds=1)
    res = fs.analyze(scene.depth, n_folds=1, method=method, intrinsics=scene.intrinsics)
    assert res.flap_sources[0].endswith("+height")
    flap, true = res.layers[0], scene.layers[0]
    assert (flap & true).sum() / (flap | true).sum() > 0.9
    assert not (flap & ~res.garment_mask).any()
    assert res.polygons[0].shape[1] == 2 and len(res.polygons[0]) >= 4


def test_uint16_millimetres_give_the_same_axes(scene_one_fold, result):
    mm = np.nan_to_num(scene_one_fold.depth * 1000.0).round().astype(np.uint16)
    again = fs.analyze(mm, n_folds=1, method="dfs")
    assert len(again.axes) == 1
    assert fs.axis.segment_hausdorff(again.axes[0], result.axes[0]) < 5.0


def test_unknown_count_and_zero_folds(scene_one_fold):
    none = fs.analyze(scene_one_fold.depth, n_folds=0)
    assert none.axes == [] and not none.upper_mask.any() and (none.lower_mask == none.garment_mask).all()
    assert set(none.labels) <= {"lower", "noise"}
    unknown = fs.analyze(scene_one_fold.depth)
    assert unknown.n_folds is None and all(p > 0.5 for p in unknown.axis_probability)


@pytest.mark.parametrize("method", ["dfs", "graph"])
def test_the_unfolded_real_garments_show_no_fold(real_dir, method):
    # the negatives: pants and a crumpled polo shirt lying unfolded (a waistband, seams
    # and wrinkles the traps), read with the fold count unknown
    for name in ("cloD00023.png", "cloD01158.png"):
        res = fs.analyze(fs.load_depth(real_dir / name), method=method)
        assert res.axes == [] and not res.upper_mask.any(), name
        assert res.garment_mask.sum() > 20_000  # the garment was found, and nothing on it read as a fold


def test_bad_input_through_analyze(scene_one_fold):
    with pytest.raises(fs.DepthShapeError):
        fs.analyze(np.zeros(10))
    with pytest.raises(fs.DepthDtypeError):
        fs.analyze(np.zeros((48, 64), complex))
    with pytest.raises(fs.NoValidDepthError):
        fs.analyze(np.full((480, 640), np.nan))
    with pytest.raises(fs.MethodError, match="unknown method"):
        fs.analyze(scene_one_fold.depth, method="magic")
    with pytest.raises(fs.MethodError):
        fs.analyze(scene_one_fold.depth, n_folds=-1)
    with pytest.raises(ValueError):  # every input error is a ValueError too
        fs.analyze(np.zeros((480, 640, 3)))


def test_depth_params_reach_the_depth_stage(scene_one_fold):
    from foldsense.synth import SceneConfig, SensorModel

    with pytest.raises(fs.NoGarmentError, match="need 10000000"):
        fs.analyze(scene_one_fold.depth, depth_params=fs.DepthParams(min_garment_area_px=10_000_000))
    # a sensor whose bands run along the rows: told so, the depth stage flattens the table more
    scene = make_scene(101, SceneConfig(n_folds=1, thickness_range=(0.003, 0.010),
                                        sensor=replace(SensorModel(), band_orientation="horizontal")))
    default = fs.analyze(scene.depth, n_folds=1, method="dfs")
    told = fs.analyze(scene.depth, n_folds=1, method="dfs", depth_params=fs.DepthParams(band_orientation="horizontal"))
    assert told.frame.noise_sigma < 0.97 * default.frame.noise_sigma  # measured 1.85 against 1.95 mm


def test_analyze_command(tmp_path, scene_one_fold, capsys):
    path = tmp_path / "frame.npy"
    np.save(path, scene_one_fold.depth)
    out, js = tmp_path / "overlay.png", tmp_path / "result.json"
    assert main(["analyze", str(path), "--folds", "1", "--out", str(out), "--json", str(js)]) == 0
    assert out.stat().st_size > 0
    data = json.loads(js.read_text())
    assert len(data["axes"]) == 1 and len(data["labels"]) == len(data["edges"]) == len(data["marginals"])
    assert "axis" in capsys.readouterr().out
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros(5))
    assert main(["analyze", str(bad), "--json", str(tmp_path / "never.json")]) == 2
    assert not (tmp_path / "never.json").exists()


def test_analyze_command_with_intrinsics_and_bands(tmp_path, scene_one_fold, capsys):
    path = tmp_path / "frame.npy"
    np.save(path, scene_one_fold.depth)
    k = scene_one_fold.intrinsics
    js = tmp_path / "result.json"
    args = ["analyze", str(path), "--folds", "1", "--method", "dfs", "--json", str(js)]
    assert main(args + ["--intrinsics", str(k.fx), str(k.fy), str(k.cx), str(k.cy), "--bands", "vertical"]) == 0
    expected = fs.analyze(scene_one_fold.depth, n_folds=1, method="dfs", intrinsics=k)
    assert json.loads(js.read_text())["axes"] == [[list(end) for end in axis] for axis in expected.axes]
    assert main(args + ["--bands", "none"]) == 0
    none = fs.analyze(scene_one_fold.depth, n_folds=1, method="dfs", depth_params=fs.DepthParams(band_orientation="none"))
    assert json.loads(js.read_text())["axes"] == [[list(end) for end in axis] for axis in none.axes]
    capsys.readouterr()
    assert main(args[:2] + ["--intrinsics", "0", "525", "319.5", "239.5"]) == 2
    assert "focal lengths" in capsys.readouterr().err


def test_intrinsics_are_checked():
    with pytest.raises(fs.IntrinsicsError, match="focal"):
        fs.Intrinsics(fx=-1.0)
    with pytest.raises(fs.IntrinsicsError, match="principal point"):
        fs.Intrinsics(cx=float("nan"))
    with pytest.raises(ValueError, match="image size"):  # an InputError, so a ValueError too
        fs.Intrinsics(width=0)


def test_graph_method_contract(scene_one_fold):
    res = fs.analyze(scene_one_fold.depth, n_folds=1, method="graph", graph="full")
    assert res.method == "graph" and len(res.axes) == 1
    assert fs.analyze(scene_one_fold.depth, n_folds=1).method == "graph"  # the default
    np.testing.assert_allclose(res.marginals.sum(axis=1), 1.0, atol=1e-9)
    assert res.upper_prob.shape == res.garment_mask.shape
    assert 0.0 <= float(res.upper_prob.min()) and float(res.upper_prob.max()) <= 1.0
    assert not res.upper_prob[~res.garment_mask].any()
    gr = res.graph_result
    # the MAP hypothesis's flaps are the result's layers: there P(flap) is at least its posterior
    w_map = float(gr.hypothesis_probability[list(gr.hypotheses).index(gr.chosen)])
    assert res.upper_mask.any() and float(res.upper_prob[res.upper_mask].min()) >= w_map - 1e-6
    assert gr.treewidth >= 1 and gr.path.startswith("exact")
    np.testing.assert_allclose(gr.hypothesis_probability.sum(), 1.0)
    # the MAP labels the chosen axis's edges "axis" and no other edge
    axis_edges = {e for run in gr.axes for e in run}
    assert {i for i, name in enumerate(res.labels) if name == "axis"} == axis_edges
    assert "graph" in res.timings_ms
    with pytest.raises(fs.SpecError):
        fs.analyze(scene_one_fold.depth, method="graph", graph="no_such_model")


def test_graph_fallback_when_the_treewidth_is_too_large(scene_one_fold, tmp_path):
    spec = tmp_path / "narrow.toml"
    spec.write_text('[model]\nname = "narrow"\n[parameters]\nmax_treewidth = 1\nmax_live = 6\n')
    res = fs.analyze(scene_one_fold.depth, n_folds=1, method="graph", graph=spec)
    gr = res.graph_result
    assert gr.path != "exact" and gr.treewidth <= 1
    np.testing.assert_allclose(res.marginals.sum(axis=1), 1.0, atol=1e-9)
    assert len(res.axes) == 1


@pytest.mark.parametrize("method", ["dfs", "graph"])
def test_a_given_garment_mask_is_the_result_s_garment(scene_one_fold, result, method):
    truth = scene_one_fold.garment_mask
    res = fs.analyze(scene_one_fold.depth, n_folds=1, method=method, garment_mask=truth)
    assert np.array_equal(res.garment_mask, truth)
    assert np.array_equal(res.upper_mask | res.lower_mask, truth) and not (res.upper_mask & res.lower_mask).any()
    outcome, own = score_scene(scene_one_fold, res), score_scene(scene_one_fold, result)
    # the same axis and flap as with the depth stage's own mask (IoU 0.91 with the truth here);
    # this flap is a hard one either way (measured 0.62 against 0.61)
    assert outcome.axes_matched == own.axes_matched == 1
    assert fs.axis.segment_hausdorff(res.axes[0], result.axes[0]) < 5.0
    assert abs(outcome.flap_iou[0] - own.flap_iou[0]) < 0.05
    with pytest.raises(fs.GarmentMaskError, match="shape"):
        fs.analyze(scene_one_fold.depth, garment_mask=truth[:-1])


def test_analyze_command_with_a_mask_file(tmp_path, scene_one_fold, capsys):
    import cv2

    depth, mask = tmp_path / "frame.npy", tmp_path / "mask.png"
    np.save(depth, scene_one_fold.depth)
    cv2.imwrite(str(mask), scene_one_fold.garment_mask.astype(np.uint8) * 255)
    js = tmp_path / "result.json"
    assert main(["analyze", str(depth), "--folds", "1", "--mask", str(mask), "--json", str(js)]) == 0
    assert len(json.loads(js.read_text())["axes"]) == 1
    cv2.imwrite(str(mask), np.zeros((4, 4), np.uint8))
    assert main(["analyze", str(depth), "--mask", str(mask), "--json", str(tmp_path / "never.json")]) == 2
    assert "shape" in capsys.readouterr().err and not (tmp_path / "never.json").exists()


def test_evaluation_with_the_true_garment_masks():
    from foldsense.evaluate import evaluate_pipeline

    report = evaluate_pipeline(2, method="dfs", true_mask=True)
    assert report.true_mask and "true garment masks given" in report.markdown()
    assert report.rates()["scenes"] == 2 and not evaluate_pipeline(1, method="dfs").true_mask


def test_methods_side_by_side_on_the_same_scenes():
    from foldsense.evaluate import evaluate_methods, paired_markdown, side_by_side_markdown

    reports = evaluate_methods(2, methods=("dfs", "graph:no_triads"), n_folds=1)
    assert list(reports) == ["dfs", "graph:no_triads"]
    seeds = [[o.seed for o in r.outcomes] for r in reports.values()]
    assert seeds[0] == seeds[1] and len(seeds[0]) == 2
    for report in reports.values():
        rates = report.rates()
        assert 0.0 <= rates["axis_at_least_one"] <= 1.0 and rates["scenes"] == 2
        assert "Table 3" in report.markdown() and "Calibration" in report.markdown()
        assert 0.0 <= rates["upper_ece"] <= 1.0 and rates["upper_edges"] > 0
    table = side_by_side_markdown(reports)
    assert "| dfs |" in table and "| graph:no_triads |" in table and "| paper |" in table
    for report in reports.values():
        rates, hits = report.rates(), report.per_scene()
        assert all(rates[row] == pytest.approx(h.mean()) for row, h in hits.items())
    paired = paired_markdown(reports)
    assert paired.count("| graph:no_triads |") == 2  # one fold: the axis and upper rows


def test_paired_difference_counts_the_discordant_scenes_and_brackets_the_difference():
    from scipy.stats import binomtest

    from foldsense.evaluate import paired_difference

    # 100 scenes: 14 right for the method alone, 4 for the baseline alone, 60 for both
    baseline = np.r_[np.ones(64, bool), np.zeros(36, bool)]
    method = np.r_[np.ones(60, bool), np.zeros(4, bool), np.ones(14, bool), np.zeros(22, bool)]
    d = paired_difference(baseline, method)
    assert (d.n, d.method_only, d.baseline_only) == (100, 14, 4)
    assert (d.baseline_rate, d.method_rate, d.difference) == pytest.approx((0.64, 0.74, 0.10))
    assert d.p_value == pytest.approx(binomtest(14, 18, 0.5).pvalue) and d.p_value < 0.05
    # the paired bootstrap's interval: about ±1.96 · sqrt((14 + 4)/100 - 0.1²)/sqrt(100) around 0.10
    half = 1.96 * np.sqrt((0.18 - 0.01) / 100)
    assert d.low == pytest.approx(0.10 - half, abs=0.015) and d.high == pytest.approx(0.10 + half, abs=0.015)
    same = paired_difference(baseline, baseline)
    assert (same.difference, same.low, same.high, same.p_value) == (0.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="equally long"):
        paired_difference(baseline, method[:-1])


def test_the_hard_scenes_are_thin_wrinkled_noisy_and_holed():
    from foldsense.evaluate import hard_config
    from foldsense.synth import SceneConfig

    hard, default = hard_config(2), SceneConfig(n_folds=2)
    assert hard.n_folds == 2 and hard.thickness_range == (0.0015, 0.003) and hard.wrinkles == 3 * default.wrinkles
    assert hard.sensor.noise_sigma_m == pytest.approx(2 * default.sensor.noise_sigma_m)
    assert hard.sensor.missing_fraction == pytest.approx(0.10)
    scene = make_scene(1_000_000, hard)
    assert 0.0015 <= scene.thickness_m <= 0.003
    clean = make_scene(1_000_000, replace(hard, sensor=replace(hard.sensor, missing_fraction=0.0)))
    extra = np.isnan(scene.depth).mean() - np.isnan(clean.depth).mean()
    assert 0.07 < extra < 0.11  # 10 % of the pixels, less those already missing


def test_expected_calibration_error():
    from foldsense.evaluate import expected_calibration_error

    rng = np.random.default_rng(0)
    p = rng.uniform(0, 1, 200_000)
    assert expected_calibration_error(p, rng.uniform(0, 1, p.size) < p) < 0.01  # calibrated
    assert expected_calibration_error(np.ones(10), np.zeros(10, bool)) == pytest.approx(1.0)
    assert expected_calibration_error(np.full(4, 0.75), np.array([1, 1, 1, 0], bool)) == pytest.approx(0.0)
    assert np.isnan(expected_calibration_error(np.zeros(0), np.zeros(0, bool)))


def test_analyze_command_bins_a_large_frame(tmp_path, scene_one_fold, capsys):
    big = np.repeat(np.repeat(scene_one_fold.depth, 2, axis=0), 2, axis=1)
    path, js = tmp_path / "big.npy", tmp_path / "result.json"
    np.save(path, big)
    k = scene_one_fold.intrinsics
    camera = [str(v) for v in (2 * k.fx, 2 * k.fy, 2 * k.cx + 0.5, 2 * k.cy + 0.5)]
    assert main(["analyze", str(path), "--folds", "1", "--method", "dfs", "--json", str(js), "--bin", "2",
                 "--intrinsics", *camera]) == 0
    assert "binned 1280x960 by 2 to 640x480" in capsys.readouterr().out
    expected = fs.analyze(scene_one_fold.depth, n_folds=1, method="dfs", intrinsics=k)
    np.testing.assert_allclose(json.loads(js.read_text())["axes"], expected.axes)
    assert main(["analyze", str(path), "--bin", "0", "--json", str(tmp_path / "never.json")]) == 2
    assert not (tmp_path / "never.json").exists()


def _double(scene):
    """The scene's frame at twice the size (each pixel a 2 × 2 block) and the camera that sees it."""
    k = scene.intrinsics
    camera = replace(k, fx=2 * k.fx, fy=2 * k.fy, cx=2 * k.cx + 0.5, cy=2 * k.cy + 0.5, width=2 * k.width,
                     height=2 * k.height)
    return np.repeat(np.repeat(scene.depth, 2, axis=0), 2, axis=1), camera


def _up(mask):
    return np.repeat(np.repeat(mask, 2, axis=0), 2, axis=1)


@pytest.mark.parametrize("method", ["dfs", "graph"])
def test_a_frame_twice_the_kinects_size_is_binned_and_its_results_mapped_back(scene_one_fold, method):
    big, camera = _double(scene_one_fold)
    small = fs.analyze(scene_one_fold.depth, n_folds=1, method=method, intrinsics=scene_one_fold.intrinsics)
    res = fs.analyze(big, n_folds=1, method=method, intrinsics=camera)
    assert (small.bin_factor, res.bin_factor) == (1, 2)
    np.testing.assert_allclose(res.axes, (np.asarray(small.axes) + 0.5) * 2 - 0.5)
    np.testing.assert_allclose(res.edges, (small.edges + 0.5) * 2 - 0.5)
    for a, b in zip(res.layers, small.layers, strict=True):
        np.testing.assert_array_equal(a, _up(b))
    for name in ("upper_mask", "lower_mask", "garment_mask", "upper_prob"):
        np.testing.assert_array_equal(getattr(res, name), _up(getattr(small, name)))
    assert res.marginals.shape == small.marginals.shape and res.labels == small.labels
    assert res.frame.height.shape == (480, 640)  # the stages' own outputs stay on the binned grid
    assert res.to_dict()["bin_factor"] == 2 and "binned by 2" in repr(res) and "binned" not in repr(small)
    from foldsense import plot

    overlay = plot.analysis_overlay(res)  # drawn on the input's grid
    assert overlay.shape[0] >= 960 and overlay.shape[1] >= 2 * 1280


def test_binning_is_off_with_no_working_width_and_takes_a_full_size_mask(scene_one_fold):
    big, camera = _double(scene_one_fold)
    raw = fs.analyze(big, n_folds=1, method="dfs", intrinsics=camera, working_width_px=None)
    assert raw.bin_factor == 1 and raw.frame.height.shape == (960, 1280)
    masked = fs.analyze(big, n_folds=1, method="dfs", intrinsics=camera, garment_mask=_up(scene_one_fold.garment_mask))
    told = fs.analyze(scene_one_fold.depth, n_folds=1, method="dfs", intrinsics=scene_one_fold.intrinsics,
                      garment_mask=scene_one_fold.garment_mask)
    np.testing.assert_array_equal(masked.garment_mask, _up(told.garment_mask))
    np.testing.assert_allclose(masked.axes, (np.asarray(told.axes) + 0.5) * 2 - 0.5)
    with pytest.raises(fs.GarmentMaskError, match="shape"):
        fs.analyze(big, garment_mask=scene_one_fold.garment_mask)
    with pytest.raises(fs.DepthBinningError, match="working_width_px"):
        fs.analyze(big, working_width_px=8)


def test_the_working_bin_factor():
    from foldsense.analysis import working_bin_factor

    assert [working_bin_factor(s, 640) for s in ((480, 640), (480, 848), (480, 959), (480, 960), (720, 1280), (1080, 1920))] \
        == [1, 1, 1, 2, 2, 3]
    assert working_bin_factor((960, 1280), None) == 1 and working_bin_factor((960, 1280), 320) == 4
    # never below the depth stage's 16 px a side: such a strip is refused as the strip it is
    assert working_bin_factor((20, 2000), 640) == 1 and working_bin_factor((40, 2000), 640) == 2
    with pytest.raises(fs.NoGarmentError):
        fs.analyze(np.full((20, 2000), 0.9, np.float32))


def test_a_scene_rendered_at_twice_the_size_is_scored_on_its_own_grid():
    # rendered natively at 1280 x 960 (the focal lengths doubled): analyze bins it, and score_scene
    # maps the candidates and edges of the binned grid back before matching them to the truth
    camera = fs.Intrinsics(fx=1050.0, fy=1050.0, cx=639.5, cy=479.5, width=1280, height=960)
    scene = make_scene(103, n_folds=1, thickness_range=(0.003, 0.010), intrinsics=camera)
    res = fs.analyze(scene.depth, n_folds=1, method="dfs", intrinsics=camera)
    outcome = score_scene(scene, res)
    assert res.bin_factor == 2 and res.layers[0].shape == (960, 1280)
    assert (outcome.axes_matched, outcome.flaps_correct) == (1, 1)
    assert outcome.candidate_truth.any()
    # the edges on the binned grid, matched unmapped, would meet no flap segment at all
    from foldsense.truth import match_edges
    from foldsense.types import Label

    assert outcome.upper_truth.sum() >= 3
    assert not (match_edges(res.edge_set, scene).label == int(Label.UPPER)).any()
