"""``foldsense demo``: one default synthetic scene through the pipeline as it stands, as a picture.

Beside the pipeline: it generates a scene, runs the stages, and draws ground truth and results.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from . import plot
from .depth import prepare_depth
from .edges import detect_edges
from .junctions import find_junctions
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
    frame = prepare_depth(scene.depth, intrinsics=scene.intrinsics)
    t2 = time.perf_counter()
    edges = detect_edges(frame)
    junctions = find_junctions(edges)
    t3 = time.perf_counter()

    truth = plot.draw_truth(plot.height_colours(frame.height, max(0.01, 3.5 * scene.thickness_m)), scene)
    found = truth.copy()
    contours, _ = cv2.findContours(frame.garment_mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(found, contours, -1, (255, 255, 255), 1, cv2.LINE_AA)
    detected = plot.draw_edges(plot.height_colours(frame.height, max(0.01, 3.5 * scene.thickness_m)), edges, junctions)
    image = plot.side_by_side(
        plot.depth_colours(scene.depth),
        found,
        detected,
        captions=(
            "depth from the sensor",
            "height: truth (colour lines), garment mask (white)",
            "detected edges (white: outline) and triads",
        ),
    )
    path = plot.write_png(out, image)

    g, m = scene.garment_mask, frame.garment_mask
    iou = float((g & m).sum() / max((g | m).sum(), 1))
    lines = [
        f"scene      {scene!r}",
        f"truth      {scene.n_folds} fold axis(es), flap fractions {np.round(scene.flap_fractions, 2).tolist()}, "
        f"{len(scene.segments)} outline segments, {len(scene.noise_sources)} noise sources",
        f"depth      table tilt {frame.table.tilt_deg(scene.intrinsics):.1f}° (true {scene.tilt_deg:.1f}°), "
        f"table noise {frame.noise_sigma * 1e3:.2f} mm, garment mask IoU {iou:.3f}, max_dx {frame.max_dx:.0f} px",
        f"detected   {len(edges)} oriented edges ({int(edges.outline.sum())} on the outline), "
        f"{len(junctions.triads)} triads, {len(junctions.corners)} outline corners",
        f"timings    scene {1e3 * (t1 - t0):.0f} ms, depth stage {1e3 * (t2 - t1):.0f} ms, "
        f"edges + junctions {1e3 * (t3 - t2):.0f} ms",
        f"picture    {path}",
    ]
    return DemoReport(image_path=path, summary="\n".join(lines))
