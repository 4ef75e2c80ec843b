"""Stage 6: the factor-graph reformulation — every edge labelled jointly (gtsam's discrete module).

One discrete variable per detected edge, domain :data:`LABELS` = (axis, upper, lower, noise). The
factor families (each can be switched off by a model spec in ``graphs/``):

``unary``
    Each edge's own evidence: an edge classifier (multinomial logistic regression on
    :data:`EDGE_FEATURE_NAMES`: outline flag, depth step, heights, length, position, the axis
    SVM's probability, its junction links) gives P(upper / lower / noise | edge), raised to a
    temperature.
``continuity``
    For every junction pair (the end of edge i near the start of edge j): a 4×4 table of label
    compatibilities, the ratio P(x_i, x_j | linked) / P(x_i) P(x_j) learned from training scenes;
    where a triad holds the pair, times the dictionary's reading of that pair (below, marginalised).
``triads``
    For every triad: Σ_k P_forest(k) · P(x_a, x_b, x_c | k) — the forest's class probabilities
    turned into label compatibilities: each class (with its rotation) says which edge is the fold,
    which two share a layer and which is noise (:func:`triad_label_table`).
``closure``
    For every edge and each of its ends: if the edge is axis or upper, exactly one of the edges
    linked at that end is axis or upper (the flap's outline is closed); a soft factor, violated
    at weight ``closure_violation``.
``axis_count``
    The number of folds. Conditioning, not a factor over all edges: the axis is one of the axis
    stage's candidates, so the model is solved once per *hypothesis* — a set of non-overlapping
    candidates clamped to axis, every other edge barred from it — and the hypotheses are combined
    exactly: P(h | image) ∝ prior(h) · Z_h^β, where prior(h) holds the SVM's probabilities and the
    count (exactly ``n_folds`` when known, a prior over 0, 1, 2 when not, a set with axes then
    needing one the SVM accepts: ``min_axis_probability``), Z_h is the
    hypothesis's partition function and β the spec's ``evidence_temperature``. The MAP is the best hypothesis's max-product labelling; the
    marginals are the mixture of the hypotheses' sum-product marginals.

Without ``axis_count`` the hypotheses are every candidate set up to two axes with a flat count
prior. Inference is exact (variable elimination with a min-fill ordering). Edges the unary factor
calls noise with probability ≥ ``prune_noise`` are fixed to noise before the graph is built;
if the width of the elimination exceeds ``max_treewidth`` the fallback steps in (drop triads,
then closure, then prune to the ``max_live`` edges least likely noise, then continuity), and the
result records which path the frame took. Junction links include bridges across gaps in the
detected outline (:func:`junction_links`).
"""

from __future__ import annotations

import functools
import itertools
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .axis import Axes
from .dictionary import JUNCTION_CLASSES, N_LABELS, JunctionBeliefs, decode_label
from .edges import Edges
from .errors import ModelError, SpecError
from .junctions import Junctions, end_to_start_gaps
from .modelfile import array_digest, check_digest, read_model, shipped_model_path, write_model
from .types import Label

__all__ = [
    "LABELS",
    "EDGE_FEATURE_NAMES",
    "FACTOR_FAMILIES",
    "GraphSpec",
    "EdgeUnaryModel",
    "GraphResult",
    "load_spec",
    "edge_features",
    "triad_label_table",
    "build_hypothesis_graph",
    "infer_labels",
    "junction_links",
]

LABELS = tuple(str(label) for label in Label)
"""("axis", "upper", "lower", "noise")."""
A, U, L, N = (int(Label.AXIS), int(Label.UPPER), int(Label.LOWER), int(Label.NOISE))

FACTOR_FAMILIES = ("unary", "continuity", "triads", "closure", "axis_count")

EDGE_FEATURE_NAMES = (
    "outline", "step_mm", "near_rel", "far_rel", "length", "centre_dist", "axis_p",
    "n_in", "n_out", "affinity_in", "affinity_out",
)
"""Inputs of the unary edge classifier (see :func:`edge_features`)."""


