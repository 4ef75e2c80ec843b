"""Evaluation on held-out synthetic scenes. Beside the pipeline: it calls the stages and scores them.

Seeds: training and tuning draw from :data:`TRAIN_SEEDS`, evaluation from :data:`EVAL_SEEDS`;
the two ranges are disjoint, and nothing is ever tuned on an evaluation seed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .depth import prepare_depth
from .errors import FoldsenseError, SeedRangeError
from .raster import unbinned_points
from .synth import SceneConfig, make_scene

__all__ = [
    "TRAIN_SEEDS",
    "EVAL_SEEDS",
    "scene_set_words",
    "DepthReport",
    "evaluate_depth",
    "JunctionReport",
    "evaluate_junctions",
    "AXIS_MATCH_FRAC",
    "FLAP_IOU",
    "SceneOutcome",
    "match_axes",
    "score_scene",
    "PipelineReport",
    "evaluate_pipeline",
    "evaluate_methods",
    "hard_config",
    "side_by_side_markdown",
    "PairedDifference",
    "paired_difference",
    "paired_markdown",
    "expected_calibration_error",
]

TRAIN_SEEDS = range(0, 1_000_000)
"""Seeds for training and tuning."""
EVAL_SEEDS = range(1_000_000, 2_000_000)
"""Seeds for held-out evaluation; disjoint from :data:`TRAIN_SEEDS`."""


def scene_set_words(first_seed: int, n: int) -> str:
    """How a report names its scenes: ``"100 held-out scenes (seeds 1,000,000–1,000,099)"``, or,
    for a validation set drawn from training seeds, ``"… scenes of training seeds … (not held
    out)"``.

    Raises
    ------
    SeedRangeError
        The seeds ``first_seed … first_seed + n - 1`` do not all lie in one of the two ranges.
    """
    last = first_seed + max(n, 1) - 1
    span = f"{first_seed:,}–{last:,}"
    scenes = "scene" if n == 1 else "scenes"
    if first_seed in EVAL_SEEDS and last in EVAL_SEEDS:
        return f"{n} held-out {scenes} (seeds {span})"
    if first_seed in TRAIN_SEEDS and last in TRAIN_SEEDS:
        return f"{n} {scenes} of training seeds {span} (not held out)"
    raise SeedRangeError(f"seeds {span} must lie all in the training range {TRAIN_SEEDS.start:,}–{TRAIN_SEEDS.stop - 1:,} "
                         f"or all in the evaluation range {EVAL_SEEDS.start:,}–{EVAL_SEEDS.stop - 1:,}")


@dataclass(frozen=True, slots=True)
class DepthReport:
    """Garment-mask and table-plane quality of the depth stage over a set of scenes."""

    n_scenes: int
    errors: dict[str, int]
    iou: np.ndarray
    thickness_m: np.ndarray
    tilt_error_deg: np.ndarray
    scene_ms: np.ndarray
    depth_ms: np.ndarray
    first_seed: int = EVAL_SEEDS.start

    def markdown(self) -> str:
        """The report as a markdown table."""
        thin = self.thickness_m < 0.003
        rows = [
            ("scenes", scene_set_words(self.first_seed, self.n_scenes)),
            ("rejected (error raised)", ", ".join(f"{k}: {v}" for k, v in sorted(self.errors.items())) or "none"),
            ("garment mask IoU, median", f"{np.median(self.iou):.3f}"),
            ("garment mask IoU, mean", f"{np.mean(self.iou):.3f}"),
            ("IoU ≥ 0.8", f"{np.mean(self.iou >= 0.8):.1%}"),
            ("mean IoU, cloth < 3 mm", f"{np.mean(self.iou[thin]):.3f} ({thin.sum()} scenes)" if thin.any() else "–"),
            ("mean IoU, cloth ≥ 3 mm", f"{np.mean(self.iou[~thin]):.3f} ({(~thin).sum()} scenes)" if (~thin).any() else "–"),
            ("table tilt error, median / max (°)", f"{np.median(self.tilt_error_deg):.2f} / {np.max(self.tilt_error_deg):.2f}"),
            ("scene generation, median (ms)", f"{np.median(self.scene_ms):.0f}"),
            ("depth stage, median (ms)", f"{np.median(self.depth_ms):.0f}"),
        ]
        return "| measure | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)


def evaluate_depth(n: int = 100, *, n_folds: int = 1, first_seed: int = EVAL_SEEDS.start, config: SceneConfig | None = None) -> DepthReport:
    """Score :func:`foldsense.prepare_depth` on ``n`` scenes with seeds from ``first_seed``.

    A scene whose depth stage raises counts as IoU 0 (and is tallied by error type).
    """
    scene_set_words(first_seed, n)  # a range running off both seed ranges is refused before any work
    config = config or SceneConfig(n_folds=n_folds)
    iou, thick, tilt_err, scene_ms, depth_ms = [], [], [], [], []
    errors: dict[str, int] = {}
    for seed in range(first_seed, first_seed + n):
        t0 = time.perf_counter()
        scene = make_scene(seed, config)
        t1 = time.perf_counter()
        try:
            frame = prepare_depth(scene.depth, intrinsics=scene.intrinsics)
        except FoldsenseError as exc:
            errors[type(exc).__name__] = errors.get(type(exc).__name__, 0) + 1
            iou.append(0.0)
            tilt_err.append(np.nan)
        else:
            g, m = scene.garment_mask, frame.garment_mask
            iou.append(float((g & m).sum() / (g | m).sum()))
            tilt_err.append(abs(frame.table.tilt_deg(scene.intrinsics) - scene.tilt_deg))
        t2 = time.perf_counter()
        thick.append(scene.thickness_m)
        scene_ms.append(1e3 * (t1 - t0))
        depth_ms.append(1e3 * (t2 - t1))
    tilt = np.array(tilt_err)
    return DepthReport(n, errors, np.array(iou), np.array(thick), tilt[np.isfinite(tilt)], np.array(scene_ms), np.array(depth_ms),
                       first_seed)


@dataclass(frozen=True, slots=True)
class JunctionReport:
    """The paper's Table 1 on held-out scenes: per triad, read from its first edge."""

    n_scenes: int
    true: np.ndarray
    pred: np.ndarray
    outline: np.ndarray
    ms_per_frame: np.ndarray
    first_seed: int = EVAL_SEEDS.start

    def _rates(self, sel: np.ndarray) -> tuple[float, float, int]:
        from .dictionary import same_layer_positions

        if not sel.any():
            return float("nan"), float("nan"), 0
        exact = float(np.mean(self.pred[sel] == self.true[sel]))
        layer = float(np.mean((same_layer_positions(self.pred[sel]) == same_layer_positions(self.true[sel])).all(axis=1)))
        return exact, layer, int(sel.sum())

    def markdown(self) -> str:
        """Table 1 beside the paper's figures, then the confusion matrix of the classes."""
        from .dictionary import JUNCTION_CLASSES, decode_label

        junction = self.true != 0
        a = self._rates(junction)
        o = self._rates(junction & self.outline)
        c = self._rates(np.ones_like(junction))
        lines = [
            f"{scene_set_words(self.first_seed, self.n_scenes)}; edges + junctions + classification median "
            f"{np.median(self.ms_per_frame):.1f} ms per frame.",
            "",
            "| | all junctions | outline junctions | every candidate (incl. none) |",
            "|---|---|---|---|",
            f"| classification (ours) | {a[0]:.1%} | {o[0]:.1%} | {c[0]:.1%} |",
            "| classification (paper) | 71.5% | 84.6% | – |",
            f"| same-layer correspondence (ours) | {a[1]:.1%} | {o[1]:.1%} | {c[1]:.1%} |",
            "| same-layer correspondence (paper) | 91.5% | 97% | – |",
            f"| triads | {a[2]} | {o[2]} | {c[2]} |",
            "",
            "Confusion of classes (rows: truth, columns: prediction; rotations merged):",
            "",
            "| truth \\ predicted | " + " | ".join(JUNCTION_CLASSES) + " |",
            "|---|" + "---|" * len(JUNCTION_CLASSES),
        ]
        ct, cp = decode_label(self.true)[0], decode_label(self.pred)[0]
        for i, name in enumerate(JUNCTION_CLASSES):
            row = [int(np.sum((ct == i) & (cp == j))) for j in range(len(JUNCTION_CLASSES))]
            lines.append(f"| {name} | " + " | ".join(str(v) for v in row) + " |")
        return "\n".join(lines)


