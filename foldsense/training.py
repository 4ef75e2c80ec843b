"""Training the junction dictionary from synthetic scenes (beside the pipeline).

``foldsense train`` calls :func:`train_dictionary`: scenes from training seeds (never evaluation
seeds), their junctions labelled by :mod:`foldsense.truth`, and the paper's two forests — one for
all junctions, one for outline-corner junctions only — fitted with 160 trees of depth at most 20,
packed as :class:`~foldsense.dictionary.PackedForest` and saved with their training config.
"""

from __future__ import annotations

import platform
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import sklearn
from tqdm import tqdm

from . import __version__
from .dictionary import FOREST_FILES, PackedForest
from .errors import ModelError
from .evaluate import TRAIN_SEEDS
from .junctions import FEATURE_NAMES, PAPER_FEATURE_NAMES
from .synth import SceneConfig, make_scene
from .truth import label_scene

__all__ = [
    "TrainingConfig",
    "Samples",
    "collect_samples",
    "train_dictionary",
    "AxisTrainingConfig",
    "collect_axis_samples",
    "train_axis_model",
    "axis_truth",
    "garment_extent_px",
    "GraphTrainingConfig",
    "collect_edge_samples",
    "train_edge_model",
    "fit_graph_temperatures",
]


DEFAULT_DISTANCE_RANGE = SceneConfig().distance_range
"""The training scenes' camera distance (metres): the generator's default."""


def _check_training_seeds(first_seed: int, scenes: int) -> None:
    last = first_seed + scenes - 1
    if first_seed not in TRAIN_SEEDS or last not in TRAIN_SEEDS:
        raise ValueError(f"training seeds {first_seed}..{last} leave the training range {TRAIN_SEEDS}")


def _analysed_scenes(seeds, progress: bool, dictionary=None, distance_range: tuple = DEFAULT_DISTANCE_RANGE):
    """For each seed (folds cycle 0, 1, 2) the depth stage accepts: the scene (camera
    ``distance_range`` metres above the table) and the low-level stages' outputs (frame, edges,
    junctions, beliefs)."""
    from .depth import prepare_depth
    from .dictionary import classify_junctions
    from .edges import detect_edges
    from .errors import FoldsenseError
    from .junctions import find_junctions

    for seed in tqdm(list(seeds), desc="scenes", unit="scene", disable=not progress):
        scene = make_scene(int(seed), n_folds=int(seed) % 3, distance_range=tuple(distance_range))
        try:
            frame = prepare_depth(scene.depth, intrinsics=scene.intrinsics)
        except FoldsenseError:
            continue
        edges = detect_edges(frame)
        junctions = find_junctions(edges)
        yield scene, frame, edges, junctions, classify_junctions(junctions, dictionary)


@dataclass(frozen=True, slots=True)
class TrainingConfig:
    """How the shipped forests are made; everything needed to reproduce them.

    Attributes
    ----------
    scenes : int
        Training scenes, seeds ``first_seed …``; folds alternate 1, 2.
    first_seed : int
        Must lie in :data:`~foldsense.evaluate.TRAIN_SEEDS` with all the others.
    n_estimators, max_depth : int
        The paper's 160 trees of depth 20.
    cap_per_target : int
        At most this many orderings per forest target (the paper used 200 examples per type).
    seed : int
        The forests' random state.
    features : {"extended", "paper"}
        All of :data:`~foldsense.junctions.FEATURE_NAMES`, or the paper's ten only (the ablation).
    distance_range : (float, float)
        The camera's distance above the table in the training scenes (metres).
    """

    scenes: int = 1000
    first_seed: int = 0
    n_estimators: int = 160
    max_depth: int = 20
    cap_per_target: int = 600
    seed: int = 0
    features: str = "extended"
    distance_range: tuple = DEFAULT_DISTANCE_RANGE

    def __post_init__(self) -> None:
        if self.features not in ("extended", "paper"):
            raise ValueError(f"features must be 'extended' or 'paper', not {self.features!r}")
        _check_training_seeds(self.first_seed, self.scenes)