# --- model specs --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class GraphSpec:
    """A declarative factor-graph model: which families, and their parameters.

    Attributes
    ----------
    name : str
    families : tuple of str
        A subset of :data:`FACTOR_FAMILIES`.
    unary_temperature, continuity_temperature, triad_temperature : float
        Exponents of the families' tables (1 = as learned; 0 = switched off). Continuity and
        triads 0.5: the triad and pair factors read the same forest probabilities, and at 1 the
        "upper" marginal was over-confident; a grid over {1, 0.5, 0.25} × {1, 0.5} on training
        seeds 300,120–300,159 (one fold) and 300,200–300,239 (two folds) lowered its expected
        calibration error from 0.216 / 0.180 to 0.205 / 0.158 with the axis and flap rates within
        a scene or two. Re-scored on 2026-12-18 on the seeds of ``marginal_temperature``
        (``benchmarks/fit_graph_temperatures.py --families``; ECE of P(upper) / Brier score at
        T = 4): 1 × 1 0.081 / 0.484, 1 × 0.5 0.079 / 0.490, 0.5 × 1 0.047 / 0.469, 0.5 × 0.5
        0.044 / 0.468, 0.25 × 1 0.042 / 0.472, 0.25 × 0.5 0.041 / 0.471, every axis right in
        77.5 % of the scenes throughout: 0.5 × 0.5 kept (the least Brier score). With the shipped,
        unweighted SVM 0.5 × 0.5 and 0.5 × 1 tie on the Brier score (0.4676 / 0.4675, ECE 0.044 /
        0.045, every axis right 77.5 / 77.0 %).
    closure_violation : float
        Weight (in (0, 1]) of a labelling that leaves a flap's outline open at an edge end.
    floor : float
        Smallest probability any learned table entry keeps (so no evidence is ever certain).
    hypotheses : int
        Axis candidates the hypotheses are drawn from: the most probable, each sharing no edge with a
        more probable one.
    evidence_temperature : float
        β in P(h | image) ∝ prior(h) · Z_h^β: how much the rest of the graph's fit moves the
        choice of axes away from the axis SVM's (0: not at all). Re-scored on 2026-12-18 on the
        seeds of ``marginal_temperature`` (200 scenes, the hypotheses' stored terms re-weighted):
        every axis right in 77.5 % of the scenes at 0.05, 77.0 % at 0, 0.02 and 0.1, 76.5 % at
        0.2, 75.5 % at 0.5 (with the shipped, unweighted SVM: 77.5 % from 0 to 0.1, 75.0 % at 0.5).
    count_prior : tuple of float
        Prior of 0, 1 and 2 folds when the count is unknown.
    prune_noise : float
        Edges the unary calls noise at least this surely are fixed to noise.
    bridge_frac : float
        An edge end with no junction link is linked to the (at most two) nearest edge ends within
        this fraction of ``max_dx`` (a gap in the detected outline), as the search does.
    max_treewidth : int
        Above it the fallback steps in: triads, then closure factors are dropped, then all but
        ``max_live`` edges are fixed to noise, then continuity is dropped.
    max_live : int
        Edges kept by the fallback's pruning step.
    prior_gap : float
        Hypotheses whose log prior lies more than this below the best one's are not solved (with
        β = 0.05 no hypothesis more than 0.2 below won on training seeds 300,001–300,119). 3
        against 6: the same axes, flaps and ECE of P(upper) (within 0.001) on training seeds
        400,000–400,149 (one fold) and 410,000–410,099 (two folds), with 2.59 hypotheses solved per
        frame instead of 3.25 (400,000–400,059). 1.5 against 3 on training seeds 400,000– and
        440,000– (one fold, 150 each), 410,000– and 411,000– (two folds, 100 each), 420,000– and
        420,100– (unfolded and one fold, unknown count): the same axes and exact sets everywhere,
        flaps 77 → 76, 80, 84 → 83 and 105 of 150 / 150 / 200 / 200, ECE of P(upper) within 0.002
        with a known count (0.133 → 0.081 unfolded, 0.096 → 0.106 one fold with an unknown one), and
        the graph stage 5–36 % faster (a loaded run's medians).
    min_axis_probability : float
        With the fold count unknown, a hypothesis with axes must hold at least one candidate the
        axis SVM gives this probability: whether the garment is folded at all is the SVM's call
        (the paper's rule for an unknown count classifies each candidate at 0.5), which axes it
        shows is the graph's. 0 lets the graph's evidence alone fold a garment, which it did with
        the models trained on 1000 scenes on both real unfolded frames (SVM at most 0.21 / 0.45).
        At 0.5 on training seeds: unfolded garments without an axis 92 → 92 % (420,000–) and 85 →
        86 % (425,000–); exact axis sets one fold 68 → 64 % (420,100–), two folds 45 → 44 %
        (420,200–), where DFS reads 65 and 42 %.
    marginal_temperature : float
        T of the temperature scaling of the marginals, P ∝ P_graph^(1/T) per edge (the MAP is
        unchanged): the exact marginals of the graph are over-confident, its factors counting
        shared evidence more than once. Fitted by the labels' log-likelihood on training seeds
        300,240–300,299 (one and two folds, 1,719 edges): minimal at T = 4–6 (NLL 1.77 at T = 1,
        0.99 at 4; ECE of P(upper) 0.163 → 0.050). Re-scored on 2026-12-18, with the models trained on
        1000 scenes, on seeds 470,000–470,099 (one fold) and 471,000–471,099 (two folds), apart from
        every model's (``benchmarks/fit_graph_temperatures.py``, 5,605 edges): the Brier score least
        at T = 3 (0.466; 0.468 at 4), the ECE of P(upper) least at 6 (0.041; 0.044 at 4, 0.068 at 3),
        the NLL falling without end (231 edges, clamped against their truth by a wrong hypothesis,
        keep P ≈ 0 at any T): 4 kept. (Those with the class-balanced SVM of that morning; with the
        shipped, unweighted one: Brier 0.4658 at 3 and 0.4676 at 4, ECE 0.039 at 6 and 0.044 at 4.)
    """

    name: str = "full"
    families: tuple = FACTOR_FAMILIES
    unary_temperature: float = 1.0
    continuity_temperature: float = 0.5
    triad_temperature: float = 0.5
    closure_violation: float = 0.05
    floor: float = 1e-3
    hypotheses: int = 4
    evidence_temperature: float = 0.05
    count_prior: tuple = (0.34, 0.33, 0.33)
    prune_noise: float = 0.97
    bridge_frac: float = 0.15
    max_treewidth: int = 5
    max_live: int = 48
    prior_gap: float = 1.5
    marginal_temperature: float = 4.0
    min_axis_probability: float = 0.5

    def __post_init__(self) -> None:
        unknown = set(self.families) - set(FACTOR_FAMILIES)
        if unknown:
            raise SpecError(f"unknown factor families {sorted(unknown)}; known: {', '.join(FACTOR_FAMILIES)}")
        if not 0 < self.closure_violation <= 1 or not 0 < self.floor < 1:
            raise SpecError("closure_violation must lie in (0, 1] and floor in (0, 1)")
        if self.marginal_temperature <= 0:
            raise SpecError("marginal_temperature must be positive")
        if self.hypotheses < 1 or len(self.count_prior) != 3 or min(self.count_prior) < 0:
            raise SpecError("hypotheses must be ≥ 1 and count_prior three non-negative numbers")
        object.__setattr__(self, "families", tuple(self.families))
        object.__setattr__(self, "count_prior", tuple(float(v) for v in self.count_prior))

    def has(self, family: str) -> bool:
        return family in self.families


@functools.lru_cache(maxsize=1)
def _graphs_dir() -> Path:
    """The specs: the repository's ``graphs/`` in a checkout, ``foldsense/graphs`` when installed."""
    checkout = Path(__file__).resolve().parent.parent / "graphs"
    installed = Path(__file__).resolve().parent / "graphs"
    return installed if installed.is_dir() else checkout


def load_spec(spec: "str | Path | GraphSpec") -> GraphSpec:
    """A :class:`GraphSpec` from a model name in the package's ``graphs/`` (e.g. "full") or a TOML path.

    Raises
    ------
    SpecError
        No such model, unreadable TOML, or unknown keys/values.
    """
    if isinstance(spec, GraphSpec):
        return spec
    path = Path(spec)
    if path.suffix != ".toml":
        path = _graphs_dir() / f"{spec}.toml"
    if not path.is_file():
        known = sorted(p.stem for p in _graphs_dir().glob("*.toml"))
        raise SpecError(f"no factor-graph model {str(spec)!r}; known: {', '.join(known)}")
    try:
        text = path.read_text()
    except OSError as exc:
        raise SpecError(f"{path.name} is not a readable TOML model spec ({exc})") from exc
    # parsed once per text (with the folder found once, 0.67 → 0.08 ms a call): a spec is frozen, so
    # sharing it is safe, and an edited file is parsed again
    return _parsed_spec(text, path.name, path.stem)