def evaluate_junctions(n: int = 100, *, first_seed: int = EVAL_SEEDS.start, dictionary=None) -> JunctionReport:
    """Classify the triads of ``n`` held-out scenes (folds alternate 1, 2) against their truth."""
    from .dictionary import JunctionDictionary, classify_junctions
    from .edges import detect_edges
    from .junctions import find_junctions
    from .truth import junction_classes, match_edges

    scene_set_words(first_seed, n)
    dictionary = dictionary or JunctionDictionary.default()
    true, pred, outline, ms = [], [], [], []
    for seed in range(first_seed, first_seed + n):
        scene = make_scene(seed, n_folds=1 + seed % 2)
        try:
            frame = prepare_depth(scene.depth, intrinsics=scene.intrinsics)
        except FoldsenseError:
            continue
        t0 = time.perf_counter()
        edges = detect_edges(frame)
        junctions = find_junctions(edges)
        beliefs = classify_junctions(junctions, dictionary)
        ms.append(1e3 * (time.perf_counter() - t0))
        _, targets = junction_classes(junctions, edges, match_edges(edges, scene))
        true.append(targets[:, 0] if len(targets) else np.zeros(0, np.int64))
        pred.append(beliefs.label)
        outline.append(junctions.triad_corner >= 0)
    cat = (lambda parts, dtype: np.concatenate(parts).astype(dtype) if parts else np.zeros(0, dtype))
    return JunctionReport(n, cat(true, np.int64), cat(pred, np.int64), cat(outline, bool), np.array(ms), first_seed)