@dataclass(frozen=True, slots=True)
class Samples:
    """Forest inputs: one row per triad ordering.

    Attributes
    ----------
    x : (S, F) float64
        :data:`~foldsense.junctions.FEATURE_NAMES`.
    y : (S,) int64
        Forest targets.
    outline : (S,) bool
        The triad is an outline corner with an interior edge.
    seed : (S,) int64
        Scene seed of each row.
    """

    x: np.ndarray
    y: np.ndarray
    outline: np.ndarray
    seed: np.ndarray


def collect_samples(seeds, *, progress: bool = True, distance_range: tuple = DEFAULT_DISTANCE_RANGE) -> Samples:
    """Label the junctions of one scene per seed (folds alternate 1, 2; the camera
    ``distance_range`` metres above the table) and stack their orderings."""
    xs, ys, outs, ss = [], [], [], []
    for seed in tqdm(list(seeds), desc="scenes", unit="scene", disable=not progress):
        labelled = label_scene(make_scene(int(seed), n_folds=1 + int(seed) % 2, distance_range=tuple(distance_range)))
        if labelled is None:
            continue
        j = labelled.junctions
        xs.append(j.features.reshape(-1, j.features.shape[-1]))
        ys.append(labelled.targets.reshape(-1))
        outs.append(np.repeat(j.triad_corner >= 0, 3))
        ss.append(np.full(labelled.targets.size, int(seed)))
    if not xs:
        return Samples(np.zeros((0, len(FEATURE_NAMES))), np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0, np.int64))
    return Samples(np.nan_to_num(np.concatenate(xs)), np.concatenate(ys), np.concatenate(outs), np.concatenate(ss))


def _fit(samples: Samples, select: np.ndarray, config: TrainingConfig, metadata: dict) -> PackedForest:
    from sklearn.ensemble import RandomForestClassifier

    rng = np.random.default_rng(config.seed)
    idx = []
    for target in np.unique(samples.y[select]):
        rows = np.flatnonzero(select & (samples.y == target))
        idx.append(rng.choice(rows, min(config.cap_per_target, len(rows)), replace=False))
    idx = np.sort(np.concatenate(idx))
    names = FEATURE_NAMES if config.features == "extended" else PAPER_FEATURE_NAMES
    forest = RandomForestClassifier(
        n_estimators=config.n_estimators, max_depth=config.max_depth, random_state=config.seed, n_jobs=1
    ).fit(samples.x[idx][:, : len(names)], samples.y[idx])
    counts = np.bincount(samples.y[idx], minlength=1).tolist()
    return PackedForest.from_sklearn(
        forest, {**metadata, "training_rows": int(len(idx)), "rows_per_target": counts}, feature_names=names
    )


def train_dictionary(config: TrainingConfig = TrainingConfig(), out_dir: str | Path | None = None, *, progress: bool = True) -> dict[str, PackedForest]:
    """Train the two forests from ``config`` and (if ``out_dir``) save them there.

    Returns ``{"all": PackedForest, "outline": PackedForest}``.
    """
    samples = collect_samples(range(config.first_seed, config.first_seed + config.scenes), progress=progress,
                              distance_range=config.distance_range)
    if len(samples.y) == 0:
        raise ValueError("no junctions in the training scenes")
    metadata = {
        "training_config": asdict(config),
        "foldsense": __version__,
        "scikit_learn": sklearn.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }
    forests = {
        "all": _fit(samples, np.ones(len(samples.y), bool), config, {**metadata, "forest": "all junctions"}),
        "outline": _fit(samples, samples.outline, config, {**metadata, "forest": "outline junctions"}),
    }
    if out_dir is not None:
        for name, forest in forests.items():
            forest.save(Path(out_dir) / FOREST_FILES[name])
    return forests