@functools.lru_cache(maxsize=64)
def _parsed_spec(text: str, file_name: str, stem: str) -> GraphSpec:
    import tomllib

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{file_name} is not a readable TOML model spec ({exc})") from exc
    model = dict(data.get("model", {}))
    params = dict(data.get("parameters", {}))
    allowed = set(GraphSpec.__dataclass_fields__) - {"name", "families"}
    if set(params) - allowed:
        raise SpecError(f"{file_name}: unknown parameters {sorted(set(params) - allowed)}")
    try:
        return GraphSpec(name=str(model.get("name", stem)), families=tuple(model.get("families", FACTOR_FAMILIES)),
                         **params)
    except TypeError as exc:
        raise SpecError(f"{file_name}: {exc}") from exc


# --- the unary edge classifier ------------------------------------------------------------------


def edge_features(edges: Edges, junctions: Junctions, affinity: dict, axes: Axes | None) -> np.ndarray:
    """(N, len(EDGE_FEATURE_NAMES)) evidence of every edge, scale-free where it can be.

    ``near_rel``/``far_rel`` are the side heights over the median near height of the outline
    edges; ``length`` and ``centre_dist`` (edge midpoint to the mean midpoint of the outline)
    are over ``max_dx``; ``axis_p`` is the largest SVM probability of a candidate holding the
    edge; ``n_in``/``n_out`` count junction links at its start/end, ``affinity_*`` the largest
    same-layer probability of those links.
    """
    n = len(edges)
    if n == 0:
        return np.zeros((0, len(EDGE_FEATURE_NAMES)))
    scale = max(float(edges.max_dx), 1.0)
    ref = max(float(np.median(edges.near_height[edges.outline])) if edges.outline.any() else float(np.median(edges.near_height)), 1e-4)
    mid = edges.segments.mean(axis=1)
    centre = mid[edges.outline].mean(axis=0) if edges.outline.any() else mid.mean(axis=0)
    axis_p = np.zeros(n)
    if axes is not None:
        for run, p in zip(axes.candidates.edges, axes.probability, strict=True):
            idx = list(run)
            axis_p[idx] = np.maximum(axis_p[idx], p)
    n_in, n_out = np.zeros(n), np.zeros(n)
    aff_in, aff_out = np.zeros(n), np.zeros(n)
    for i, j in junctions.pairs.tolist():
        n_out[i] += 1
        n_in[j] += 1
        a = affinity.get((min(i, j), max(i, j)), 0.5)
        aff_out[i] = max(aff_out[i], a)
        aff_in[j] = max(aff_in[j], a)
    return np.stack([
        edges.outline.astype(float), 1e3 * edges.step, edges.near_height / ref, edges.far_height / ref,
        edges.length / scale, np.hypot(*(mid - centre).T) / scale, axis_p, n_in, n_out, aff_in, aff_out,
    ], axis=1)


_UNARY_ARRAYS = ("mean", "scale", "coef", "intercept", "pair_table")


@dataclass(frozen=True, slots=True, eq=False)
class EdgeUnaryModel:
    """The learned tables of the graph: the unary edge classifier and the continuity table.

    Attributes
    ----------
    mean, scale : (F,) float
        Feature standardisation.
    coef : (4, F) float, intercept : (4,) float
        Multinomial logistic regression over :data:`LABELS` (the axis row is fitted too, but the
        graph takes axis evidence from the axis hypotheses).
    pair_table : (4, 4) float
        P(x_i, x_j | i → j linked) / (P(x_i) P(x_j)) over training scenes, rows = the earlier edge.
    metadata : dict
    """

    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: np.ndarray
    pair_table: np.ndarray
    metadata: dict = field(default_factory=dict)

    def probability(self, features: np.ndarray) -> np.ndarray:
        """(N, 4) label probabilities of feature rows."""
        z = (np.asarray(features, float) - self.mean) / self.scale
        logits = z @ self.coef.T + self.intercept
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)

    def _digest(self) -> str:
        return array_digest({k: np.asarray(getattr(self, k), np.float64) for k in _UNARY_ARRAYS})

    def save(self, path: str | Path) -> Path:
        """Write as a compressed ``.npz`` of plain arrays (no pickles), atomically."""
        header = {"format": "foldsense.EdgeUnaryModel", "format_version": 1, "feature_names": list(EDGE_FEATURE_NAMES),
                  "sha256": self._digest(), "metadata": self.metadata}
        return write_model(path, header, {k: getattr(self, k) for k in _UNARY_ARRAYS})

    @classmethod
    def load(cls, path: str | Path) -> "EdgeUnaryModel":
        """Read a model written by :meth:`save`; anything else, or a changed file, is a :class:`ModelError`."""
        path = Path(path)
        header, arrays = read_model(path, "foldsense.EdgeUnaryModel", 1, _UNARY_ARRAYS, "edge model")
        arrays = {k: np.asarray(v, float) for k, v in arrays.items()}
        if header.get("feature_names") != list(EDGE_FEATURE_NAMES):
            raise ModelError(f"{path.name} was trained on other features than this foldsense uses")
        f = len(EDGE_FEATURE_NAMES)
        shapes = {"mean": (f,), "scale": (f,), "coef": (4, f), "intercept": (4,), "pair_table": (4, 4)}
        if any(arrays[k].shape != s for k, s in shapes.items()):
            raise ModelError(f"{path.name} has arrays of the wrong shape")
        model = cls(**arrays, metadata=header.get("metadata", {}))
        check_digest(path, model._digest(), header)
        return model

    @classmethod
    def default(cls) -> "EdgeUnaryModel":
        """The model shipped inside the package (``foldsense train --what graph`` reproduces it)."""
        return _default_unary()


EDGE_MODEL_FILE = "edge_unary.npz"


@functools.lru_cache(maxsize=1)
def _default_unary() -> EdgeUnaryModel:
    return EdgeUnaryModel.load(shipped_model_path(EDGE_MODEL_FILE, "edge model", "foldsense train --what graph"))


# --- factor tables --------------------------------------------------------------------------------