# --- the whole pipeline: the paper's Tables 2–4 ----------------------------------------------------

AXIS_MATCH_FRAC = 0.07
"""A predicted axis matches a true one within this fraction of the garment's horizontal extent (Hausdorff)."""
FLAP_IOU = 0.8
"""A flap is correct when its IoU with the matched true flap reaches this."""


@dataclass(frozen=True, slots=True)
class SceneOutcome:
    """One held-out scene through :func:`foldsense.analyze`, scored."""

    seed: int
    n_true: int
    n_found: int
    axes_matched: int
    flaps_correct: int
    flap_iou: tuple
    exact_axis_set: bool
    candidate_truth: np.ndarray
    candidate_pred: np.ndarray
    timings_ms: dict
    error: str | None = None
    upper_probability: np.ndarray = field(default_factory=lambda: np.zeros(0))
    upper_truth: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))


def expected_calibration_error(probability: np.ndarray, truth: np.ndarray, bins: int = 10) -> float:
    """Expected calibration error: Σ_b (n_b / n) |mean(p in b) − frequency of truth in b| over
    ``bins`` equal-width bins of [0, 1] (the last bin holds p = 1); NaN with no samples."""
    p = np.asarray(probability, float).ravel()
    t = np.asarray(truth, bool).ravel()
    if p.size == 0:
        return float("nan")
    which = np.minimum((p * bins).astype(int), bins - 1)
    err = 0.0
    for b in range(bins):
        in_bin = which == b
        if in_bin.any():
            err += in_bin.mean() * abs(p[in_bin].mean() - t[in_bin].mean())
    return float(err)


def match_axes(axes, true_axes, tol_px: float) -> list[tuple[int, int]]:
    """Pair predicted axes with true ones, greedily in the predicted order (Hungarian-free): each
    takes the nearest true axis not yet taken, by symmetric Hausdorff distance, if it is within
    ``tol_px``. Returns (predicted index, true index) pairs."""
    from .axis import segment_hausdorff

    used: set[int] = set()
    pairs = []
    for k, axis in enumerate(axes):
        dist = [segment_hausdorff(axis, t) if i not in used else np.inf for i, t in enumerate(true_axes)]
        if not dist or min(dist) > tol_px:
            continue
        i = int(np.argmin(dist))
        used.add(i)
        pairs.append((k, i))
    return pairs


