"""Training the dictionary (small), classifying with it, and the shipped forests."""

from __future__ import annotations

import numpy as np
import pytest

import foldsense as fs
from foldsense import ModelError
from foldsense.dictionary import FOREST_FILES, N_LABELS, JunctionDictionary, classify_junctions, decode_label
from foldsense.evaluate import EVAL_SEEDS, evaluate_junctions
from foldsense.synth import SceneConfig, make_scene
from foldsense.training import AxisTrainingConfig, TrainingConfig, train_dictionary


@pytest.fixture(scope="module")
def small_dictionary(tmp_path_factory):
    folder = tmp_path_factory.mktemp("models")
    forests = train_dictionary(TrainingConfig(scenes=6, n_estimators=6, max_depth=8), folder, progress=False)
    return folder, forests


def test_training_writes_both_forests_with_their_config(small_dictionary):
    folder, forests = small_dictionary
    assert sorted(p.name for p in folder.iterdir()) == sorted(FOREST_FILES.values())
    for forest in forests.values():
        assert forest.n_trees == 6
        assert forest.metadata["training_config"]["scenes"] == 6
        assert "scikit_learn" in forest.metadata


def test_training_is_reproducible_from_the_seed(small_dictionary, tmp_path):
    _, forests = small_dictionary
    again = train_dictionary(TrainingConfig(scenes=6, n_estimators=6, max_depth=8), progress=False)
    for name in forests:
        np.testing.assert_array_equal(again[name].threshold, forests[name].threshold)


def test_training_seeds_stay_out_of_the_evaluation_range():
    with pytest.raises(ValueError, match="training range"):
        TrainingConfig(first_seed=EVAL_SEEDS.start)
    with pytest.raises(ValueError, match="training range"):
        TrainingConfig(first_seed=EVAL_SEEDS.start - 10, scenes=20)


def test_classify_junctions(small_dictionary):
    folder, _ = small_dictionary
    dictionary = JunctionDictionary.load(folder)
    edges = fs.detect_edges(fs.prepare_depth(make_scene(EVAL_SEEDS.start + 1).depth))
    junctions = fs.find_junctions(edges)
    beliefs = classify_junctions(junctions, dictionary)
    assert beliefs.proba.shape == (len(junctions.triads), N_LABELS)
    np.testing.assert_allclose(beliefs.proba.sum(axis=1), 1.0)
    np.testing.assert_array_equal(beliefs.label, beliefs.proba.argmax(axis=1))
    assert (decode_label(beliefs.label)[0] == beliefs.class_id).all()


def test_rotating_a_triad_rotates_its_reading(small_dictionary):
    """Reading a triad from another first edge changes only the rotation of the answer."""
    folder, _ = small_dictionary
    dictionary = JunctionDictionary.load(folder)
    junctions = fs.find_junctions(fs.detect_edges(fs.prepare_depth(make_scene(3).depth)))
    assert len(junctions.triads)
    rolled = type(junctions)(
        pairs=junctions.pairs, corners=junctions.corners, triads=np.roll(junctions.triads, -1, axis=1),
        triad_corner=junctions.triad_corner, centre=junctions.centre, features=np.roll(junctions.features, -1, axis=1),
    )
    a, b = classify_junctions(junctions, dictionary), classify_junctions(rolled, dictionary)
    np.testing.assert_array_equal(a.class_id, b.class_id)
    cid, rot_a = decode_label(a.label)
    _, rot_b = decode_label(b.label)
    moved = cid != 0
    np.testing.assert_array_equal((rot_a[moved] - 1) % 3, rot_b[moved])


def test_evaluate_junctions_prints_table_1(small_dictionary):
    folder, _ = small_dictionary
    report = evaluate_junctions(3, dictionary=JunctionDictionary.load(folder))
    text = report.markdown()
    assert "| classification (paper) | 71.5% | 84.6% | – |" in text and "Confusion" in text
    assert len(report.true) == len(report.pred) == len(report.outline)


def test_missing_model_folder(tmp_path):
    with pytest.raises(ModelError, match="no model file"):
        JunctionDictionary.load(tmp_path)


def test_the_shipped_dictionary_loads():
    dictionary = JunctionDictionary.default()
    for forest in (dictionary.all_junctions, dictionary.outline_junctions):
        assert forest.n_trees == 160
        config = forest.metadata["training_config"]
        assert config["first_seed"] + config["scenes"] <= EVAL_SEEDS.start


def test_axis_svm_and_edge_model_train_and_load(tmp_path):
    from foldsense.axis import AXIS_MODEL_FILE, AxisModel
    from foldsense.graph import EDGE_MODEL_FILE, EdgeUnaryModel
    from foldsense.training import AxisTrainingConfig, GraphTrainingConfig, train_axis_model, train_edge_model

    svm = train_axis_model(AxisTrainingConfig(scenes=12, c_grid=(1.0,)), tmp_path, progress=False)
    back = AxisModel.load(tmp_path / AXIS_MODEL_FILE)
    assert back.metadata["candidates"] == svm.metadata["candidates"] > 0 and back.metadata["true_axes"] > 0
    x = np.random.default_rng(0).normal(size=(5, len(back.offset)))
    np.testing.assert_array_equal(back.probability(x), svm.probability(x))
    edge = train_edge_model(GraphTrainingConfig(scenes=9), tmp_path, progress=False)
    again = EdgeUnaryModel.load(tmp_path / EDGE_MODEL_FILE)
    np.testing.assert_array_equal(again.pair_table, edge.pair_table)
    p = again.probability(np.zeros((3, len(again.mean))))
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    with pytest.raises(ValueError, match="training range"):
        GraphTrainingConfig(first_seed=EVAL_SEEDS.start)


def test_graph_temperatures_are_scored_on_training_scenes():
    from foldsense.training import fit_graph_temperatures

    fit = fit_graph_temperatures({1: range(470_000, 470_003)}, grid=(1.0, 4.0), beta_grid=(0.0, 0.05), progress=False)
    assert fit["scenes"] == 3 and fit["edges"] > 0
    assert set(fit["brier"]) == {1.0, 4.0} and set(fit["axes_right"]) == {0.0, 0.05}
    for t in (1.0, 4.0):
        assert 0.0 <= fit["brier"][t] <= 2.0 and 0.0 <= fit["ece_upper"][t] <= 1.0 and fit["nll"][t] >= 0.0
    assert fit["best"]["marginal_temperature_brier"] == min(fit["brier"], key=fit["brier"].get)
    assert all(0.0 <= v <= 1.0 for v in fit["axes_right"].values())
    with pytest.raises(ValueError, match="training range"):
        fit_graph_temperatures({1: range(1_000_000, 1_000_002)}, progress=False)  # evaluation seeds


def test_training_scenes_follow_the_configs_camera_distance():
    from foldsense.training import _analysed_scenes

    config = AxisTrainingConfig(scenes=3, distance_range=(1.15, 1.25))
    seen = 0
    for scene, *_ in _analysed_scenes(range(config.first_seed, config.first_seed + config.scenes), False,
                                      distance_range=config.distance_range):
        _, distance = scene.table.normal_distance(scene.intrinsics)
        assert 1.15 <= distance <= 1.25
        seen += 1
    assert seen >= 2
    assert AxisTrainingConfig().distance_range == SceneConfig().distance_range  # the default: the generator's