# labels of each class's canonical positions; "X" = one layer (upper or lower, the same for both)
_CLASS_PATTERN = {
    "arrow-1": ((A,), (U,), (L,)),
    "arrow-2": ((A,), (L,), (U,)),
    "T-1": ((L,), (U,), (U,)),
    "T-2": ((L,), (U,), (U,)),
}


@functools.lru_cache(maxsize=1)
def _class_tables() -> np.ndarray:
    """(N_LABELS, 4, 4, 4): P(x at triad positions 0, 1, 2 | forest target read from position 0)."""
    out = np.zeros((N_LABELS, 4, 4, 4))
    cls, rot = decode_label(np.arange(N_LABELS))
    for t in range(N_LABELS):
        name = JUNCTION_CLASSES[cls[t]]
        table = np.zeros((4, 4, 4))
        if name == "none":
            table[:] = 1.0
        elif name in _CLASS_PATTERN:
            canon = _CLASS_PATTERN[name]
            for combo in itertools.product(*canon):
                table[combo] = 1.0
        else:  # L / I + noise: canonical 0 noise, 1 and 2 one layer (axis may stand in for either)
            for a, b in ((U, U), (L, L), (A, U), (U, A), (A, L), (L, A), (A, A)):
                table[N, a, b] = 1.0
        # canonical position p sits at triad position (p - r) mod 3: move the axes there
        r = int(rot[t])
        perm = [(p - r) % 3 for p in range(3)]  # canonical p → triad position
        moved = np.moveaxis(table, [0, 1, 2], perm)
        out[t] = moved / moved.sum()
    return out


def triad_label_table(proba: np.ndarray) -> np.ndarray:
    """(4, 4, 4) label compatibility of a triad's edges (in its clockwise order) from the forest's
    distribution over targets (read from its first edge): Σ_k P(k) · P(x | k). ``proba`` may
    also be (T, N_LABELS): then (T, 4, 4, 4), one table per triad."""
    return np.tensordot(np.asarray(proba, float), _class_tables(), axes=(-1, 0))


@functools.lru_cache(maxsize=64)
def _closure_table(k: int, violation: float) -> np.ndarray:
    """(4,)*(k+1): edge first, then its k links at one end; 1 where the flap's outline is closed there."""
    shape = (4,) * (k + 1)
    table = np.ones(shape)
    for idx in itertools.product(range(4), repeat=k + 1):
        if idx[0] in (A, U):
            flap = sum(1 for v in idx[1:] if v in (A, U))
            if flap != 1:
                table[idx] = violation
    return table


# --- building and solving ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Factor:
    keys: tuple
    table: np.ndarray | None  # shape (4,)*len(keys), max 1 (≤ 1 for a merged host); None in a width check's scopes
    family: str


def build_hypothesis_graph(
    n_edges: int, unary: np.ndarray, pairs: np.ndarray, triads: np.ndarray, triad_proba: np.ndarray,
    pair_table: np.ndarray, axis_edges: set, spec: GraphSpec, fixed_noise: np.ndarray | None = None,
) -> list:
    """The factors of one axis hypothesis, as plain (keys, table) records (validated here, not in gtsam).

    Parameters
    ----------
    n_edges : int
    unary : (N, 4) float
        P(label | edge) from the edge classifier.
    pairs : (P, 2) int
        Junction pairs (end of i near the start of j).
    triads : (T, 3) int, triad_proba : (T, N_LABELS)
        Triads and the dictionary's distribution over targets for each.
    pair_table : (4, 4)
        The learned continuity table.
    axis_edges : set of int
        The hypothesis: these edges are axis, no other edge is.
    spec : GraphSpec
    fixed_noise : (N,) bool, optional
        Edges fixed to noise (pruned); never those of the axis.
    """
    fixed_noise = np.zeros(n_edges, bool) if fixed_noise is None else fixed_noise
    structure = _structural_factors(n_edges, pairs, triads, triad_proba, pair_table, spec, ~fixed_noise)
    return _hypothesis_factors(structure, n_edges, unary, axis_edges, spec, fixed_noise)


def _hypothesis_factors(structure: list, n_edges: int, unary: np.ndarray, axis_edges: set, spec: GraphSpec,
                        fixed_noise: np.ndarray) -> list:
    """One hypothesis's unaries followed by the frame's ``structure`` (:func:`_structural_factors`,
    which no hypothesis changes: the axis edges are candidates', never pruned), conditioned on the
    axis."""
    floor = spec.floor
    rows = np.maximum(np.asarray(unary, float).reshape(n_edges, 4), floor) if spec.has("unary") else np.ones((n_edges, 4))
    rows = rows ** spec.unary_temperature
    rows[:, A] = 0.0
    if not axis_edges:
        rows[:, U] = 0.0  # no fold, no flap
    rows[fixed_noise] = [0.0, 0.0, 0.0, 1.0]
    rows[sorted(axis_edges)] = [1.0, 0.0, 0.0, 0.0]
    rows = rows / rows.max(axis=1, keepdims=True)
    factors: list[_Factor] = [_Factor((e,), rows[e], "unary") for e in range(n_edges)]
    return _condition_on_axis(factors + structure, axis_edges)


def _structural_factors(n_edges: int, pairs: np.ndarray, triads: np.ndarray, triad_proba: np.ndarray,
                        pair_table: np.ndarray, spec: GraphSpec, live: np.ndarray, tables: bool = True) -> list:
    """The triad, continuity and closure factors over the ``live`` (not pruned) edges; with
    ``tables=False`` only their keys (the tables None), all a width check needs."""
    floor = spec.floor
    factors: list[_Factor] = []
    triads = np.asarray(triads).reshape(-1, 3)
    held = np.flatnonzero(live[triads].all(axis=1)) if len(triads) else np.zeros(0, np.int64)  # triads on live edges
    live_pairs = [(i, j) for i, j in np.asarray(pairs).tolist() if live[i] and live[j]]
    if not tables:
        if spec.has("triads"):
            factors += [_Factor(tuple(t), None, "triads") for t in triads[held].tolist()]
        if spec.has("continuity"):
            factors += [_Factor(keys, None, "continuity") for keys in live_pairs]
        if spec.has("closure"):
            factors += [_Factor(f.keys, None, "closure") for f in _closure_factors(n_edges, pairs, spec, live)]
        return factors
    tri_pairs: dict[tuple[int, int], np.ndarray] = {}
    if spec.has("triads") or spec.has("continuity"):
        triad_tables = triad_label_table(np.asarray(triad_proba, float)[held]) if len(held) else []  # all at once
        for t, table in zip(held.tolist(), triad_tables):
            a, b, c = triads[t].tolist()
            table = np.maximum(table, floor * table.max())
            if spec.has("triads"):
                tt = table ** spec.triad_temperature
                factors.append(_Factor((a, b, c), tt / tt.max(), "triads"))
            else:  # without triad factors the forest's reading still informs the pairs it holds
                for (i, j), axes_kept in (((a, b), (0, 1)), ((a, c), (0, 2)), ((b, c), (1, 2))):
                    m = table.sum(axis=tuple({0, 1, 2} - set(axes_kept)))
                    tri_pairs[(i, j)] = m / m.max()
    if spec.has("continuity"):
        base = np.maximum(pair_table, floor * pair_table.max()) ** spec.continuity_temperature
        for i, j in live_pairs:
            table = base.copy()
            extra = tri_pairs.get((i, j))
            if extra is None and (j, i) in tri_pairs:
                extra = tri_pairs[(j, i)].T
            if extra is not None:
                table = table * extra
            factors.append(_Factor((i, j), table / table.max(), "continuity"))
    if spec.has("closure"):
        factors += _closure_factors(n_edges, pairs, spec, live)
    return factors


