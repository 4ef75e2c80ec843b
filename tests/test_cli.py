"""The command line: each subcommand through ``cli.main`` and its library function."""

from __future__ import annotations

import argparse

import cv2
import numpy as np
import pytest

from foldsense import cli
from foldsense.demo import run_demo
from foldsense.synth import load_scene


def test_synth_writes_scenes_and_previews(tmp_path, capsys):
    assert cli.main(["synth", "--n", "2", "--folds", "2", "--seed", "40", "--out", str(tmp_path), "--preview"]) == 0
    assert "wrote 2 scene(s)" in capsys.readouterr().out
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["scene_s0000040.npz", "scene_s0000040.png", "scene_s0000041.npz", "scene_s0000041.png"]
    scene = load_scene(tmp_path / "scene_s0000041.npz")
    assert scene.n_folds == 2 and scene.seed == 41
    assert cv2.imread(str(tmp_path / "scene_s0000040.png")).shape == (480, 1280, 3)


def test_synth_switches_both_ways(tmp_path):
    out = tmp_path / "a"
    cli.main(["synth", "--n", "1", "--folds", "0", "--seed", "3", "--out", str(out), "--no-preview", "--ideal-sensor"])
    scene = load_scene(out / "scene_s0000003.npz")
    assert not list(out.glob("*.png"))
    assert scene.n_folds == 0 and np.isfinite(scene.depth).all()
    noisy = tmp_path / "b"
    cli.main(["synth", "--n", "1", "--seed", "3", "--out", str(noisy), "--no-ideal-sensor", "--noise-scale", "2",
              "--sequential"])
    scene = load_scene(noisy / "scene_s0000003.npz")
    assert scene.config.sensor.noise_sigma_m == pytest.approx(0.002) and scene.config.sequential


def test_synth_draws_scenes_otherwise(tmp_path):
    cli.main(["synth", "--n", "1", "--seed", "5", "--out", str(tmp_path), "--scene", "garment_types=towel",
              "--scene", "flap_fraction=0.47,0.53"])
    scene = load_scene(tmp_path / "scene_s0000005.npz")
    assert scene.garment_type == "towel" and scene.config.flap_fraction == (0.47, 0.53)
    assert 0.47 <= scene.flap_fractions[0] <= 0.53


def test_evaluate_depth_on_scenes_drawn_otherwise(capsys):
    assert cli.main(["evaluate", "depth", "--n", "1", "--first-seed", "412000", "--scene", "thickness_range=0.004,0.01"]) == 0
    out = capsys.readouterr().out
    assert "Scenes drawn with thickness_range = (0.004, 0.01)." in out and "IoU" in out


def test_synth_refuses_zero_scenes(tmp_path):
    with pytest.raises(SystemExit):
        cli.main(["synth", "--n", "0", "--out", str(tmp_path)])


def test_demo_writes_a_picture(tmp_path, capsys):
    assert cli.main(["demo", "--out", str(tmp_path / "demo.png")]) == 0
    text = capsys.readouterr().out
    assert "garment mask IoU" in text and "fold axis" in text and "oriented edges" in text
    assert "found      1 axis(es)" in text and "flap IoU" in text
    # depth | truth | edges | found
    assert cv2.imread(str(tmp_path / "demo.png")).shape == (480, 2560, 3)


def test_run_demo_report(tmp_path):
    report = run_demo(tmp_path / "sub" / "d.png", seed=2, n_folds=2)
    assert report.image_path.is_file()
    assert "2 fold axis(es)" in report.summary


def test_sensor_stats_on_a_real_frame(real_dir, capsys):
    assert cli.main(["sensor-stats", str(real_dir / "cloD01158.png")]) == 0
    out = capsys.readouterr().out
    assert "same_neighbour_fraction=0.87" in out


def test_bad_input_exits_with_status_2(tmp_path, capsys):
    (tmp_path / "x.txt").write_text("no depth here")
    assert cli.main(["sensor-stats", str(tmp_path / "x.txt")]) == 2
    assert "unknown depth file type" in capsys.readouterr().err


def test_evaluate_pipeline_at_another_camera_distance(monkeypatch, capsys):
    import foldsense.evaluate as evaluate

    drawn = []

    def recording(seed, config):
        drawn.append(config.distance_range)
        return make_scene(seed, config)

    make_scene = evaluate.make_scene
    monkeypatch.setattr(evaluate, "make_scene", recording)
    assert cli.main(["evaluate", "pipeline", "--n", "1", "--folds", "1", "--method", "dfs", "--distance", "1.1", "1.2"]) == 0
    assert drawn == [(1.1, 1.2)]
    out = capsys.readouterr().out
    assert "Cameras 1.10-1.20 m above the table." in out and "Table 3" in out
    assert "1 held-out scene (seeds 1,000,000–1,000,000)" in out
    drawn.clear()
    assert cli.main(["evaluate", "pipeline", "--n", "1", "--folds", "1", "--method", "dfs", "--hard", "--distance", "1.1", "1.2"]) == 0
    assert drawn == [(1.1, 1.2)]  # the hard scenes, seen from further away


