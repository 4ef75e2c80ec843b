"""Exploratory: collect junction samples from training seeds and fit the paper's forest.

    python benchmarks/probe_junction_forest.py [--scenes 160] [--cap 600] [--paper-only]

Scenes use training seeds 0 … scenes-1; the first 75 % train, the rest test (split by scene).
Training draws at most ``cap`` orderings per target. Prints, on the test scenes, the per-ordering
accuracy (exact target: class and rotation), the class accuracy and the layer correspondence, over
the dictionary's junctions (the paper's Table 1 measures those) and over every candidate including
"none". ``--paper-only`` restricts the forest to the paper's ten features (the default uses all
of :data:`foldsense.junctions.FEATURE_NAMES`). Not the deliverable of issue 3 (``foldsense train`` /
``foldsense evaluate junctions``): a probe of where the features and the ground truth stand.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier

from foldsense.dictionary import JUNCTION_CLASSES, decode_label, same_layer_positions
from foldsense.junctions import PAPER_FEATURE_NAMES
from foldsense.synth import make_scene
from foldsense.truth import LabelledScene, label_scene


def _features(labelled: LabelledScene, paper_only: bool) -> np.ndarray:
    f = labelled.junctions.features
    f = f[..., : len(PAPER_FEATURE_NAMES)] if paper_only else f
    return f.reshape(-1, f.shape[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scenes", type=int, default=160)
    parser.add_argument("--cap", type=int, default=600, help="training orderings per target at most")
    parser.add_argument("--paper-only", action="store_true", help="the paper's ten features only")
    args = parser.parse_args()
    xs, ys, seeds = [], [], []
    t0 = time.perf_counter()
    for seed in range(args.scenes):
        labelled = label_scene(make_scene(seed, n_folds=1 + seed % 2))
        if labelled is None:
            continue
        xs.append(_features(labelled, args.paper_only))
        ys.append(labelled.targets.reshape(-1))
        seeds.append(np.full(labelled.targets.size, seed))
    x, y, s = np.nan_to_num(np.concatenate(xs)), np.concatenate(ys), np.concatenate(seeds)
    print(f"{len(y)} orderings from {args.scenes} scenes in {time.perf_counter() - t0:.0f} s")
    train = s < int(0.75 * args.scenes)
    rng = np.random.default_rng(0)
    idx = np.concatenate([rng.choice(np.flatnonzero(train & (y == k)), min(args.cap, int((train & (y == k)).sum())), replace=False)
                          for k in np.unique(y[train])])
    forest = RandomForestClassifier(n_estimators=160, max_depth=20, random_state=0, n_jobs=2).fit(x[idx], y[idx])
    for name, sel in (("dictionary junctions", ~train & (y != 0)), ("all candidates", ~train)):
        pred, true = forest.predict(x[sel]), y[sel]
        cp, ct = decode_label(pred)[0], decode_label(true)[0]
        layer = (same_layer_positions(pred) == same_layer_positions(true)).all(axis=1)
        print(f"{name}: exact {np.mean(pred == true):.3f}, class {np.mean(cp == ct):.3f}, "
              f"layer correspondence {layer.mean():.3f} ({sel.sum()} test orderings)")
    pred, true = forest.predict(x[~train]), y[~train]
    cp, ct = decode_label(pred)[0], decode_label(true)[0]
    for c, name in enumerate(JUNCTION_CLASSES):
        m = ct == c
        if m.any():
            print(f"  {name:8s} n={m.sum():5d} class recall {np.mean(cp[m] == c):.2f}")


if __name__ == "__main__":
    main()