def score_scene(scene, analysis) -> SceneOutcome:
    """Match an :class:`~foldsense.analysis.Analysis` to a scene's truth (:func:`match_axes`)."""
    from .training import axis_truth, garment_extent_px

    tol = AXIS_MATCH_FRAC * garment_extent_px(scene.garment_mask)
    matched, correct, ious = 0, 0, []
    for k, i in match_axes(analysis.axes, scene.axes, tol):
        matched += 1
        pred, true = analysis.layers[k], scene.layers[i]
        iou = float((pred & true).sum() / max((pred | true).sum(), 1))
        ious.append(iou)
        correct += iou >= FLAP_IOU
    # the stages' own outputs are on the binned grid of a frame analyze binned (Analysis.bin_factor)
    f = int(getattr(analysis, "bin_factor", 1))
    cand = analysis.axis_set.candidates if analysis.axis_set is not None else None
    if cand is not None and len(cand):
        c_truth = axis_truth(unbinned_points(cand.segment, f), scene.axes, tol)
        c_pred = analysis.axis_set.probability > 0.5
    else:
        c_truth = c_pred = np.zeros(0, bool)
    exact = matched == scene.n_folds and len(analysis.axes) == scene.n_folds
    from .truth import match_edges
    from .types import Label

    edge_set = analysis.edge_set
    if f != 1:
        edge_set = replace(edge_set, segments=np.asarray(analysis.edges, float), max_dx=f * edge_set.max_dx)
    upper_truth = match_edges(edge_set, scene).label == int(Label.UPPER)
    upper_p = np.asarray(analysis.marginals, float)[:, int(Label.UPPER)]
    return SceneOutcome(int(scene.seed), scene.n_folds, len(analysis.axes), matched, correct, tuple(ious), exact,
                        c_truth, c_pred, dict(analysis.timings_ms), upper_probability=upper_p, upper_truth=upper_truth)


