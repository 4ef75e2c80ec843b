"""Evaluation on held-out synthetic scenes. Beside the pipeline: it calls the stages and scores them.

Seeds: training and tuning draw from :data:`TRAIN_SEEDS`, evaluation from :data:`EVAL_SEEDS`;
the two ranges are disjoint, and nothing is ever tuned on an evaluation seed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .depth import prepare_depth
from .errors import FoldsenseError
from .synth import SceneConfig, make_scene

__all__ = ["TRAIN_SEEDS", "EVAL_SEEDS", "DepthReport", "evaluate_depth", "JunctionReport", "evaluate_junctions"]

TRAIN_SEEDS = range(0, 1_000_000)
"""Seeds for training and tuning."""
EVAL_SEEDS = range(1_000_000, 2_000_000)
"""Seeds for held-out evaluation; disjoint from :data:`TRAIN_SEEDS`."""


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

    def markdown(self) -> str:
        """The report as a markdown table."""
        thin = self.thickness_m < 0.003
        rows = [
            ("scenes", f"{self.n_scenes}"),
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
    return DepthReport(n, errors, np.array(iou), np.array(thick), tilt[np.isfinite(tilt)], np.array(scene_ms), np.array(depth_ms))


@dataclass(frozen=True, slots=True)
class JunctionReport:
    """The paper's Table 1 on held-out scenes: per triad, read from its first edge."""

    n_scenes: int
    true: np.ndarray
    pred: np.ndarray
    outline: np.ndarray
    ms_per_frame: np.ndarray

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
            f"Held-out scenes: {self.n_scenes}; edges + junctions + classification median {np.median(self.ms_per_frame):.1f} ms per frame.",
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
    return JunctionReport(n, cat(true, np.int64), cat(pred, np.int64), cat(outline, bool), np.array(ms))