def _closure_factors(n_edges: int, pairs: np.ndarray, spec: GraphSpec, live: np.ndarray) -> list:
    """Each live edge's closure factors: the edge and its (up to three) links at either end."""
    succ: dict[int, list[int]] = {}
    pred: dict[int, list[int]] = {}
    for i, j in np.asarray(pairs).tolist():
        if live[i] and live[j]:
            succ.setdefault(i, []).append(j)
            pred.setdefault(j, []).append(i)
    factors = []
    for e in range(n_edges):
        if not live[e]:
            continue
        for links in (succ.get(e, []), pred.get(e, [])):
            links = [j for j in links if j != e][:3]
            factors.append(_Factor((e, *links), _closure_table(len(links), spec.closure_violation), "closure"))
    return factors


def _condition_on_axis(factors: list, axis_edges: set) -> list:
    """Every factor but the unaries sliced at label axis for the clamped axis edges.

    Exact — the clamp's unary is one-hot, so every sum and maximum over those edges has one term,
    and the tables are not rescaled, so log Z is unchanged — and it takes the axis's edges out of
    the cliques: the elimination stays narrow along the axis. A factor left with no edge is a
    constant, kept as a unary ``[c, 0, 0, 0]`` on one of its axis edges.
    """
    if not axis_edges:
        return factors
    out = []
    for f in factors:
        if len(f.keys) == 1 or not any(e in axis_edges for e in f.keys):
            out.append(f)
            continue
        table = f.table[tuple(A if e in axis_edges else slice(None) for e in f.keys)]
        keys = tuple(e for e in f.keys if e not in axis_edges)
        if keys:
            out.append(_Factor(keys, np.ascontiguousarray(table), f.family))
        else:
            out.append(_Factor((f.keys[0],), np.array([float(table), 0.0, 0.0, 0.0]), f.family))
    return out


def _validate(factors: list, n_edges: int) -> None:
    """gtsam segfaults on bad keys or tables: check them in Python first."""
    for f in factors:
        if not f.keys or min(f.keys) < 0 or max(f.keys) >= n_edges or len(set(f.keys)) != len(f.keys):
            raise ValueError(f"bad factor keys {f.keys}")
        if f.table.shape != (4,) * len(f.keys):
            raise ValueError(f"bad factor table for keys {f.keys}")
    if factors:  # the values of every table at once, then the culprit for the message
        values = np.concatenate([f.table.ravel() for f in factors])
        if not (np.isfinite(values).all() and (values >= 0).all()):
            bad = next(f for f in factors if not (np.isfinite(f.table).all() and (f.table >= 0).all()))
            raise ValueError(f"bad factor table for keys {bad.keys}")


def _treewidth(factors: list, n_edges: int, limit: int | None = None) -> tuple[int, list]:
    """Width and order of a greedy min-fill elimination of the factors' interaction graph.

    The width (largest neighbourhood eliminated) bounds the treewidth from above and sets the cost
    of exact inference: gtsam's largest intermediate table has ``4 ** (width + 1)`` entries. With
    ``limit``, the elimination stops as soon as the width exceeds it (the order is then partial):
    enough to tell that the graph is too wide.
    """
    adj: dict[int, set] = {v: set() for v in range(n_edges)}
    for f in factors:
        for a, b in itertools.combinations(f.keys, 2):
            adj[a].add(b)
            adj[b].add(a)
    order = [v for v, nb in adj.items() if not nb]  # unary-only edges eliminate for free
    for v in order:
        del adj[v]

    def fill_of(v: int) -> int:
        return sum(1 for a, b in itertools.combinations(adj[v], 2) if b not in adj[a])

    # fill counts are kept and refreshed only where an elimination can change them: the
    # eliminated vertex's neighbours and their neighbours (the same order as recounting all)
    fill = {v: fill_of(v) for v in adj}
    width = 0
    while adj:
        best = min(adj, key=lambda v: (fill[v], len(adj[v]), v))
        nb = adj.pop(best)
        del fill[best]
        width = max(width, len(nb))
        if limit is not None and width > limit:
            break
        for a, b in itertools.combinations(nb, 2):
            adj[a].add(b)
            adj[b].add(a)
        for a in nb:
            adj[a].discard(best)
        dirty = set(nb).union(*(adj[a] for a in nb))
        for v in dirty:
            fill[v] = fill_of(v)
        order.append(best)
    return width, order


def _split_isolated(factors: list, n_edges: int) -> tuple[np.ndarray, list]:
    """The product of the unaries of every edge in no other factor, (N, 4) (NaN rows for the
    others), and the factors gtsam has to eliminate."""
    coupled = np.zeros(n_edges, bool)
    for f in factors:
        if len(f.keys) > 1:
            coupled[list(f.keys)] = True
    alone = np.full((n_edges, 4), np.nan)
    alone[~coupled] = 1.0
    rest = []
    for f in factors:
        if len(f.keys) == 1 and not coupled[f.keys[0]]:
            alone[f.keys[0]] *= f.table
        else:
            rest.append(f)
    return alone, rest