@dataclass(frozen=True, slots=True)
class PipelineReport:
    """The paper's Tables 2–4 for one method and fold configuration."""

    method: str
    n_folds: int
    unknown_folds: bool
    outcomes: tuple
    true_mask: bool = False
    first_seed: int = EVAL_SEEDS.start

    @property
    def scored(self) -> list:
        return [o for o in self.outcomes if o.error is None]

    def per_scene(self) -> dict:
        """Each scene-level row as a bool array over :attr:`outcomes`, in their order (a refused
        scene is a miss): ``axis_at_least_one``, ``axis_all``, ``axis_exact_set``,
        ``upper_at_least_one``, ``upper_all``. Two reports on the same scenes pair up row by row
        (:func:`paired_difference`)."""
        def hits(test) -> np.ndarray:
            return np.array([o.error is None and bool(test(o)) for o in self.outcomes], bool)

        return {
            "axis_at_least_one": hits(lambda o: o.axes_matched >= 1),
            "axis_all": hits(lambda o: o.axes_matched >= o.n_true),
            "axis_exact_set": hits(lambda o: o.exact_axis_set),
            "upper_at_least_one": hits(lambda o: o.flaps_correct >= 1),
            "upper_all": hits(lambda o: o.flaps_correct >= o.n_true),
        }

    def rates(self) -> dict:
        ok = self.scored
        n = max(len(self.outcomes), 1)  # a scene the pipeline refused counts as a miss
        truth = np.concatenate([o.candidate_truth for o in ok]) if ok else np.zeros(0, bool)
        pred = np.concatenate([o.candidate_pred for o in ok]) if ok else np.zeros(0, bool)
        tp = float((truth & pred).sum())
        precision = tp / max(pred.sum(), 1)
        recall = tp / max(truth.sum(), 1)
        total = [o.timings_ms.get("total", np.nan) for o in ok]
        return {
            "scenes": len(self.outcomes),
            "refused": len(self.outcomes) - len(ok),
            "svm_precision": precision,
            "svm_recall": recall,
            "svm_f1": 2 * precision * recall / max(precision + recall, 1e-12),
            **{row: float(hits.sum()) / n for row, hits in self.per_scene().items()},
            "upper_given_axis": (sum(o.flaps_correct for o in ok) / max(sum(o.axes_matched for o in ok), 1)),
            "ms_median": float(np.median(total)) if total else float("nan"),
            "upper_ece": expected_calibration_error(np.concatenate([o.upper_probability for o in ok] or [np.zeros(0)]),
                                                    np.concatenate([o.upper_truth for o in ok] or [np.zeros(0, bool)])),
            "upper_edges": int(sum(len(o.upper_truth) for o in ok)),
            "ms_stage_median": {k: float(np.median([o.timings_ms[k] for o in ok])) for k in (ok[0].timings_ms if ok else {})},
        }

    def markdown(self) -> str:
        """Tables 2–4 beside the paper's figures."""
        r = self.rates()
        k = self.n_folds
        stages = ", ".join(f"{name} {v:.1f}" for name, v in r["ms_stage_median"].items() if name != "total")
        lines = [
            f"Method `{self.method}`, {k} fold(s), fold count {'unknown' if self.unknown_folds else 'known'}"
            f"{', the true garment masks given (an ablation)' if self.true_mask else ''}; "
            f"{scene_set_words(self.first_seed, r['scenes'])}, {r['refused']} refused by the depth stage (counted as misses); "
            f"analyze median {r['ms_median']:.0f} ms per frame ({stages}).",
            "",
            "Table 2 — axis SVM per candidate:",
            "",
            "| | precision | recall | F1 |",
            "|---|---|---|---|",
            f"| {self.method} | {r['svm_precision']:.1%} | {r['svm_recall']:.1%} | {r['svm_f1']:.1%} |",
            "| paper | 86.2% | 92.6% | 89.3% |",
            "",
            "Table 3 — axis per configuration:",
            "",
        ]
        if k == 0:
            return "\n".join(lines[:1] + ["", "Unfolded garments (no axis is right):", "", "| | no axis found |", "|---|---|",
                                          f"| {self.method} | {r['axis_exact_set']:.1%} |"])
        if self.unknown_folds:
            lines += ["| | all axes right, nothing extra |", "|---|---|",
                      f"| {self.method} | {r['axis_exact_set']:.1%} |", "| paper (one fold, unknown count) | 80% |"]
        elif k == 1:
            lines += ["| | one fold |", "|---|---|", f"| {self.method} | {r['axis_at_least_one']:.1%} |",
                      "| paper | 91% |", "| peer method [17] | 87% |"]
        else:
            lines += [f"| | {k} folds, ≥ 1 found | {k} folds, all found |", "|---|---|---|",
                      f"| {self.method} | {r['axis_at_least_one']:.1%} | {r['axis_all']:.1%} |", "| paper | 97% | 87% |"]
        lines += ["", f"Table 4 — upper layer per configuration (flap IoU ≥ {FLAP_IOU}):", ""]
        if k == 1:
            lines += ["| | one fold | given a right axis |", "|---|---|---|",
                      f"| {self.method} | {r['upper_at_least_one']:.1%} | {r['upper_given_axis']:.1%} |",
                      "| paper | 83.0% | – |", "| peer method [17] | 89% | – |"]
        else:
            lines += [f"| | {k} folds, ≥ 1 right | {k} folds, all right | given a right axis |", "|---|---|---|---|",
                      f"| {self.method} | {r['upper_at_least_one']:.1%} | {r['upper_all']:.1%} | {r['upper_given_axis']:.1%} |",
                      "| paper | 90% | 80% | – |"]
        lines += ["", f"Calibration: expected calibration error of the edges' P(upper) marginal {r['upper_ece']:.3f} "
                      f"over {r['upper_edges']} edges (10 bins; one-hot for dfs)."]
        return "\n".join(lines)


def hard_config(n_folds: int = 1) -> SceneConfig:
    """The "hard" scenes: thin fabric (1.5–3 mm a layer), heavy wrinkles (3× the default), twice
    the default sensor's noise and artefacts, and 10 % of the pixels missing in blobs."""
    from dataclasses import replace

    from .synth import SensorModel

    sensor = replace(SensorModel().scaled(2.0), missing_fraction=0.10)
    return SceneConfig(n_folds=n_folds, thickness_range=(0.0015, 0.003), wrinkles=3.0, sensor=sensor)