# --- the axis SVM ------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class AxisTrainingConfig:
    """How the shipped axis SVM is made.

    Attributes
    ----------
    scenes : int
        Training scenes, seeds ``first_seed …``; folds cycle 0, 1, 2 (unfolded garments give
        the SVM its negatives for an unknown fold count).
    first_seed : int
        In :data:`~foldsense.evaluate.TRAIN_SEEDS`, and apart from the dictionary's training seeds,
        so the forests' readings are those of unseen scenes.
    c_grid : tuple of float
        SVM regularisation values tried by 5-fold cross-validation grouped by scene.
    degree : int
        The polynomial kernel's degree (the paper's 5).
    coef0 : float
        The kernel's independent term, ``(gamma ⟨x, y⟩ + coef0)^degree``: with 0 (scikit-learn's
        default) the kernel holds the degree-5 products alone and no term of lower degree.
    match_frac : float
        A candidate is a true axis when its Hausdorff distance to one is at most this fraction of
        the garment's horizontal extent (the evaluation's criterion).
    seed : int
    class_weight : str or None
        The SVC's class weights: None (every candidate counts once) or "balanced" (the axes,
        6 % of the candidates, weighted up to half the loss; until 2026-12-18). Balanced, the
        margin leans towards the axes: with the same ranking of the one-fold candidates (the
        true axis on top in 80.0 / 80.3 % of 300 training scenes, 440,000–) an unfolded garment
        had a candidate above 0.5 in 10.5 % of 190 scenes (425,000–), unweighted in 6.3 %; the
        cross-validated F1 0.823 / 0.831. The price: fewer axes accepted when the count is unknown
        (one fold, exact sets, dfs / graph: 79.3 / 74.7 → 76.0 / 74.7 % on 150 training scenes from
        472,000; unfolded without an axis 88.0 / 90.7 → 91.3 / 92.7 % from 473,000).
    distance_range : (float, float)
        The camera's distance above the table in the training scenes (metres).
    """

    scenes: int = 1000
    first_seed: int = 100_000
    c_grid: tuple = (0.0001, 0.001, 0.01, 0.1, 1.0)
    degree: int = 5
    coef0: float = 1.0
    match_frac: float = 0.07
    seed: int = 0
    class_weight: str | None = None
    distance_range: tuple = DEFAULT_DISTANCE_RANGE

    def __post_init__(self) -> None:
        _check_training_seeds(self.first_seed, self.scenes)


def garment_extent_px(mask: np.ndarray) -> float:
    """Horizontal extent (pixels) of a garment mask: the paper's ``max_dx``."""
    cols = np.flatnonzero(np.asarray(mask).any(axis=0))
    return float(cols[-1] - cols[0] + 1) if cols.size else 0.0


def axis_truth(segments: np.ndarray, true_axes: np.ndarray, tolerance_px: float) -> np.ndarray:
    """Whether each candidate segment lies within ``tolerance_px`` (Hausdorff) of a true axis."""
    from .axis import segment_hausdorff

    return np.array([any(segment_hausdorff(s, a) <= tolerance_px for a in true_axes) for s in segments], bool)


def collect_axis_samples(seeds, *, match_frac: float = 0.07, progress: bool = True, dictionary=None,
                         distance_range: tuple = DEFAULT_DISTANCE_RANGE) -> Samples:
    """Axis candidates of one scene per seed (folds cycle 0, 1, 2), their features and truth."""
    from .axis import AXIS_FEATURE_NAMES, axis_candidates

    xs, ys, ss = [], [], []
    for scene, frame, edges, junctions, beliefs in _analysed_scenes(seeds, progress, dictionary, distance_range):
        cand = axis_candidates(edges, junctions, beliefs, height=frame.height, garment_mask=frame.garment_mask)
        if len(cand) == 0:
            continue
        seed = int(scene.seed)
        truth = axis_truth(cand.segment, scene.axes, match_frac * garment_extent_px(scene.garment_mask))
        # a run sharing edges with a true axis without matching it (a piece of the axis, or the axis
        # run on into the next edge) is neither: it is left out rather than taught as a negative
        on_axis = set().union(*(set(cand.edges[i]) for i in np.flatnonzero(truth)))
        keep = truth | np.array([not (set(r) & on_axis) for r in cand.edges], bool)
        xs.append(cand.features[keep])
        ys.append(truth[keep].astype(np.int64))
        ss.append(np.full(int(keep.sum()), int(seed)))
    if not xs:
        return Samples(np.zeros((0, len(AXIS_FEATURE_NAMES))), np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0, np.int64))
    y = np.concatenate(ys)
    return Samples(np.concatenate(xs), y, np.zeros(len(y), bool), np.concatenate(ss))


