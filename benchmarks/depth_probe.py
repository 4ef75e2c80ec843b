"""Where the depth stage loses a garment: refused frames, and garments whose height the table's
band and warp removal took.

    python benchmarks/depth_probe.py [--n 200] [--first-seed 479000] [--folds cycle] [--margin 8]

Training seeds only (never the evaluation seeds). ``--folds cycle`` draws 0, 1, 2 folds by the
seed (seed % 3, as the axis SVM's and edge classifier's training sets do); a number draws that many.
``--margin`` is the generator's smallest gap between the garment and the image border or dead band
(pixels). Prints each refused frame (its error) and each frame where the garment stands less than
three quarters as high above the table after the stage as above the fitted plane alone (the
medians over the true garment and the table more than 7 px from it), with the mask's IoU; last, how
many masks reach IoU 0.8 with the truth and in how many frames the second reading (lower first-mask
thresholds, ``DepthParams.retry_*``) and the third (the mask grown on the flattened map,
``DepthParams.grow_*``) were kept.
"""

from __future__ import annotations

import argparse
from collections import Counter

import cv2
import numpy as np

import foldsense as fs
from foldsense.depth import DEPTH_SCALE_MM, as_depth_metres, fit_table_plane
from foldsense.evaluate import EVAL_SEEDS
from foldsense.synth import make_scene


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--first-seed", type=int, default=479_000)
    parser.add_argument("--folds", default="cycle", help='"cycle" (seed % 3) or 0, 1, 2')
    parser.add_argument("--margin", type=float, default=8.0, help="pixels between garment and border (default 8)")
    args = parser.parse_args()
    if args.first_seed + args.n > EVAL_SEEDS.start and args.first_seed < EVAL_SEEDS.stop:
        parser.error("use training seeds: the evaluation seeds are never probed")
    outcome: Counter = Counter()
    lost, ratios, second, grown, good = 0, [], 0, 0, 0
    for seed in range(args.first_seed, args.first_seed + args.n):
        folds = seed % 3 if args.folds == "cycle" else int(args.folds)
        scene = make_scene(seed, n_folds=folds, margin_px=args.margin)
        truth = scene.garment_mask
        metres = as_depth_metres(scene.depth, depth_scale=DEPTH_SCALE_MM)
        table = np.isfinite(metres) & ~cv2.dilate(truth.astype(np.uint8), np.ones((15, 15), np.uint8)).astype(bool)
        plane_height = fit_table_plane(metres).height(metres, scene.intrinsics)
        step_plane = np.nanmedian(plane_height[truth]) - np.nanmedian(plane_height[table])
        try:
            frame = fs.prepare_depth(scene.depth, intrinsics=scene.intrinsics)
        except fs.FoldsenseError as exc:
            outcome[type(exc).__name__] += 1
            print(f"{scene}: refused, {type(exc).__name__}: {exc}")
            continue
        outcome["analysed"] += 1
        second += frame.second_reading
        grown += frame.grown_reading
        step = np.nanmedian(frame.height[truth]) - np.nanmedian(frame.height[table])
        ratios.append(step / step_plane)
        mask = frame.garment_mask
        iou = (mask & truth).sum() / max((mask | truth).sum(), 1)
        good += iou >= 0.8
        if step < 0.75 * step_plane:
            lost += 1
            print(f"{scene}: {truth.mean():.0%} of the image, {1e3 * step_plane:.2f} mm above the plane, "
                  f"{1e3 * step:.2f} mm after the stage, mask IoU {iou:.2f}")
    print(f"seeds {args.first_seed}-{args.first_seed + args.n - 1}, folds {args.folds}, margin {args.margin:g} px: "
          + ", ".join(f"{k} {v}" for k, v in outcome.most_common())
          + f"; height kept below 3/4 in {lost}; median kept {np.median(ratios):.3f}; mask IoU >= 0.8 in {good}; "
          f"the second reading kept in {second}, the third in {grown}")


if __name__ == "__main__":
    main()