def evaluate_pipeline(
    n: int = 100, *, n_folds: int = 1, method: str = "dfs", unknown_folds: bool = False,
    first_seed: int = EVAL_SEEDS.start, config: SceneConfig | None = None, progress: bool = False,
    true_mask: bool = False,
) -> PipelineReport:
    """Run :func:`foldsense.analyze` on ``n`` held-out scenes and score axes and flaps."""
    return evaluate_methods(n, methods=(method,), n_folds=n_folds, unknown_folds=unknown_folds, first_seed=first_seed,
                            config=config, progress=progress, true_mask=true_mask)[method]


def evaluate_methods(
    n: int = 100, *, methods: tuple = ("dfs",), n_folds: int = 1, unknown_folds: bool = False,
    first_seed: int = EVAL_SEEDS.start, config: SceneConfig | None = None, progress: bool = False,
    true_mask: bool = False,
) -> dict:
    """:func:`evaluate_pipeline` for several methods on the very same scenes: ``{method: PipelineReport}``.

    A method is "dfs", "graph" (the full model) or "graph:NAME" for a model spec in ``graphs/``.
    With ``true_mask`` every scene's true garment mask is passed to :func:`~foldsense.analyze`
    in place of the depth stage's segmentation: the ablation that tells how much of the error
    the segmentation causes.
    """
    from tqdm import tqdm

    from .analysis import analyze

    scene_set_words(first_seed, n)
    config = config or SceneConfig(n_folds=n_folds)
    outcomes: dict[str, list] = {m: [] for m in methods}
    for seed in tqdm(range(first_seed, first_seed + n), desc="scenes", unit="scene", disable=not progress):
        scene = make_scene(seed, config)
        for m in methods:
            name, _, spec = m.partition(":")
            try:
                result = analyze(scene.depth, n_folds=None if unknown_folds else scene.n_folds, method=name,
                                 intrinsics=scene.intrinsics, graph=spec or "full",
                                 garment_mask=scene.garment_mask if true_mask else None)
            except FoldsenseError as exc:
                outcomes[m].append(SceneOutcome(seed, scene.n_folds, 0, 0, 0, (), False, np.zeros(0, bool),
                                                np.zeros(0, bool), {}, type(exc).__name__))
                continue
            outcomes[m].append(score_scene(scene, result))
    return {m: PipelineReport(m, n_folds, unknown_folds, tuple(o), true_mask, first_seed) for m, o in outcomes.items()}


@dataclass(frozen=True, slots=True)
class PairedDifference:
    """One row of two methods on the same scenes: ``method`` − ``baseline``.

    Attributes
    ----------
    n : int
        Scenes.
    baseline_rate, method_rate : float
        The row's rate for each (fractions).
    difference, low, high : float
        ``method_rate − baseline_rate`` and its paired-bootstrap confidence interval.
    method_only, baseline_only : int
        Scenes right for one method and not the other (the discordant pairs).
    p_value : float
        Exact two-sided McNemar test: a binomial test of ``method_only`` of the discordant scenes
        at one half (1 with no discordant scene).
    """

    n: int
    baseline_rate: float
    method_rate: float
    difference: float
    low: float
    high: float
    method_only: int
    baseline_only: int
    p_value: float


def paired_difference(baseline: np.ndarray, method: np.ndarray, *, level: float = 0.95, n_boot: int = 20_000,
                      rng: np.random.Generator | int | None = 0) -> PairedDifference:
    """How much better ``method`` is than ``baseline`` on the same scenes, and how sure that is.

    Parameters
    ----------
    baseline, method : (n,) bool
        Per-scene hits of the two methods, scene for scene (:meth:`PipelineReport.per_scene`).
    level : float
        Coverage of the confidence interval.
    n_boot : int
        Bootstrap resamples of the scenes (drawn as multinomial counts of the three kinds of
        pair — method alone right, baseline alone right, tied — which is the paired bootstrap
        exactly).
    rng : Generator, int or None

    Returns
    -------
    PairedDifference

    Raises
    ------
    ValueError
        The two arrays differ in length or are empty.
    """
    from scipy.stats import binomtest

    a, b = np.asarray(baseline, bool).ravel(), np.asarray(method, bool).ravel()
    if a.shape != b.shape or a.size == 0:
        raise ValueError(f"paired_difference needs two equally long, non-empty per-scene arrays, got {a.size} and {b.size}")
    n = a.size
    method_only, baseline_only = int(np.count_nonzero(b & ~a)), int(np.count_nonzero(a & ~b))
    counts = np.random.default_rng(rng).multinomial(n, [method_only / n, baseline_only / n, 1 - (method_only + baseline_only) / n],
                                                    size=n_boot)
    boot = (counts[:, 0] - counts[:, 1]) / n
    low, high = np.quantile(boot, [(1 - level) / 2, (1 + level) / 2])
    discordant = method_only + baseline_only
    p = float(binomtest(method_only, discordant, 0.5).pvalue) if discordant else 1.0
    return PairedDifference(n, float(a.mean()), float(b.mean()), (method_only - baseline_only) / n, float(low), float(high),
                            method_only, baseline_only, p)


