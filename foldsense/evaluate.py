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

__all__ = ["TRAIN_SEEDS", "EVAL_SEEDS", "DepthReport", "evaluate_depth"]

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
