"""Exploratory: collect junction samples from training seeds and fit the paper's forest.

    python benchmarks/probe_junction_forest.py [--scenes 120] [--cap 600]

Scenes use training seeds 0 … scenes-1; the first 75 % train, the rest test (by scene). Prints the
per-ordering accuracy and layer correspondence, and the recall per class. Not the deliverable of
issue 3 (that is ``foldsense train`` / ``foldsense evaluate junctions``): a probe of where the
features and the ground truth stand.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier

from foldsense.dictionary import JUNCTION_CLASSES, decode_label, same_layer_positions
from foldsense.synth import make_scene
from foldsense.truth import label_scene


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scenes", type=int, default=120)
    parser.add_argument("--cap", type=int, default=600, help="training samples per target label at most")
    args = parser.parse_args()
    xs, ys, seeds = [], [], []
    t0 = time.perf_counter()
    for seed in range(args.scenes):
        labelled = label_scene(make_scene(seed, n_folds=1 + seed % 2))
        if labelled is None:
            continue
        xs.append(labelled.junctions.features.reshape(-1, 10))
        ys.append(labelled.targets.reshape(-1))
        seeds.append(np.full(labelled.targets.size, seed))
    x, y, s = np.nan_to_num(np.concatenate(xs)), np.concatenate(ys), np.concatenate(seeds)
    print(f"{len(y)} orderings from {args.scenes} scenes in {time.perf_counter() - t0:.0f} s")
    train = s < int(0.75 * args.scenes)
    rng = np.random.default_rng(0)
    idx = np.concatenate([rng.choice(np.flatnonzero(train & (y == k)), min(args.cap, int((train & (y == k)).sum())), replace=False)
                          for k in np.unique(y[train])])
    forest = RandomForestClassifier(n_estimators=160, max_depth=20, random_state=0, n_jobs=2).fit(x[idx], y[idx])
    pred, true = forest.predict(x[~train]), y[~train]
    layer = (same_layer_positions(pred) == same_layer_positions(true)).all(axis=1)
    print(f"accuracy {np.mean(pred == true):.3f}, layer correspondence {layer.mean():.3f} ({len(true)} test orderings)")
    cp, _ = decode_label(pred)
    ct, _ = decode_label(true)
    for c, name in enumerate(JUNCTION_CLASSES):
        m = ct == c
        if m.any():
            print(f"  {name:8s} n={m.sum():5d} class recall {np.mean(cp[m] == c):.2f}")


if __name__ == "__main__":
    main()