def _merge_subsumed(factors: list) -> list:
    """The same product with every factor multiplied into a larger one that holds all its keys.

    gtsam multiplies the factors of a clique one decision tree at a time, so its cost grows with
    their number; a unary, a continuity pair inside a closure factor's keys and a repeated key set
    are folded into one table here, once, in numpy (the product, and so the MAP, log Z and every
    marginal, is unchanged up to rounding). The hosts' tables are not rescaled.
    """
    hosts: list[list] = []  # [keys, table]
    where: dict[int, list[int]] = {}  # key -> indices of hosts holding it
    for f in sorted(factors, key=lambda f: -len(f.keys)):
        keys = f.keys
        candidates = where.get(keys[0], ())
        for k in keys[1:]:
            held = where.get(k, ())
            candidates = [c for c in candidates if c in held]
        if candidates:
            h = hosts[candidates[0]]  # the first (largest) host holding every key
            # broadcast f's table over the host's axes: f's keys in the host's order
            axes = [h[0].index(k) for k in keys]
            shape = [1] * len(h[0])
            for ax in axes:
                shape[ax] = 4
            table = f.table if len(axes) == 1 or axes == sorted(axes) else np.transpose(f.table, np.argsort(axes))
            h[1] = h[1] * table.reshape(shape)
            continue
        for k in keys:
            where.setdefault(k, []).append(len(hosts))
        hosts.append([keys, np.array(f.table, float)])
    return [_Factor(tuple(k), t, "merged") for k, t in hosts]


def _gtsam_graph(factors: list, order: list):
    import gtsam

    graph = gtsam.DiscreteFactorGraph()
    for f in _merge_subsumed(factors):
        graph.add([(k, 4) for k in f.keys], np.ascontiguousarray(f.table, float).ravel().tolist())
    used = {k for f in factors for k in f.keys}
    ordering = gtsam.Ordering()
    for k in order:
        if k in used:
            ordering.push_back(k)
    return graph, ordering


def _values(labels: np.ndarray, keys) -> "object":
    import gtsam

    v = gtsam.DiscreteValues()
    for e in keys:
        v[e] = int(labels[e])
    return v


def _map_and_evidence(factors: list, n_edges: int, order: list, split: tuple | None = None
                      ) -> tuple[np.ndarray, float, float, object]:
    """MAP labelling (max-product), its log score, log Z and the sum-product Bayes tree, in gtsam.

    Edges in no factor but their unary are solved in closed form; gtsam eliminates the rest, once
    by max-product for the MAP and once by multifrontal sum-product: log Z is the MAP's
    unnormalised log score minus its log probability under that tree, and the same tree gives
    the marginals (:func:`_marginals`), so no third elimination is needed. The tree is None when
    every edge is alone. ``split`` is :func:`_split_isolated` of the factors, if already made.
    """
    alone, rest = split or _split_isolated(factors, n_edges)
    labels = np.zeros(n_edges, np.int64)
    isolated = np.flatnonzero(np.isfinite(alone[:, 0]))
    labels[isolated] = np.argmax(alone[isolated], axis=1)
    with np.errstate(divide="ignore"):
        log_z = float(np.log(alone[isolated].sum(axis=1)).sum())
    keys = sorted({k for f in rest for k in f.keys})
    bayes_tree = None
    if rest:
        graph, ordering = _gtsam_graph(rest, order)
        mpe = graph.maxProduct(ordering).argmax()
        for e in keys:
            labels[e] = mpe[e]
    chosen = labels.tolist()  # the MAP's table entries, gathered with plain indices, logged at once
    picked = np.array([f.table[tuple(chosen[k] for k in f.keys)] for f in rest], float)
    rest_score = float(np.log(np.maximum(picked, 1e-300)).sum())
    score = rest_score + float(np.log(np.maximum(alone[isolated, labels[isolated]], 1e-300)).sum())
    if not np.isfinite(score) or score < -600 or not np.isfinite(log_z):
        raise RuntimeError("the hypothesis is infeasible")
    if rest:
        bayes_tree = graph.eliminateMultifrontal(ordering)
        values = _values(labels, keys)
        p_map = float(bayes_tree.evaluate(values))
        # P(MAP) underflows only on very large graphs; the sequential Bayes net works in logs
        log_p = np.log(p_map) if p_map > 1e-250 else float(graph.sumProduct(ordering).logProbability(values))
        log_z += rest_score - log_p
    return labels, score, log_z, bayes_tree


def _marginals(factors: list, n_edges: int, order: list, bayes_tree=None, split: tuple | None = None) -> np.ndarray:
    """(N, 4) per-edge marginals (sum-product on gtsam's Bayes tree; edges alone in closed form).

    ``bayes_tree`` is the multifrontal elimination of the same factors in ``order`` if already made
    (:func:`_map_and_evidence` returns it), ``split`` their :func:`_split_isolated`.
    """
    alone, rest = split or _split_isolated(factors, n_edges)
    probs = np.where(np.isfinite(alone), alone, 0.0)
    if rest:
        if bayes_tree is None:
            graph, ordering = _gtsam_graph(rest, order)
            bayes_tree = graph.eliminateMultifrontal(ordering)
        keys = {k for f in rest for k in f.keys}
        for e, row in _tree_marginals(bayes_tree, [k for k in order if k in keys]).items():
            probs[e] = row
    return probs / np.maximum(probs.sum(axis=1, keepdims=True), 1e-300)


def _summed_to(factor, keep: set):
    """``factor`` (a gtsam DecisionTreeFactor) with every key outside ``keep`` summed out."""
    import gtsam

    drop = [k for k in factor.keys() if k not in keep]
    if not drop:
        return factor
    ordering = gtsam.Ordering()
    for k in drop:
        ordering.push_back(k)
    out = factor.sum(ordering)
    return out if isinstance(out, gtsam.DecisionTreeFactor) else gtsam.DecisionTreeFactor(out)