def train_axis_model(
    config: AxisTrainingConfig = AxisTrainingConfig(), out_dir: str | Path | None = None, *, progress: bool = True, dictionary=None
):
    """Fit the axis SVM (5-fold cross-validation of C, grouped by scene) and optionally save it.

    Returns the :class:`~foldsense.axis.AxisModel`; its metadata holds the training config, the
    chosen C and the cross-validated F1. ``dictionary`` reads the junctions (default: the shipped
    forests).
    """
    from sklearn.calibration import CalibratedClassifierCV
    from sklearn.metrics import f1_score, make_scorer
    from sklearn.model_selection import GridSearchCV, GroupKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import MinMaxScaler
    from sklearn.svm import SVC

    from .axis import AXIS_MODEL_FILE, AxisModel

    samples = collect_axis_samples(range(config.first_seed, config.first_seed + config.scenes),
                                   match_frac=config.match_frac, progress=progress, dictionary=dictionary,
                                   distance_range=config.distance_range)
    if len(np.unique(samples.y)) < 2:
        raise ValueError("the training scenes gave no axis candidates of both kinds")
    # the SVM sees each feature within its central 99 % (so does every later input, AxisModel.decision)
    low, high = np.percentile(samples.x, [0.5, 99.5], axis=0)
    x = np.clip(samples.x, low, high)
    # Platt probabilities by a sigmoid fitted on held-out folds (what SVC(probability=True) did)
    svm = CalibratedClassifierCV(SVC(kernel="poly", degree=config.degree, coef0=config.coef0,
                                     class_weight=config.class_weight), method="sigmoid", ensemble=False, cv=5)
    # the clipped range onto [0, 1]: a degree-5 polynomial over standardised features (unbounded,
    # their products largest in the corners few candidates fill) gave a run with arrows at both ends,
    # full width and a double layer P = 0.003, falling as its arrow readings grew more certain; over
    # the unit box it reads 0.86 and rises with the evidence
    pipe = make_pipeline(MinMaxScaler(), svm)
    # a fold of a small training set may hold no axis: it scores F1 0 instead of a warning
    f1 = make_scorer(f1_score, zero_division=0.0)
    search = GridSearchCV(pipe, {"calibratedclassifiercv__estimator__C": list(config.c_grid)}, scoring=f1,
                          cv=GroupKFold(n_splits=5), n_jobs=1)
    search.fit(x, samples.y, groups=samples.seed)
    steps = search.best_estimator_.named_steps
    scaler, calibrated = steps["minmaxscaler"], steps["calibratedclassifiercv"]
    metadata = {
        "training_config": asdict(config),
        "best_C": float(search.best_params_["calibratedclassifiercv__estimator__C"]),
        "cv_f1": float(search.best_score_),
        "candidates": int(len(samples.y)),
        "true_axes": int(samples.y.sum()),
        "foldsense": __version__,
        "scikit_learn": sklearn.__version__,
    }
    model = AxisModel.from_sklearn(scaler, calibrated, metadata, feature_low=low, feature_high=high)
    # the packed model must agree with scikit-learn on the training rows
    expected = search.best_estimator_.predict_proba(x)[:, 1]
    if not np.allclose(model.probability(samples.x), expected, atol=1e-6):
        raise ModelError("the packed axis SVM disagrees with scikit-learn")
    if out_dir is not None:
        model.save(Path(out_dir) / AXIS_MODEL_FILE)
    return model


# --- the factor graph's learned tables ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class GraphTrainingConfig:
    """How the shipped edge classifier and continuity table of the factor graph are made.

    Attributes
    ----------
    scenes : int
        Training scenes from ``first_seed``; folds cycle 0, 1, 2.
    first_seed : int
        Apart from the dictionary's and the axis SVM's seeds: the edge features read both models.
    c : float
        Inverse regularisation of the logistic regression.
    distance_range : (float, float)
        The camera's distance above the table in the training scenes (metres).
    """

    scenes: int = 1000
    first_seed: int = 300_000
    c: float = 1.0
    distance_range: tuple = DEFAULT_DISTANCE_RANGE

    def __post_init__(self) -> None:
        _check_training_seeds(self.first_seed, self.scenes)