_PAIRED_ROWS = {"axis_at_least_one": "axis ≥ 1", "axis_all": "axes all", "axis_exact_set": "exact axis set",
                "upper_at_least_one": "upper ≥ 1", "upper_all": "upper all"}


def paired_markdown(reports: dict, *, level: float = 0.95) -> str:
    """Every other method against the first (the baseline), row by row on the same scenes: the
    difference with its paired-bootstrap interval, the scenes each alone got right, and the exact
    McNemar p (:func:`paired_difference`). Rows the configuration makes trivial (one fold's
    "all" rows repeat its "≥ 1" rows; unfolded garments have only the exact set) are left out."""
    names = list(reports)
    base = reports[names[0]]
    k, unknown = base.n_folds, base.unknown_folds
    rows = ["axis_exact_set"] if k == 0 else (["axis_at_least_one", "upper_at_least_one"] if k == 1 else list(_PAIRED_ROWS))
    if unknown and k > 0 and "axis_exact_set" not in rows:
        rows.insert(1, "axis_exact_set")
    lines = [f"Paired on the same scenes, against `{names[0]}` ({level:.0%} interval of the difference, paired bootstrap; "
             "exact McNemar test on the scenes only one method got right):", "",
             "| row | method | its rate | the baseline's | difference | right for the method alone / the baseline alone | p |",
             "|---|---|---|---|---|---|---|"]
    base_hits = base.per_scene()
    for name in names[1:]:
        hits = reports[name].per_scene()
        if [o.seed for o in reports[name].outcomes] != [o.seed for o in base.outcomes]:
            raise ValueError(f"{name!r} and {names[0]!r} were not run on the same scenes")
        for row in rows:
            d = paired_difference(base_hits[row], hits[row], level=level)
            lines.append(f"| {_PAIRED_ROWS[row]} | {name} | {d.method_rate:.1%} | {d.baseline_rate:.1%} | "
                         f"{d.difference:+.1%} [{d.low:+.1%}, {d.high:+.1%}] | {d.method_only} / {d.baseline_only} | {d.p_value:.2f} |")
    return "\n".join(lines)


def side_by_side_markdown(reports: dict) -> str:
    """One table, a row per method (and the paper's row), of the axis and upper-layer rates."""
    any_report = next(iter(reports.values()))
    k, unknown = any_report.n_folds, any_report.unknown_folds
    head = ("| method | axis ≥ 1 | axes all | exact axis set | upper ≥ 1 | upper all | upper given a right axis "
            "| ECE of P(upper) | median ms |")
    scenes = scene_set_words(any_report.first_seed, any_report.rates()["scenes"])
    lines = [f"{k} fold(s), fold count {'unknown' if unknown else 'known'}, {scenes}, the same for every method:",
             "", head, "|---|---|---|---|---|---|---|---|---|"]
    for name, report in reports.items():
        r = report.rates()
        lines.append(f"| {name} | {r['axis_at_least_one']:.1%} | {r['axis_all']:.1%} | {r['axis_exact_set']:.1%} | "
                     f"{r['upper_at_least_one']:.1%} | {r['upper_all']:.1%} | {r['upper_given_axis']:.1%} | "
                     f"{r['upper_ece']:.3f} | {r['ms_median']:.0f} |")
    paper = {1: "| paper | 91% | 91% | 80% (unknown count) | 83.0% | 83.0% | – | – | – |",
             2: "| paper | 97% | 87% | – | 90% | 80% | – | – | – |"}
    if k in paper:
        lines.append(paper[k])
    return "\n".join(lines)