def _tree_marginals(bayes_tree, order: list) -> dict:
    """Every variable's marginal (4,) from a sum-product Bayes tree, by one pass from the roots.

    Each clique holds P(frontals | separator); its joint marginal is that conditional times the
    separator's marginal, which its parent's joint marginal gives by summing out the rest. The
    parent is the clique of the separator variable eliminated first. Equal to gtsam's
    ``marginalFactor`` per variable (to 1e-16 on the shipped model's graphs) at half its cost:
    ``marginalFactor`` eliminates a small graph for every variable.
    """
    import gtsam

    position = {k: i for i, k in enumerate(order)}
    owner: dict[int, int] = {}  # variable -> the first frontal key of its clique
    joint: dict[int, object] = {}
    separator_marginals: dict[tuple, object] = {}
    out: dict[int, np.ndarray] = {}
    values = gtsam.DiscreteValues()
    for e in reversed(order):  # a parent's frontals are eliminated after its children's
        if e in owner:
            continue
        conditional = bayes_tree.clique(e).conditional()
        clique_keys = conditional.keys()
        frontals, separator = clique_keys[: conditional.nrFrontals()], clique_keys[conditional.nrFrontals():]
        factor = gtsam.DecisionTreeFactor(conditional)
        if separator:
            parent = owner[min(separator, key=position.__getitem__)]
            key = (parent, tuple(sorted(separator)))
            if key not in separator_marginals:
                separator_marginals[key] = _summed_to(joint[parent], set(separator))
            factor = factor * separator_marginals[key]
        joint[frontals[0]] = factor
        # gtsam's sums cost by the size of the table summed: the separator goes first, once
        frontal_joint = _summed_to(factor, set(frontals)) if separator and len(frontals) > 1 else factor
        for v in frontals:
            owner[v] = frontals[0]
            marginal = _summed_to(frontal_joint, {v})
            row = np.zeros(4)
            for s in range(4):
                values[v] = s
                row[s] = marginal(values)
            out[v] = row
    return out


@dataclass(frozen=True, slots=True)
class GraphResult:
    """What the factor graph decided for a frame.

    Attributes
    ----------
    labels : (N,) int64
        MAP label of every edge (:data:`LABELS` indices).
    marginals : (N, 4) float64
        Per-edge label probabilities (rows sum to 1), mixed over the hypotheses.
    axes : tuple of tuple of int
        The MAP hypothesis: the candidate runs labelled axis.
    chosen : tuple of int
        Their candidate indices.
    hypothesis_probability : (H,) float64
        Posterior of each hypothesis tried (those under 1 % set to 0).
    hypotheses : tuple of tuple of int
        Candidate indices of each hypothesis.
    hypothesis_labels : (H, N) int64
        The MAP labelling under each hypothesis.
    hypothesis_log_prior, hypothesis_log_evidence : (H,) float64
        log prior(h) and log Z_h of each hypothesis; the posterior is
        ``softmax(log prior + evidence_temperature · log Z)``.
    treewidth : int
    path : str
        "exact", or the furthest fallback step any hypothesis needed: "exact, triads dropped",
        "exact, triads and closure dropped", "exact, pruned to max_live edges", "unary only".
    n_factors : int
        Factors of the largest hypothesis: its unaries and the frame's structural factors, these
        already multiplied into the fewest tables that hold them.
    ms : float
        Inference time (milliseconds), building included.
    """

    labels: np.ndarray
    marginals: np.ndarray
    axes: tuple
    chosen: tuple
    hypothesis_probability: np.ndarray
    hypotheses: tuple
    hypothesis_labels: np.ndarray
    hypothesis_log_prior: np.ndarray
    hypothesis_log_evidence: np.ndarray
    treewidth: int
    path: str
    n_factors: int
    ms: float


def _hypotheses(axes: Axes, n_folds: int | None, spec: GraphSpec) -> tuple[list, np.ndarray]:
    """Candidate sets to condition on, and the log prior of each.

    The pool is the ``spec.hypotheses`` most probable candidates none of which is another reading
    of a more probable one (:meth:`AxisCandidates.same_axis`: runs sharing an edge, or lying along
    one line): such variants of one axis cannot be chosen together, so a pool of them would leave
    no second axis to combine with.
    """
    cand = axes.candidates
    p = np.clip(axes.probability, 1e-4, 1 - 1e-4)
    top = list(itertools.islice(cand.distinct(np.argsort(-p, kind="stable")), spec.hypotheses))
    sizes = [n_folds] if (n_folds is not None and spec.has("axis_count")) else [0, 1, 2]
    sets, logp = [], []
    for k in sizes:
        for combo in itertools.combinations(top, min(k, len(top))):
            runs = [set(cand.edges[i]) for i in combo]
            if any(a & b for a, b in itertools.combinations(runs, 2)):
                continue
            if n_folds is None and combo and max(axes.probability[i] for i in combo) < spec.min_axis_probability:
                continue
            lp = sum(np.log(p[i]) if i in combo else np.log(1 - p[i]) for i in top)
            if spec.has("axis_count") and n_folds is None:
                lp += np.log(max(spec.count_prior[min(k, 2)], 1e-12))
            sets.append(tuple(combo))
            logp.append(lp)
    if not sets:
        sets, logp = [()], [0.0]
    return sets, np.asarray(logp, float)


_FALLBACKS = ("exact", "triads", "closure", "pruned", "continuity")
"""What the fallback does, step by step, while the treewidth exceeds ``max_treewidth``: drop the
triad factors, then the closure factors, then fix all but the ``max_live`` edges least likely
noise to noise, then drop continuity (the unary factors alone are always exact)."""
_FALLBACK_PATHS = ("exact", "exact, triads dropped", "exact, triads and closure dropped",
                   "exact, pruned to max_live edges", "unary only")


def _without(spec: GraphSpec, family: str) -> GraphSpec:
    fields = {k: getattr(spec, k) for k in GraphSpec.__dataclass_fields__}
    return GraphSpec(**{**fields, "families": tuple(f for f in spec.families if f != family)})


def junction_links(edges: Edges, junctions: Junctions, bridge_frac: float) -> np.ndarray:
    """The junction pairs, plus links across gaps: an edge end that no pair uses is linked to the
    nearest (at most two) ends of the right kind within ``bridge_frac·max_dx``. (P, 2), i → j."""
    n = len(edges)
    pairs = np.asarray(junctions.pairs, np.int64).reshape(-1, 2)
    if n < 2:
        return pairs
    gap = end_to_start_gaps(edges)
    reach = bridge_frac * edges.max_dx
    has_out = np.zeros(n, bool)
    has_in = np.zeros(n, bool)
    has_out[pairs[:, 0]] = True
    has_in[pairs[:, 1]] = True
    extra = []
    for i in np.flatnonzero(~has_out):
        for j in np.argsort(gap[i])[:2]:
            if gap[i, j] < reach:
                extra.append((int(i), int(j)))
    for j in np.flatnonzero(~has_in):
        for i in np.argsort(gap[:, j])[:2]:
            if gap[i, j] < reach:
                extra.append((int(i), int(j)))
    if not extra:
        return pairs
    return np.unique(np.concatenate([pairs, np.asarray(extra, np.int64)]), axis=0)


