"""Frames rendered at twice the Kinect's resolution, analysed unbinned and binned by 2.

    python benchmarks/resolution_sweep.py [--n 60] [--first-seed 2100000] [--method dfs]

The pipeline's pixel thresholds are the paper's, for 640×480. Here one-fold scenes are rendered
natively at 1280×960 (the camera's focal lengths doubled, so the garment covers four times the
pixels and the sensor's noise is drawn per pixel at that size) and analysed twice: with
``working_width_px=None`` (the stages on the frame as it is) and as ``foldsense.analyze`` does by
default (binned by 2 first, :func:`foldsense.bin_depth`, the results mapped back onto the
full-size grid). Both are scored against the full-size truth (``evaluate.score_scene``). Seeds
2,100,000– lie outside the training and evaluation ranges.
"""

from __future__ import annotations

import foldsense as fs
from _sweep import sweep_main

DOUBLE = fs.Intrinsics(fx=1050.0, fy=1050.0, cx=639.5, cy=479.5, width=1280, height=960)

VARIANTS = {
    "1280x960, unbinned (working_width_px=None)": ({"intrinsics": DOUBLE}, {"working_width_px": None}),
    "1280x960, analyze's default (binned by 2)": ({"intrinsics": DOUBLE}, {}),
}

if __name__ == "__main__":
    sweep_main(VARIANTS, what="frame", n=60, first_seed=2_100_000, method="dfs")
