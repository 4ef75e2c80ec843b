"""Pictures of depth images, scenes and results (OpenCV drawing, BGR uint8 images).

Beside the pipeline, not inside it: nothing here is needed to analyse a frame.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .raster import unbinned
from .types import Label

__all__ = [
    "depth_colours",
    "height_colours",
    "draw_truth",
    "draw_edges",
    "draw_analysis",
    "analysis_overlay",
    "scene_height",
    "scene_preview",
    "side_by_side",
    "write_png",
]

_LABEL_BGR = {Label.AXIS: (0, 0, 255), Label.UPPER: (0, 220, 0), Label.LOWER: (255, 160, 0), Label.NOISE: (160, 160, 160)}


def depth_colours(depth: np.ndarray) -> np.ndarray:
    """Depth (metres, NaN = missing) as a colour map stretched over its 1–99 % range; missing black."""
    valid = np.isfinite(depth)
    out = np.zeros((*depth.shape, 3), np.uint8)
    if not valid.any():
        return out
    lo, hi = np.percentile(depth[valid], [1, 99])
    scaled = np.clip((np.nan_to_num(depth, nan=lo) - lo) / max(hi - lo, 1e-6), 0, 1)
    out = cv2.applyColorMap((255 - scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    out[~valid] = 0
    return out


def height_colours(height: np.ndarray, max_height_m: float = 0.02) -> np.ndarray:
    """Height above the table (metres) from -2 mm to ``max_height_m`` as a colour map; missing black."""
    valid = np.isfinite(height)
    scaled = np.clip((np.nan_to_num(height) + 0.002) / (max_height_m + 0.002), 0, 1)
    out = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    out[~valid] = 0
    return out


def _pt(p) -> tuple[int, int]:
    return int(round(float(p[0]) * 4)), int(round(float(p[1]) * 4))


def draw_truth(image: np.ndarray, scene, *, noise: bool = True) -> np.ndarray:
    """Draw a scene's ground truth: flap outlines (green), lower outline (orange), axes (red)."""
    out = image.copy()
    if noise:
        for src in scene.noise_sources:
            pts = np.round(src.points * 4).astype(np.int32)
            if len(pts) == 1:
                cv2.circle(out, _pt(src.points[0]), 4 * 4, (200, 200, 200), 1, cv2.LINE_AA, shift=2)
            else:
                cv2.polylines(out, [pts], False, (200, 200, 200), 1, cv2.LINE_AA, shift=2)
    for seg, lab in zip(scene.segments, scene.segment_labels):
        cv2.line(out, _pt(seg[0]), _pt(seg[1]), _LABEL_BGR[Label(int(lab))], 1, cv2.LINE_AA, shift=2)
    for axis in scene.axes:
        cv2.line(out, _pt(axis[0]), _pt(axis[1]), _LABEL_BGR[Label.AXIS], 2, cv2.LINE_AA, shift=2)
    return out


def draw_edges(image: np.ndarray, edges, junctions=None) -> np.ndarray:
    """Draw oriented edges as arrows p → q (white: outline, magenta: interior) and triads (yellow)."""
    out = image.copy()
    for (p, q), on_outline in zip(edges.segments, edges.outline):
        colour = (255, 255, 255) if on_outline else (255, 0, 255)
        cv2.arrowedLine(out, _pt(p), _pt(q), colour, 1, cv2.LINE_AA, shift=2, tipLength=0.15)
    if junctions is not None:
        for c in junctions.centre:
            cv2.circle(out, _pt(c), 4 * 4, (0, 255, 255), 1, cv2.LINE_AA, shift=2)
    return out


def draw_analysis(image: np.ndarray, analysis) -> np.ndarray:
    """Draw an :class:`~foldsense.analysis.Analysis`: flaps tinted green, edges by label, axes red."""
    out = image.copy()
    if analysis.upper_mask.any():
        tint = out.copy()
        tint[analysis.upper_mask] = (0, 200, 0)
        out = cv2.addWeighted(out, 0.6, tint, 0.4, 0)
    for (p, q), name in zip(analysis.edges, analysis.labels, strict=True):
        cv2.line(out, _pt(p), _pt(q), _LABEL_BGR[Label[name.upper()]], 1, cv2.LINE_AA, shift=2)
    for a, b in analysis.axes:
        cv2.line(out, _pt(a), _pt(b), _LABEL_BGR[Label.AXIS], 3, cv2.LINE_AA, shift=2)
    return out


def analysis_overlay(analysis) -> np.ndarray:
    """Two panels for ``foldsense analyze``: the height map, and the result drawn on it."""
    frame = analysis.frame
    garment = frame.height[frame.garment_mask]
    top = float(np.nanpercentile(garment, 98)) if garment.size else 0.01
    base = height_colours(frame.height, max(0.005, 1.2 * top))
    if analysis.bin_factor > 1:  # the stages ran on a binned frame: the picture on the input's grid
        base = unbinned(base, analysis.bin_factor, analysis.garment_mask.shape)
    caption = f"{len(analysis.axes)} axis(es), method {analysis.method}, {analysis.timings_ms.get('total', 0):.0f} ms"
    return side_by_side(base, draw_analysis(base, analysis),
                        captions=("height above the table", caption))


def _caption(image: np.ndarray, text: str) -> np.ndarray:
    out = image.copy()
    cv2.putText(out, text, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(out, text, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def side_by_side(*images: np.ndarray, captions: tuple[str, ...] = ()) -> np.ndarray:
    """Images of one height, left to right, each with an optional caption."""
    panels = [_caption(im, c) if c else im for im, c in zip(images, list(captions) + [""] * len(images))]
    return np.hstack(panels)


def scene_height(scene) -> np.ndarray:
    """A scene's measured height above its true table plane (metres)."""
    return scene.table.height(scene.depth, scene.intrinsics)


def scene_preview(scene) -> np.ndarray:
    """Two panels: the sensor's depth, and height above the table with the ground truth drawn."""
    left = depth_colours(scene.depth)
    right = draw_truth(height_colours(scene_height(scene), max(0.01, 3.5 * scene.thickness_m)), scene)
    title = f"{scene.garment_type}, {scene.n_folds} fold(s), {scene.thickness_m * 1e3:.1f} mm, tilt {scene.tilt_deg:.1f} deg"
    return side_by_side(left, right, captions=("depth (sensor)", title))


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """Write a BGR image as PNG, creating parent folders; raises OSError if it cannot."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), image):
        raise OSError(f"could not write {path}")
    return path

