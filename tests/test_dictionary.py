"""The dictionary forest as plain arrays: same predictions as scikit-learn, safe files."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from sklearn.ensemble import RandomForestClassifier

from foldsense import ModelError
from foldsense.dictionary import N_LABELS, PackedForest


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(600, 10))
    y = (x[:, 0] > 0).astype(int) * 4 + (x[:, 3] > 0.5) + 2 * (x[:, 6] < -0.5)  # targets among 0..7
    forest = RandomForestClassifier(n_estimators=12, max_depth=8, random_state=0).fit(x, y)
    return forest, rng.normal(size=(200, 10))


def test_packed_forest_predicts_like_scikit_learn(fitted):
    forest, x = fitted
    packed = PackedForest.from_sklearn(forest, {"seed": 0})
    expected = np.zeros((len(x), N_LABELS))
    expected[:, forest.classes_] = forest.predict_proba(x)
    np.testing.assert_allclose(packed.predict_proba(x), expected, atol=1e-6)
    assert packed.n_trees == 12 and packed.predict_proba(np.zeros((0, 10))).shape == (0, N_LABELS)


def test_many_rows_are_walked_a_block_of_trees_at_a_time_to_the_same_numbers():
    """From 400 rows the forest is walked 16 trees at a time and its leaves summed tree by tree (a
    noisy real frame's thousands of junction candidates); the probabilities are bit for bit those
    of the small-batch walk, and scikit-learn's."""
    rng = np.random.default_rng(1)
    train = rng.normal(size=(600, 10))
    labels = (train[:, 0] > 0) * 3 + (train[:, 5] > 0.3)
    forest = RandomForestClassifier(n_estimators=40, max_depth=8, random_state=0).fit(train, labels)
    x = rng.normal(size=(900, 10))
    packed = PackedForest.from_sklearn(forest, {"seed": 0})
    small_batches = np.concatenate([packed.predict_proba(x[i : i + 100]) for i in range(0, len(x), 100)])
    np.testing.assert_array_equal(packed.predict_proba(x), small_batches)
    expected = np.zeros((len(x), N_LABELS))
    expected[:, forest.classes_] = forest.predict_proba(x)
    np.testing.assert_allclose(packed.predict_proba(x), expected, atol=1e-6)


def test_save_load_gives_identical_predictions(fitted, tmp_path):
    forest, x = fitted
    packed = PackedForest.from_sklearn(forest, {"seed": 0, "note": "test"})
    path = packed.save(tmp_path / "forest.npz")
    back = PackedForest.load(path)
    np.testing.assert_array_equal(back.predict_proba(x), packed.predict_proba(x))
    assert back.metadata == {"seed": 0, "note": "test"}
    assert not list(tmp_path.glob("*.part"))


def _rewrite(path, out, change):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    change(arrays)
    np.savez(out, **arrays)
    return out


def test_a_changed_file_is_refused(fitted, tmp_path):
    path = PackedForest.from_sklearn(fitted[0]).save(tmp_path / "forest.npz")

    def nudge(arrays):
        arrays["threshold"] = arrays["threshold"] + 1e-3

    with pytest.raises(ModelError, match="SHA-256"):
        PackedForest.load(_rewrite(path, tmp_path / "tampered.npz", nudge))

    def other_version(arrays):
        header = json.loads(str(arrays["header"]))
        header["format_version"] = 99
        arrays["header"] = np.array(json.dumps(header))

    with pytest.raises(ModelError, match="format 99"):
        PackedForest.load(_rewrite(path, tmp_path / "v99.npz", other_version))


def test_foreign_and_pickled_files_are_refused(tmp_path):
    np.savez(tmp_path / "foreign.npz", depth=np.zeros((4, 4)))
    with pytest.raises(ModelError, match="not a foldsense forest"):
        PackedForest.load(tmp_path / "foreign.npz")
    np.savez(tmp_path / "pickled.npz", header=np.array([{"format": "foldsense.PackedForest"}], dtype=object))
    with pytest.raises(ModelError, match="not a foldsense forest"):
        PackedForest.load(tmp_path / "pickled.npz")
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(ModelError, match="not a foldsense forest"):
        PackedForest.load(tmp_path / "text.npz")
    with pytest.raises(ModelError, match="no model file"):
        PackedForest.load(tmp_path / "absent.npz")
    assert zipfile.is_zipfile(tmp_path / "foreign.npz")


def test_classes_outside_the_targets_are_refused():
    x = np.random.default_rng(1).normal(size=(50, 10))
    forest = RandomForestClassifier(n_estimators=2, random_state=0).fit(x, np.where(x[:, 0] > 0, 25, 0))
    with pytest.raises(ModelError, match="not dictionary targets"):
        PackedForest.from_sklearn(forest)


def test_a_paper_feature_forest_reads_the_first_ten_columns(fitted, tmp_path, scene_one_fold):
    import foldsense as fs
    from foldsense.dictionary import JunctionDictionary, classify_junctions
    from foldsense.junctions import PAPER_FEATURE_NAMES

    forest, _ = fitted
    packed = PackedForest.from_sklearn(forest, feature_names=PAPER_FEATURE_NAMES)
    back = PackedForest.load(packed.save(tmp_path / "paper.npz"))
    assert back.feature_names == PAPER_FEATURE_NAMES
    junctions = fs.find_junctions(fs.detect_edges(fs.prepare_depth(scene_one_fold.depth)))
    assert junctions.features.shape[-1] > 10 and len(junctions.triads)
    beliefs = classify_junctions(junctions, JunctionDictionary(back, back))
    per_ordering = back.predict_proba(junctions.features[:, 0, :10])  # ordering 0 needs no turning
    assert np.isclose(beliefs.proba.sum(axis=1), 1.0).all()
    # ordering 0 contributes a third of the averaged distribution, unturned
    assert (beliefs.proba >= per_ordering / 3 - 1e-6).all()


def test_a_forest_over_unknown_features_is_refused(fitted, tmp_path):
    forest, _ = fitted
    path = PackedForest.from_sklearn(forest).save(tmp_path / "forest.npz")

    def rename(arrays):
        header = json.loads(str(arrays["header"]))
        header["feature_names"] = ["x%d" % i for i in range(10)]
        arrays["header"] = np.array(json.dumps(header))

    with pytest.raises(ModelError, match="other features"):
        PackedForest.load(_rewrite(path, tmp_path / "renamed.npz", rename))
    with pytest.raises(ModelError, match="not one this foldsense computes"):
        PackedForest.from_sklearn(forest, feature_names=("x",) * 10)