def collect_edge_samples(seeds, *, progress: bool = True, dictionary=None, axis_model=None,
                         distance_range: tuple = DEFAULT_DISTANCE_RANGE):
    """Edge features, true labels and the true label pairs of junction links, one scene per seed
    (``dictionary`` and ``axis_model`` read the junctions and rank the axes; default: the shipped ones)."""
    from .axis import axis_candidates, select_axes
    from .graph import edge_features
    from .search import layer_affinity
    from .truth import match_edges

    xs, ys, pair_labels = [], [], []
    for scene, frame, edges, junctions, beliefs in _analysed_scenes(seeds, progress, dictionary, distance_range):
        if len(edges) == 0:
            continue
        candidates = axis_candidates(edges, junctions, beliefs, height=frame.height, garment_mask=frame.garment_mask)
        axes = select_axes(candidates, None, axis_model)
        affinity = layer_affinity(junctions, beliefs)
        label = match_edges(edges, scene).label.astype(np.int64)
        xs.append(edge_features(edges, junctions, affinity, axes))
        ys.append(label)
        if len(junctions.pairs):
            pair_labels.append(label[junctions.pairs])
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    pairs = np.concatenate(pair_labels) if pair_labels else np.zeros((0, 2), np.int64)
    return x, y, pairs


def train_edge_model(config: GraphTrainingConfig = GraphTrainingConfig(), out_dir: str | Path | None = None, *,
                     progress: bool = True, dictionary=None, axis_model=None):
    """Fit the unary edge classifier and the continuity table; optionally save them.

    ``dictionary`` and ``axis_model``: the models the edge features read (default: the shipped ones).
    """
    from sklearn.linear_model import LogisticRegression
    from sklearn.preprocessing import StandardScaler

    from .graph import EDGE_MODEL_FILE, EdgeUnaryModel

    x, y, pairs = collect_edge_samples(range(config.first_seed, config.first_seed + config.scenes), progress=progress,
                                       dictionary=dictionary, axis_model=axis_model, distance_range=config.distance_range)
    scaler = StandardScaler().fit(x)
    clf = LogisticRegression(C=config.c, max_iter=2000).fit(scaler.transform(x), y)
    if list(clf.classes_) != [0, 1, 2, 3]:
        raise ValueError("the training scenes did not give edges of all four labels")
    # continuity: how much more often two linked edges carry labels (a, b) than chance
    joint = np.ones((4, 4))  # add-one smoothing
    np.add.at(joint, (pairs[:, 0], pairs[:, 1]), 1.0)
    joint /= joint.sum()
    marginal = np.bincount(y, minlength=4) / len(y)
    pair_table = joint / np.outer(marginal, marginal)
    model = EdgeUnaryModel(
        mean=scaler.mean_, scale=scaler.scale_, coef=clf.coef_, intercept=clf.intercept_, pair_table=pair_table,
        metadata={"training_config": asdict(config), "edges": int(len(y)), "pairs": int(len(pairs)),
                  "label_counts": np.bincount(y, minlength=4).tolist(), "train_accuracy": float(clf.score(scaler.transform(x), y)),
                  "foldsense": __version__, "scikit_learn": sklearn.__version__},
    )
    if out_dir is not None:
        model.save(Path(out_dir) / EDGE_MODEL_FILE)
    return model