def tempered_marginals(marginals: np.ndarray, temperature: float) -> np.ndarray:
    """Temperature scaling of per-edge marginals (N, 4): P ∝ P^(1/T) per row, rows summing to 1
    (``GraphSpec.marginal_temperature``; the argmax of each row does not move)."""
    out = np.maximum(np.asarray(marginals, float), 1e-300) ** (1.0 / temperature)
    return out / out.sum(axis=1, keepdims=True)


def infer_labels(
    edges: Edges, junctions: Junctions, beliefs: JunctionBeliefs, axes: Axes, affinity: dict,
    n_folds: int | None = None, spec: "GraphSpec | str" = "full", model: EdgeUnaryModel | None = None,
) -> GraphResult:
    """Label every edge jointly: MAP by max-product, marginals by sum-product, over axis hypotheses.

    Parameters
    ----------
    edges, junctions, beliefs, axes
        Outputs of the earlier stages.
    affinity : dict
        :func:`foldsense.search.layer_affinity` of the frame (the edge classifier reads it).
    n_folds : int or None
        Known number of folds, or None.
    spec : GraphSpec or str
        A model spec or its name in ``graphs/``.
    model : EdgeUnaryModel, optional
        Defaults to the shipped one.
    """
    t0 = time.perf_counter()
    spec = load_spec(spec)
    model = model or EdgeUnaryModel.default()
    n = len(edges)
    cand = axes.candidates
    unary = model.probability(edge_features(edges, junctions, affinity, axes)) if n else np.zeros((0, 4))
    on_candidate = np.zeros(n, bool)
    for run in cand.edges:
        on_candidate[list(run)] = True
    fixed_noise = (unary[:, N] >= spec.prune_noise) & ~on_candidate if n else np.zeros(0, bool)
    sets, log_prior = _hypotheses(axes, n_folds, spec)
    solvable = log_prior >= log_prior.max() - spec.prior_gap
    sets, log_prior = [h for h, k in zip(sets, solvable, strict=True) if k], log_prior[solvable]
    links = junction_links(edges, junctions, spec.bridge_frac)
    results, log_post = [], []
    width_max, path, n_factors = 0, "exact", 0
    # the fallback step and pruning are settled once per frame on the factors' structure without
    # any axis: a hypothesis conditions its axis edges out of the factors, which can only narrow
    # the elimination, so each hypothesis then takes its own order within the same width
    local, noise = spec, fixed_noise.copy()
    for step in _FALLBACKS:
        if step == "pruned":  # keep the max_live edges least likely noise (and the candidates')
            keep = np.argsort(unary[:, N], kind="stable")[: spec.max_live]
            noise = (noise | ~np.isin(np.arange(n), keep)) & ~on_candidate
        elif step != "exact":
            local = _without(local, step)
        # the width depends on the factors' keys only: their tables are made for the step kept
        scopes = _structural_factors(n, links, junctions.triads, beliefs.proba, model.pair_table, local, ~noise,
                                     tables=False)
        width, _ = _treewidth(scopes, n, limit=spec.max_treewidth)
        if width <= spec.max_treewidth:
            break
    if step != "exact":
        path = _FALLBACK_PATHS[_FALLBACKS.index(step)]
    structure = _structural_factors(n, links, junctions.triads, beliefs.proba, model.pair_table, local, ~noise)
    # multiplied into hosts once per frame (the same product: conditioning a product is the
    # product of the conditioned factors), so each hypothesis merges only its unaries in
    structure = _merge_subsumed(structure)
    for combo in sets:  # every hypothesis shares the structure
        axis_edges = set().union(*(set(cand.edges[i]) for i in combo)) if combo else set()
        # the axis edges are candidates', which are never pruned: one structure serves every hypothesis
        factors = _hypothesis_factors(structure, n, unary, axis_edges, local, noise)
        _validate(factors, n)
        width, order = _treewidth(factors, n)
        width_max = max(width_max, width)
        n_factors = max(n_factors, len(factors))
        try:
            split = _split_isolated(factors, n)
            labels, score, log_z, bayes_tree = _map_and_evidence(factors, n, order, split)
        except RuntimeError:
            continue
        results.append([combo, labels, None, factors, order, bayes_tree, split])
        log_post.append(log_z)
    if not results:  # every hypothesis infeasible: nothing is folded
        labels = np.where(edges.outline, L, N).astype(np.int64)
        marg = np.zeros((n, 4))
        marg[np.arange(n), labels] = 1.0
        return GraphResult(labels, marg, (), (), np.zeros(0), (), np.zeros((0, n), np.int64), np.zeros(0), np.zeros(0),
                           width_max, path, n_factors, 1e3 * (time.perf_counter() - t0))
    kept = [sets.index(r[0]) for r in results]
    lp = spec.evidence_temperature * np.asarray(log_post) + log_prior[kept]
    w = np.exp(lp - lp.max())
    w /= w.sum()
    best = int(np.argmax(lp))
    # marginals of the hypotheses that carry weight (the rest would add less than 1 % each)
    heavy = w >= 0.01
    w = np.where(heavy, w, 0.0)
    w /= w.sum()
    for r, h in zip(results, heavy, strict=True):
        r[2] = _marginals(r[3], n, r[4], r[5], r[6]) if h else np.zeros((n, 4))
    marg = np.tensordot(w, np.stack([r[2] for r in results]), axes=(0, 0))
    marg /= np.maximum(marg.sum(axis=1, keepdims=True), 1e-300)
    marg = tempered_marginals(marg, spec.marginal_temperature)
    combo = results[best][0]
    return GraphResult(
        labels=results[best][1], marginals=marg, axes=tuple(tuple(cand.edges[i]) for i in combo), chosen=tuple(combo),
        hypothesis_probability=w, hypotheses=tuple(r[0] for r in results),
        hypothesis_labels=np.stack([r[1] for r in results]), hypothesis_log_prior=log_prior[kept],
        hypothesis_log_evidence=np.asarray(log_post), treewidth=width_max, path=path,
        n_factors=n_factors, ms=1e3 * (time.perf_counter() - t0),
    )
