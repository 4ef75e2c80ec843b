"""How many one-fold flaps any depth-only reader could get right: the f / 1 - f ambiguity.

    python benchmarks/flap_ceiling.py [--n 150] [--first-seed 400000]

A single straight fold leaves every visible pixel on one side of the axis: the flap F on top and
the lower layer's visible part G - F, with D the double layer where the flap covers the lower
layer. The complementary reading — the lower layer turned over instead, its flap F' = (G - F) | D
— gives the very same heights (two layers on D, one elsewhere; the garment it implies unfolded is
the mirror image of the true one about the axis), so without a drape over the hidden edge no depth
image tells the two apart. For one-fold scenes from training seeds (never the evaluation seeds)
this prints in how many the two readings are alike anyway (IoU(F, F') >= 0.8), in how many the
true flap is the smaller reading, and so the ceiling of a reader with perfect axes and perfect
shapes that always takes the smaller reading (itself a prior, the generator's: it draws the flap's
share of the garment from ``SceneConfig.flap_fraction``). D is read from the noise-free heights
(above 1.5 cloth thicknesses), so it misses the rounded rims: a slight underestimate of the
alike count.
"""

from __future__ import annotations

import argparse

import numpy as np

from foldsense.evaluate import FLAP_IOU, TRAIN_SEEDS
from foldsense.synth import SceneConfig, make_scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=150)
    parser.add_argument("--first-seed", type=int, default=400_000)
    args = parser.parse_args()
    if args.first_seed not in TRAIN_SEEDS or args.first_seed + args.n - 1 not in TRAIN_SEEDS:
        raise SystemExit(f"seeds must lie in the training range {TRAIN_SEEDS}")
    alike = smaller = ceiling = above_half = 0
    for seed in range(args.first_seed, args.first_seed + args.n):
        scene = make_scene(seed, SceneConfig(n_folds=1))
        height = scene.table.height(scene.depth_true.astype(np.float64), scene.intrinsics)
        garment, flap = scene.garment_mask, scene.layers[0]
        double = garment & flap & (height > 1.5 * scene.thickness_m)
        other = (garment & ~flap) | double
        iou = (flap & other).sum() / max((flap | other).sum(), 1)
        is_alike, is_smaller = bool(iou >= FLAP_IOU), bool(flap.sum() <= other.sum())
        alike += is_alike
        smaller += is_smaller
        ceiling += is_alike or is_smaller
        above_half += bool(scene.flap_fractions[0] > 0.5)
    n = args.n
    print(f"{n} one-fold scenes, seeds {args.first_seed}-{args.first_seed + n - 1}")
    print(f"  the two readings alike (IoU >= {FLAP_IOU}): {alike}")
    print(f"  the true flap the smaller reading:        {smaller}")
    print(f"  ceiling, the smaller reading always:      {ceiling} ({100 * ceiling / n:.1f} %)")
    print(f"  flaps turning over more than half:        {above_half}")


if __name__ == "__main__":
    main()