def fit_graph_temperatures(
    seeds_by_folds: dict, *, spec="full", grid: tuple = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0),
    beta_grid: tuple = (0.0, 0.02, 0.05, 0.1, 0.2, 0.5), progress: bool = True,
) -> dict:
    """Score the factor graph's ``marginal_temperature`` T and ``evidence_temperature`` β.

    The scenes (``{n_folds: seeds}``, training seeds apart from every model's) are analysed once
    with the fold count known and T = 1. Each T of ``grid`` then scales the marginals,
    P ∝ P_graph^(1/T) per edge (the MAP does not move), scored by the mean negative log-likelihood
    of the true labels (:func:`foldsense.truth.match_edges`), their Brier score (the squared error
    of the four probabilities) and the expected calibration error of P(upper). The log-likelihood
    is ruled by the few edges a hypothesis clamps against their truth (an axis edge of a wrong axis
    keeps P(its label) ≈ 0 at any T) and falls without end as T grows; the Brier score and the ECE
    are bounded. Each β of ``beta_grid`` re-chooses every scene's hypothesis among those solved,
    by log prior + β · log Z (the stored terms of :class:`~foldsense.graph.GraphResult`), and is
    scored by the share of scenes whose chosen axes, lengthened as :func:`~foldsense.analyze`
    lengthens them, all match a true axis.

    Returns
    -------
    dict
        ``"nll"``, ``"brier"`` and ``"ece_upper"`` per T; ``"axes_right"`` per β; ``"best"``: the T of
        least Brier score and of least ECE, the β of most scenes right; ``"edges"``,
        ``"clamped_wrong"`` (edges whose true label has P < 1e-6 at T = 1), ``"scenes"`` and the seeds.
    """
    from dataclasses import replace as _replace

    from .analysis import analyze
    from .axis import lengthen_axis
    from .errors import FoldsenseError
    from .evaluate import AXIS_MATCH_FRAC, expected_calibration_error
    from .graph import load_spec, tempered_marginals
    from .truth import match_edges
    from .types import Label

    base = _replace(load_spec(spec), marginal_temperature=1.0)
    # per scene: the marginals, the true labels, and (log prior, log Z, whether each hypothesis is right)
    probs, labels, hypotheses = [], [], []
    for folds, seeds in seeds_by_folds.items():
        _check_training_seeds(int(seeds[0]), len(seeds))
        for seed in tqdm(seeds, desc=f"{folds} fold(s)", unit="scene", disable=not progress):
            scene = make_scene(int(seed), n_folds=int(folds))
            try:
                res = analyze(scene.depth, n_folds=int(folds), method="graph", graph=base, intrinsics=scene.intrinsics)
            except FoldsenseError:
                continue
            probs.append(np.asarray(res.marginals, float))
            labels.append(match_edges(res.edge_set, scene).label.astype(np.int64))
            g, cand = res.graph_result, res.axis_set.candidates
            tol = AXIS_MATCH_FRAC * garment_extent_px(scene.garment_mask)

            lengthened: dict = {}  # candidate index -> its lengthened segment (hypotheses share candidates)

            def right(combo) -> bool:
                for i in combo:
                    if i not in lengthened:
                        lengthened[i] = lengthen_axis(res.frame.height, res.frame.garment_mask, res.edge_set,
                                                      cand.segment[i])
                axes = np.array([lengthened[i] for i in combo]).reshape(-1, 2, 2)
                return len(combo) == len(scene.axes) and bool(axis_truth(scene.axes, axes, tol).all())

            hypotheses.append((np.asarray(g.hypothesis_log_prior, float), np.asarray(g.hypothesis_log_evidence, float),
                               np.array([right(h) for h in g.hypotheses], bool)))
    p = np.concatenate(probs) if probs else np.zeros((0, 4))
    y = np.concatenate(labels) if labels else np.zeros(0, np.int64)
    nll, brier, ece = {}, {}, {}
    onehot = np.eye(4)[y]
    for t in grid:
        q = tempered_marginals(p, t)
        nll[float(t)] = float(-np.mean(np.log(np.maximum(q[np.arange(len(y)), y], 1e-300)))) if len(y) else float("nan")
        brier[float(t)] = float(np.mean(((q - onehot) ** 2).sum(axis=1))) if len(y) else float("nan")
        ece[float(t)] = expected_calibration_error(q[:, int(Label.UPPER)], y == int(Label.UPPER))
    axes_right = {}
    for beta in beta_grid:
        chosen = [ok[int(np.argmax(prior + beta * log_z))] if len(ok) else False for prior, log_z, ok in hypotheses]
        axes_right[float(beta)] = float(np.mean(chosen)) if chosen else float("nan")
    best = {"marginal_temperature_brier": min(brier, key=brier.get) if len(y) else None,
            "marginal_temperature_ece": min(ece, key=ece.get) if len(y) else None,
            "evidence_temperature": max(axes_right, key=axes_right.get) if hypotheses else None}
    return {"nll": nll, "brier": brier, "ece_upper": ece, "axes_right": axes_right, "best": best, "edges": int(len(y)),
            "clamped_wrong": int((p[np.arange(len(y)), y] < 1e-6).sum()) if len(y) else 0, "scenes": len(hypotheses),
            "seeds": {int(k): [int(v[0]), int(v[-1])] for k, v in seeds_by_folds.items()}}