def test_evaluate_pipeline_on_scenes_drawn_otherwise(monkeypatch, capsys):
    import foldsense.evaluate as evaluate

    drawn = []

    def recording(seed, config):
        drawn.append(config)
        return make_scene(seed, config)

    make_scene = evaluate.make_scene
    monkeypatch.setattr(evaluate, "make_scene", recording)
    args = ["evaluate", "pipeline", "--n", "1", "--folds", "1", "--method", "dfs", "--hard", "--scene", "flap_fraction=0.47,0.53",
            "--scene", "garment_types=towel", "--scene", "hems=false", "--scene", "wrinkles=0"]
    assert cli.main(args) == 0
    (config,) = drawn
    assert config.flap_fraction == (0.47, 0.53) and config.garment_types == ("towel",) and config.hems is False
    assert config.wrinkles == 0.0 and config.thickness_range == (0.0015, 0.003)  # the rest of --hard stands
    assert "Scenes drawn with flap_fraction = (0.47, 0.53), garment_types = ('towel',)" in capsys.readouterr().out


@pytest.mark.parametrize("option, problem", [
    ("flap_fraction=0.6,0.5", "a range MIN,MAX"),
    ("colour=red", "FIELD one of"),
    ("n_folds=2", "FIELD one of"),  # --folds sets it
    ("garment_types=towel,sock", "non-empty subset"),
    ("hems=maybe", "not true or false"),
    ("wrinkles=heavy", "could not convert"),
])
def test_a_bad_scene_option_is_refused_by_name(option, problem):
    with pytest.raises(argparse.ArgumentTypeError, match=problem):
        cli.scene_option(option)


def test_evaluate_pipeline_pairs_the_methods(capsys):
    assert cli.main(["evaluate", "pipeline", "--n", "2", "--folds", "1", "--method", "dfs,graph:unary_only",
                     "--first-seed", "500000"]) == 0
    out = capsys.readouterr().out
    paired = out[out.index("Paired on the same scenes, against `dfs`"):]
    rows = [line for line in paired.splitlines() if line.startswith("| axis") or line.startswith("| upper")]
    assert len(rows) == 2 and all("| graph:unary_only |" in row for row in rows)


def test_evaluate_on_a_validation_range_of_training_seeds(monkeypatch, capsys):
    import foldsense.evaluate as evaluate

    drawn = []

    def recording(seed, config=None, **kwargs):
        drawn.append(seed)
        return make_scene(seed, config, **kwargs)

    make_scene = evaluate.make_scene
    monkeypatch.setattr(evaluate, "make_scene", recording)
    assert cli.main(["evaluate", "pipeline", "--n", "2", "--folds", "1", "--method", "dfs", "--first-seed", "411000"]) == 0
    assert drawn == [411_000, 411_001]
    out = capsys.readouterr().out
    assert "2 scenes of training seeds 411,000–411,001 (not held out)" in out and "held-out" not in out
    drawn.clear()
    assert cli.main(["evaluate", "depth", "--n", "1", "--first-seed", "412000"]) == 0
    assert drawn == [412_000] and "1 scene of training seeds 412,000–412,000" in capsys.readouterr().out
    # a range running from the training seeds into the held-out ones is refused before any scene is drawn
    drawn.clear()
    assert cli.main(["evaluate", "junctions", "--n", "3", "--first-seed", "999999"]) == 2
    assert drawn == [] and "must lie all in the training range" in capsys.readouterr().err


def test_module_entry_point():
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "foldsense", "--version"], capture_output=True, text=True, check=True)
    assert done.stdout.startswith("foldsense ")


def test_train_all_into_a_folder_chains_its_own_models(tmp_path, capsys):
    # a small run: each model is trained on the output of the ones before it, read from the folder
    args = ["train", "--what", "all", "--scenes", "12", "--trees", "4", "--max-depth", "6", "--out", str(tmp_path),
            "--no-progress"]
    assert cli.main(args) == 0
    out = capsys.readouterr().out
    assert "axis SVM" in out and "edge classifier" in out
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == [
        "axis_svm.npz", "dictionary_all.npz", "dictionary_outline.npz", "edge_unary.npz"]
    dictionary, axis_model = cli._models_in(tmp_path)
    assert dictionary.all_junctions.n_trees == 4 and dictionary.all_junctions.metadata["training_config"]["scenes"] == 12
    assert axis_model.coef0 == 1.0 and axis_model.metadata["training_config"]["scenes"] == 12
    assert cli._models_in(tmp_path / "empty") == (None, None)
