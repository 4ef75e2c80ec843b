"""Frames rendered at twice the Kinect's resolution, analysed as they are and binned by 2.

    python benchmarks/resolution_sweep.py [--n 60] [--first-seed 2100000] [--method dfs]

The pipeline's pixel thresholds are the paper's, for 640×480. Here one-fold scenes are rendered
natively at 1280×960 (the camera's focal lengths doubled, so the garment covers four times the
pixels and the sensor's noise is drawn per pixel at that size) and analysed twice: as they are,
and after ``foldsense.bin_depth(depth, 2)`` with the camera it returns, the binned results mapped
back onto the full-size frame (a binned pixel (x, y) is ((x + 0.5)·2 − 0.5, (y + 0.5)·2 − 0.5);
masks by ``np.repeat``). Both are scored against the full-size truth: an axis within 0.07 of the
garment's extent, a flap at IoU ≥ 0.8. Seeds 2,100,000– lie outside the training and evaluation
ranges.
"""

from __future__ import annotations

import argparse

import numpy as np

import foldsense as fs
from foldsense.evaluate import AXIS_MATCH_FRAC, FLAP_IOU, match_axes
from foldsense.synth import SceneConfig, make_scene
from foldsense.training import garment_extent_px

DOUBLE = fs.Intrinsics(fx=1050.0, fy=1050.0, cx=639.5, cy=479.5, width=1280, height=960)


def _full_size(mask: np.ndarray, factor: int, shape: tuple[int, int]) -> np.ndarray:
    big = np.repeat(np.repeat(mask, factor, axis=0), factor, axis=1)
    out = np.zeros(shape, bool)
    out[: big.shape[0], : big.shape[1]] = big
    return out


def run(n: int, first_seed: int, method: str) -> None:
    rows = {"1280x960 as rendered": [0, 0, 0], "1280x960 binned by 2 (bin_depth)": [0, 0, 0]}
    for seed in range(first_seed, first_seed + n):
        scene = make_scene(seed, SceneConfig(n_folds=1, intrinsics=DOUBLE))
        tol = AXIS_MATCH_FRAC * garment_extent_px(scene.garment_mask)
        for name, factor in zip(rows, (1, 2), strict=True):
            depth, camera = (scene.depth, DOUBLE) if factor == 1 else fs.bin_depth(scene.depth, factor, intrinsics=DOUBLE)
            try:
                result = fs.analyze(depth, n_folds=1, method=method, intrinsics=camera)
            except fs.FoldsenseError:
                rows[name][2] += 1
                continue
            axes = [(np.asarray(a, float) + 0.5) * factor - 0.5 for a in result.axes]
            pairs = match_axes(axes, scene.axes, tol)
            rows[name][0] += len(pairs)
            for k, i in pairs:
                pred, true = _full_size(result.layers[k], factor, scene.garment_mask.shape), scene.layers[i]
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
