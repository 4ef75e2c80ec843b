"""Frames rendered at twice the Kinect's resolution, analysed unbinned and binned by 2.

    python benchmarks/resolution_sweep.py [--n 60] [--first-seed 2100000] [--method dfs]

The pipeline's pixel thresholds are the paper's, for 640×480. Here one-fold scenes are rendered
natively at 1280×960 (the camera's focal lengths doubled, so the garment covers four times the
pixels and the sensor's noise is drawn per pixel at that size) and analysed twice: with
``working_width_px=None`` (the stages on the frame as it is) and as ``foldsense.analyze`` does by
default (binned by 2 first, :func:`foldsense.bin_depth`, the results mapped back onto the
full-size grid). Both are scored against the full-size truth: an axis within 0.07 of the
garment's extent, a flap at IoU ≥ 0.8. Seeds 2,100,000– lie outside the training and evaluation
ranges.
"""

from __future__ import annotations

import argparse

import foldsense as fs
from foldsense.evaluate import AXIS_MATCH_FRAC, FLAP_IOU, match_axes
from foldsense.synth import SceneConfig, make_scene
from foldsense.training import garment_extent_px

DOUBLE = fs.Intrinsics(fx=1050.0, fy=1050.0, cx=639.5, cy=479.5, width=1280, height=960)


def run(n: int, first_seed: int, method: str) -> None:
    rows = {"1280x960, unbinned (working_width_px=None)": [0, 0, 0], "1280x960, analyze's default (binned by 2)": [0, 0, 0]}
    for seed in range(first_seed, first_seed + n):
        scene = make_scene(seed, SceneConfig(n_folds=1, intrinsics=DOUBLE))
        tol = AXIS_MATCH_FRAC * garment_extent_px(scene.garment_mask)
        for name, width in zip(rows, (None, 640), strict=True):
            try:
                result = fs.analyze(scene.depth, n_folds=1, method=method, intrinsics=DOUBLE, working_width_px=width)
            except fs.FoldsenseError:
                rows[name][2] += 1
                continue
            pairs = match_axes(result.axes, scene.axes, tol)
            rows[name][0] += len(pairs)
            for k, i in pairs:
                pred, true = result.layers[k], scene.layers[i]
                rows[name][1] += int((pred & true).sum() >= FLAP_IOU * max((pred | true).sum(), 1))
    print(f"{n} one-fold scenes from seed {first_seed}, method {method}")
    print("| frame | axes right | flaps right | refused |\n|---|---|---|---|")
    for name, (axes, flaps, refused) in rows.items():
        print(f"| {name} | {axes} | {flaps} | {refused} |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=60)
    parser.add_argument("--first-seed", type=int, default=2_100_000)
    parser.add_argument("--method", default="dfs")
    args = parser.parse_args()
    run(args.n, args.first_seed, args.method)


if __name__ == "__main__":
    main()
