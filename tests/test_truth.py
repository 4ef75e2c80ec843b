"""Ground truth for detected edges and junctions, and the dictionary's class encoding."""

from __future__ import annotations

import numpy as np
import pytest

import foldsense as fs
from foldsense.dictionary import JUNCTION_CLASSES, N_LABELS, decode_label, ordering_label, same_layer_positions
from foldsense.edges import Edges
from foldsense.junctions import find_junctions
from foldsense.synth import SensorModel, make_scene
from foldsense.truth import EdgeTruth, junction_classes, label_scene, match_edges
from foldsense.types import Label


def test_labels_round_trip():
    labels = np.arange(N_LABELS)
    cid, rot = decode_label(labels)
    np.testing.assert_array_equal(ordering_label(cid, rot), labels)
    assert N_LABELS == 19 and JUNCTION_CLASSES[0] == "none"


@pytest.mark.parametrize(("name", "rotation", "expected"), [
    ("arrow-1", 0, (0, 1)),  # initial edge is the axis; the upper edge follows it clockwise
    ("arrow-1", 1, (0, 2)),  # initial edge is the upper one; the axis is last
    ("arrow-2", 0, (0, 2)),
    ("T-1", 0, (1, 2)),
    ("T-1", 2, (0, 2)),
    ("none", 0, (-1, -1)),
])
def test_same_layer_positions(name, rotation, expected):
    label = ordering_label(np.array([JUNCTION_CLASSES.index(name)]), np.array([rotation]))
    assert tuple(same_layer_positions(label)[0]) == expected


def test_detected_edges_match_the_scene_outline():
    """Noise-free scenes of thick, plain cloth: the detected outline is found and labelled."""
    agree, matched_long = [], []
    for seed in (12, 13, 14, 15):
        scene = make_scene(
            seed, n_folds=1, sensor=SensorModel.ideal(), thickness_range=(0.008, 0.012), size_range=(0.6, 0.8),
            wrinkles=0.0, pocket_probability=0.0, trims=False,
        )
        edges = fs.detect_edges(fs.prepare_depth(scene.depth))
        truth = match_edges(edges, scene)
        assert {int(Label.AXIS), int(Label.UPPER), int(Label.LOWER)} <= set(truth.label.tolist())
        long = edges.length > 0.1 * edges.max_dx
        matched_long.append((truth.label[edges.outline & long] != Label.NOISE).mean())
        # the outline flag (lower side mostly table) against the truth; near corners a side
        # rectangle can reach into the neighbouring layer
        sel = (truth.label != Label.NOISE) & long
        agree.append((truth.outline[sel] == edges.outline[sel]).mean())
    assert np.mean(matched_long) > 0.85  # measured 0.95 (0.89, 1.00, 0.91, 1.00)
    assert np.mean(agree) > 0.85  # measured 0.91 (0.75, 0.89, 1.00, 1.00)


def test_junction_classes_on_constructed_labels():
    # an arrow at (100, 100): axis to the east, lower edge to the south-west, flap edge south-east
    segs = np.array([
        [[102, 100], [180, 100]],   # axis
        [[160, 160], [101, 102]],   # upper (flap) edge, arriving from the south-east
        [[99, 102], [40, 160]],     # lower edge, leaving to the south-west
    ], dtype=float)
    n = 3
    edges = Edges(segs, np.full(n, 0.01), np.zeros(n), np.full(n, 0.01), np.zeros(n), np.zeros(n, bool), np.arange(n), 120.0)
    junctions = find_junctions(edges)
    assert len(junctions.triads) == 1
    truth = EdgeTruth(
        label=np.array([Label.AXIS, Label.UPPER, Label.LOWER], np.uint8),
        layer=np.array([0, 0, -1]), outline=np.array([True, False, True]), coverage=np.ones(3),
    )
    class_id, targets = junction_classes(junctions, edges, truth)
    # clockwise as displayed from the axis (east): the south-east flap edge, then the south-west lower edge
    assert JUNCTION_CLASSES[class_id[0]] == "arrow-1"
    k = int(np.flatnonzero(junctions.triads[0] == 0)[0])  # the ordering starting at the axis
    assert decode_label(targets[0, k])[1] == 0
    pos = same_layer_positions(targets[0])
    ordered = junctions.orderings()[0]
    for o in range(3):
        assert sorted(ordered[o, pos[o]].tolist()) == [0, 1]  # axis and flap edge share a layer
    # mirrored labels make the other arrow
    mirrored = EdgeTruth(np.array([Label.AXIS, Label.LOWER, Label.UPPER], np.uint8), np.array([0, -1, 0]), truth.outline, truth.coverage)
    assert JUNCTION_CLASSES[junction_classes(junctions, edges, mirrored)[0][0]] == "arrow-2"
    noise = EdgeTruth(np.array([Label.NOISE] * 3, np.uint8), np.full(3, -1), truth.outline, truth.coverage)
    assert JUNCTION_CLASSES[junction_classes(junctions, edges, noise)[0][0]] == "none"


def test_classes_found_on_synthetic_scenes():
    found = set()
    for seed in range(8):
        labelled = label_scene(make_scene(seed, n_folds=1 + seed % 2))
        if labelled is None:
            continue
        n_triads = len(labelled.junctions.triads)
        assert labelled.targets.shape == (n_triads, 3) and (labelled.targets < N_LABELS).all()
        assert len(labelled.edge_truth.label) == len(labelled.edges)
        found |= {JUNCTION_CLASSES[c] for c in labelled.class_id}
    assert {"none", "L+noise", "I+noise"} <= found and ({"arrow-1", "arrow-2"} & found)
