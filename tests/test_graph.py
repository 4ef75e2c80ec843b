"""The factor graph: tables from junction probabilities, exact inference against brute force, specs."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from foldsense import SpecError
from foldsense.dictionary import JUNCTION_CLASSES, N_LABELS, ordering_label
from foldsense.graph import (
    FACTOR_FAMILIES,
    GraphSpec,
    _Factor,
    _closure_table,
    _hypotheses,
    _hypothesis_factors,
    _map_and_evidence,
    _merge_subsumed,
    _marginals,
    _treewidth,
    _validate,
    build_hypothesis_graph,
    load_spec,
    triad_label_table,
)
from foldsense.types import Label

A, U, L, N = (int(Label.AXIS), int(Label.UPPER), int(Label.LOWER), int(Label.NOISE))


def _target(name: str, rotation: int = 0) -> np.ndarray:
    p = np.zeros(N_LABELS)
    p[int(ordering_label(JUNCTION_CLASSES.index(name), rotation)) if name != "none" else 0] = 1.0
    return p


def test_triad_tables_from_known_junction_probabilities():
    arrow = triad_label_table(_target("arrow-1"))  # canonical (axis, upper, lower) from the first edge
    assert arrow.shape == (4, 4, 4) and arrow.sum() == pytest.approx(1.0)
    assert arrow[A, U, L] == pytest.approx(1.0)
    # the same class read with rotation 1: the triad's first edge is canonical position 1 (upper),
    # so canonical 0 (axis) sits at triad position 2
    rotated = triad_label_table(_target("arrow-1", 1))
    assert rotated[U, L, A] == pytest.approx(1.0)
    t = triad_label_table(_target("T-1"))
    assert t[L, U, U] == pytest.approx(1.0)
    noise = triad_label_table(_target("L+noise"))
    assert noise[N, U, U] > 0 and noise[N, L, L] > 0 and noise[N, U, L] == 0 and noise[U, U, U] == 0
    none = triad_label_table(_target("none"))
    np.testing.assert_allclose(none, 1 / 64)
    mixed = triad_label_table(0.25 * _target("arrow-1") + 0.75 * _target("none"))
    assert mixed[A, U, L] == pytest.approx(0.25 + 0.75 / 64)


def test_closure_table_rejects_an_open_flap_chain():
    table = _closure_table(2, 0.05)
    assert table[U, U, L] == 1.0  # one flap continuation
    assert table[U, L, L] == 0.05  # none: the chain is open here
    assert table[U, U, A] == 0.05  # two: it forks
    assert table[L, L, L] == 1.0 and table[N, U, U] == 1.0  # only flap edges are constrained
    assert _closure_table(0, 0.05)[U] == 0.05 and _closure_table(0, 0.05)[L] == 1.0


def _brute_force(factors, n):
    best, best_score, probs, z = None, -np.inf, np.zeros((n, 4)), 0.0
    for x in itertools.product(range(4), repeat=n):
        w = np.prod([f.table[tuple(x[k] for k in f.keys)] for f in factors])
        z += w
        for e in range(n):
            probs[e, x[e]] += w
        if w > best_score:
            best, best_score = x, w
    return np.array(best), np.log(best_score), probs / z, np.log(z)


@pytest.fixture()
def small_graph():
    rng = np.random.default_rng(3)
    n = 5
    unary = rng.dirichlet(np.ones(4), size=n)
    pairs = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 0], [1, 3]])
    triads = np.array([[1, 2, 3]])
    proba = rng.dirichlet(np.ones(N_LABELS), size=1)
    pair_table = rng.uniform(0.2, 3.0, size=(4, 4))
    spec = GraphSpec()
    return n, build_hypothesis_graph(n, unary, pairs, triads, proba, pair_table, {0}, spec)


def test_map_and_marginals_equal_brute_force(small_graph):
    n, factors = small_graph
    _validate(factors, n)
    assert {f.family for f in factors} == {"unary", "continuity", "triads", "closure"}
    width, order = _treewidth(factors, n)
    labels, score, log_z, bayes_tree = _map_and_evidence(factors, n, order)
    probs = _marginals(factors, n, order, bayes_tree)  # from the tree log Z came from
    np.testing.assert_allclose(_marginals(factors, n, order), probs, atol=1e-12)  # eliminated anew
    b_labels, b_score, b_probs, b_log_z = _brute_force(factors, n)
    assert labels.tolist() == b_labels.tolist() and labels[0] == A  # the hypothesis clamps edge 0
    assert score == pytest.approx(b_score, abs=1e-9)
    np.testing.assert_allclose(probs, b_probs, atol=1e-9)
    np.testing.assert_allclose(probs.sum(axis=1), 1.0)
    assert log_z == pytest.approx(b_log_z, abs=1e-6)


def test_marginals_of_a_many_clique_tree_and_two_components_equal_brute_force():
    # a 5-cycle with a chord and a triad, a pendant edge, and a separate pair: the Bayes tree has
    # several cliques with separators of one and two variables, and two roots
    rng = np.random.default_rng(11)
    n = 8
    scopes = [(0,), (1,), (2,), (3,), (4,), (5,), (6,), (7,), (0, 1), (1, 2), (2, 3), (3, 4), (4, 0), (1, 3),
              (1, 2, 3), (4, 5), (6, 7), (3, 1)]
    factors = [_Factor(k, rng.uniform(0.05, 1.0, size=(4,) * len(k)), "test") for k in scopes]
    width, order = _treewidth(factors, n)
    assert width >= 2
    labels, score, log_z, bayes_tree = _map_and_evidence(factors, n, order)
    b_labels, b_score, b_probs, b_log_z = _brute_force(factors, n)
    np.testing.assert_allclose(_marginals(factors, n, order, bayes_tree), b_probs, atol=1e-12)
    assert labels.tolist() == b_labels.tolist() and log_z == pytest.approx(b_log_z, abs=1e-9)


def test_merging_subsumed_factors_keeps_the_product():
    rng = np.random.default_rng(5)
    factors = [_Factor(k, rng.uniform(0.1, 1.0, size=(4,) * len(k)), "test")
               for k in [(2, 0, 1), (0,), (1, 0), (2, 1), (1, 2, 0), (3,), (3, 1), (2,)]]
    merged = _merge_subsumed(factors)
    assert sorted(f.keys for f in merged) == [(2, 0, 1), (3, 1)]
    for x in itertools.product(range(4), repeat=4):
        product = np.prod([f.table[tuple(x[k] for k in f.keys)] for f in factors])
        assert np.prod([f.table[tuple(x[k] for k in f.keys)] for f in merged]) == pytest.approx(product, rel=1e-12)


def test_a_structure_merged_once_serves_every_hypothesis():
    # infer_labels multiplies the frame's structural factors into hosts once and conditions them per
    # hypothesis: the same distribution as conditioning the factors themselves
    rng = np.random.default_rng(11)
    n = 5
    structure = [_Factor(k, rng.uniform(0.1, 1.0, size=(4,) * len(k)), "test")
                 for k in [(0, 1, 2), (1, 2), (2, 3), (3, 4, 1), (4, 3), (0, 4)]]
    unary = rng.dirichlet(np.ones(4), size=n)
    noise = np.zeros(n, bool)
    for axis in ({0}, {1, 4}, set()):
        plain = _hypothesis_factors(structure, n, unary, axis, GraphSpec(), noise)
        merged = _hypothesis_factors(_merge_subsumed(structure), n, unary, axis, GraphSpec(), noise)
        assert len(merged) < len(plain)
        labels, _, probs, log_z = _brute_force(plain, n)
        m_labels, _, m_probs, m_log_z = _brute_force(merged, n)
        np.testing.assert_array_equal(m_labels, labels)
        np.testing.assert_allclose(m_probs, probs, atol=1e-12)
        assert m_log_z == pytest.approx(log_z, abs=1e-12)
        assert all(not set(f.keys) & axis for f in merged if len(f.keys) > 1)  # the axis left every clique


def test_bad_factors_are_caught_before_gtsam(small_graph):
    n, factors = small_graph
    with pytest.raises(ValueError):
        _validate(factors, n - 1)  # a key beyond the variables


def test_every_model_spec_loads_builds_and_infers():
    rng = np.random.default_rng(0)
    n = 4
    unary = rng.dirichlet(np.ones(4), size=n)
    names = ("full", "fast", "unary_only", "no_triads", "no_closure", "no_axis_count", "no_continuity")
    for name in names:
        spec = load_spec(name)
        assert spec.name == name and set(spec.families) <= set(FACTOR_FAMILIES)
        factors = build_hypothesis_graph(n, unary, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]), np.array([[0, 1, 2]]),
                                         rng.dirichlet(np.ones(N_LABELS), size=1), np.ones((4, 4)), {0}, spec)
        _validate(factors, n)
        _, order = _treewidth(factors, n)
        labels, *_ = _map_and_evidence(factors, n, order)
        np.testing.assert_allclose(_marginals(factors, n, order).sum(axis=1), 1.0)
        assert labels[0] == A and (labels[1:] != A).all()
    assert "triads" not in load_spec("no_triads").families


def test_bad_specs_raise_spec_errors(tmp_path):
    with pytest.raises(SpecError, match="no factor-graph model"):
        load_spec("no_such_model")
    bad = tmp_path / "bad.toml"
    bad.write_text('[model]\nfamilies = ["unary", "magic"]\n')
    with pytest.raises(SpecError, match="unknown factor families"):
        load_spec(bad)
    bad.write_text('[model]\nfamilies = ["unary"]\n[parameters]\nspeed = 3\n')
    with pytest.raises(SpecError, match="unknown parameters"):
        load_spec(bad)
    bad.write_text("[model\n")
    with pytest.raises(SpecError, match="not a readable TOML"):
        load_spec(bad)


def test_a_spec_is_parsed_once_and_again_when_edited(tmp_path):
    spec = tmp_path / "mine.toml"
    spec.write_text('[model]\nfamilies = ["unary"]\n[parameters]\nhypotheses = 2\n')
    first = load_spec(spec)
    assert first.name == "mine" and first.families == ("unary",) and first.hypotheses == 2
    assert load_spec(spec) is first  # the same text: the parsed (frozen) spec again
    spec.write_text('[model]\nfamilies = ["unary"]\n[parameters]\nhypotheses = 3\n')
    assert load_spec(spec).hypotheses == 3


def test_conditioning_on_the_axis_keeps_map_marginals_and_log_z(small_graph, monkeypatch):
    import foldsense.graph as graph_module

    n, factors = small_graph
    assert all(0 not in f.keys for f in factors if len(f.keys) > 1)  # the axis edge left every clique
    monkeypatch.setattr(graph_module, "_condition_on_axis", lambda fs, axis: fs)
    rng = np.random.default_rng(3)  # the fixture's draws, unconditioned
    unary = rng.dirichlet(np.ones(4), size=n)
    pairs = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 0], [1, 3]])
    full = build_hypothesis_graph(n, unary, pairs, np.array([[1, 2, 3]]), rng.dirichlet(np.ones(N_LABELS), size=1),
                                  rng.uniform(0.2, 3.0, size=(4, 4)), {0}, GraphSpec())
    assert any(0 in f.keys for f in full if len(f.keys) > 1)
    conditioned = _brute_force(factors, n)
    unconditioned = _brute_force(full, n)
    assert conditioned[0].tolist() == unconditioned[0].tolist()
    np.testing.assert_allclose(conditioned[2], unconditioned[2], atol=1e-12)
    assert conditioned[1] == pytest.approx(unconditioned[1]) and conditioned[3] == pytest.approx(unconditioned[3])


def test_the_marginal_temperature_flattens_the_marginals_and_keeps_the_map(tmp_path):
    import foldsense as fs
    from foldsense.synth import make_scene

    full = Path(__file__).resolve().parents[1] / "graphs" / "full.toml"
    sharp = tmp_path / "sharp.toml"
    sharp.write_text(full.read_text().replace("marginal_temperature = 4.0", "marginal_temperature = 1.0"))
    depth = make_scene(500_003, n_folds=1).depth
    flat, raw = fs.analyze(depth, n_folds=1, method="graph"), fs.analyze(depth, n_folds=1, method="graph", graph=sharp)
    assert flat.labels == raw.labels
    np.testing.assert_allclose(flat.marginals.sum(axis=1), 1.0)

    def entropy(m):
        return float(-(m * np.log(np.maximum(m, 1e-300))).sum())

    assert entropy(flat.marginals) > entropy(raw.marginals)
    # T = 4 is the fourth root of the raw marginals, renormalised
    expected = raw.marginals ** 0.25
    np.testing.assert_allclose(flat.marginals, expected / expected.sum(axis=1, keepdims=True), atol=1e-9)
    with pytest.raises(SpecError):
        bad = tmp_path / "bad.toml"
        bad.write_text(full.read_text().replace("marginal_temperature = 4.0", "marginal_temperature = 0.0"))
        load_spec(bad)


def test_an_unknown_count_folds_a_garment_only_where_the_svm_accepts_an_axis():
    from dataclasses import replace

    from foldsense.axis import AxisCandidates, Axes

    # three candidates far apart (no two are readings of one fold), one edge each
    segments = np.array([[[0, 0], [100, 0]], [[0, 50], [100, 50]], [[0, 100], [100, 100]]], float)
    cand = AxisCandidates(((0,), (1,), (2,)), np.zeros(3, np.int64), np.zeros(3, np.int64), segments,
                          np.zeros((3, 10)), None, max_dx=100.0)

    def sets(p, n_folds=None, spec=GraphSpec()):
        return _hypotheses(Axes(np.zeros(0, np.int64), np.asarray(p, float), cand), n_folds, spec)[0]

    assert GraphSpec().min_axis_probability == 0.5 == load_spec("full").min_axis_probability
    assert sets([0.45, 0.3, 0.2]) == [()]  # no candidate accepted: unfolded
    assert sets([0.6, 0.3, 0.2]) == [(), (0,), (0, 1), (0, 2)]  # each set holds an accepted axis
    assert sets([0.45, 0.3, 0.2], n_folds=1) == [(0,), (1,), (2,)]  # a known count is never gated
    assert len(sets([0.45, 0.3, 0.2], spec=replace(GraphSpec(), min_axis_probability=0.0))) == 7
