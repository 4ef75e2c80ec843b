"""``foldsense demo``: one default synthetic scene through :func:`foldsense.analyze`, as a picture.

Beside the pipeline: it generates a scene, runs the stages, and draws ground truth and results.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from . import plot
from .analysis import analyze
from .synth import make_scene

__all__ = ["DemoReport", "run_demo"]


@dataclass(frozen=True, slots=True)
class DemoReport:
    """What the demo did: the picture it wrote and a short text summary."""

    image_path: Path
    summary: str


def run_demo(out: str | Path = "foldsense_demo.png", *, seed: int = 0, n_folds: int = 1) -> DemoReport:
    """Generate the default scene for ``seed``, run the pipeline, write a PNG and summarise.

    Parameters
    ----------
    out : str or Path
        Where to write the PNG (parent folders are created).
    seed : int
        Scene seed.
    n_folds : int
        0, 1 or 2.

    Returns
    -------
    DemoReport
    """
    t0 = time.perf_counter()
    scene = make_scene(seed, n_folds=n_folds)
    t1 = time.perf_counter()
    result = analyze(scene.depth, n_folds=n_folds, intrinsics=scene.intrinsics)
    frame, edges, junctions = result.frame, result.edge_set, result.junctions

    base = plot.height_colours(frame.height, max(0.01, 3.5 * scene.thickness_m))
    truth = plot.draw_truth(base, scene)
    contours, _ = cv2.findContours(frame.garment_mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(truth, contours, -1, (255, 255, 255), 1, cv2.LINE_AA)
    image = plot.side_by_side(
        plot.depth_colours(scene.depth),
        truth,
        plot.draw_edges(base, edges, junctions),
        plot.draw_analysis(base, result),
        captions=(
            "depth from the sensor",
            "truth (axis red, flap green), garment mask",
            "detected edges (white: outline) and triads",
            f"found: axis red, flap green ({result.method})",
        ),
    )
    path = plot.write_png(out, image)

    g, m = scene.garment_mask, frame.garment_mask
    iou = float((g & m).sum() / max((g | m).sum(), 1))
    found = []
    for axis, layer in zip(result.axes, result.layers, strict=True):
        flap = max((float((layer & t).sum() / max((layer | t).sum(), 1)) for t in scene.layers), default=0.0)
        found.append(f"({axis[0][0]:.0f}, {axis[0][1]:.0f}) -> ({axis[1][0]:.0f}, {axis[1][1]:.0f}) px, flap IoU {flap:.2f}")
    stages = ", ".join(f"{k} {v:.0f}" for k, v in result.timings_ms.items())
    lines = [
        f"scene      {scene!r}",
        f"truth      {scene.n_folds} fold axis(es), flap fractions {np.round(scene.flap_fractions, 2).tolist()}, "
        f"{len(scene.segments)} outline segments, {len(scene.noise_sources)} noise sources",
        f"depth      table tilt {frame.table.tilt_deg(scene.intrinsics):.1f}° (true {scene.tilt_deg:.1f}°), "
        f"table noise {frame.noise_sigma * 1e3:.2f} mm, garment mask IoU {iou:.3f}, max_dx {frame.max_dx:.0f} px",
        f"detected   {len(edges)} oriented edges ({int(edges.outline.sum())} on the outline), "
        f"{len(junctions.triads)} triads, {len(junctions.corners)} outline corners",
        f"found      {len(result.axes)} axis(es): " + ("; ".join(found) or "none"),
        f"timings    scene {1e3 * (t1 - t0):.0f} ms; analyze (ms): {stages}",
        f"picture    {path}",
    ]
    return DemoReport(image_path=path, summary="\n".join(lines))
