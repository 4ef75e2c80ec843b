"""Exploratory: collect junction samples from training seeds and fit the paper's forest.

    python benchmarks/probe_junction_forest.py [--scenes 160] [--cap 600] [--extended]

Scenes use training seeds 0 … scenes-1; the first 75 % train, the rest test (split by scene).
Training draws at most ``cap`` orderings per target. Prints, on the test scenes, the per-ordering
accuracy (exact target: class and rotation), the class accuracy and the layer correspondence, over
the dictionary's junctions (the paper's Table 1 measures those) and over every candidate including
"none". ``--extended`` adds features beyond the paper's ten: distances over ``max_dx``, depth
differences over the largest step, the three edges' outline flags, steps and relative lengths, and
whether the triad sits on an outline corner. Not the deliverable of issue 3 (``foldsense train`` /
``foldsense evaluate junctions``): a probe of where the features and the ground truth stand.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier

from foldsense.dictionary import JUNCTION_CLASSES, decode_label, same_layer_positions
from foldsense.synth import make_scene
from foldsense.truth import LabelledScene, label_scene


def _features(labelled: LabelledScene, extended: bool) -> np.ndarray:
    j, e = labelled.junctions, labelled.edges
    f = j.features
    if not extended:
        return f.reshape(-1, f.shape[-1])
    o = j.orderings()
    ext = np.concatenate(
        [
            f[..., :3] / e.max_dx,
            f[..., 3:6],
            f[..., 6:] / np.maximum(np.abs(e.step[o]).max(axis=-1, keepdims=True), 1e-4),
            e.outline[o].astype(float),
            e.step[o] * 1000.0,
            e.length[o] / e.max_dx,
            np.repeat((j.triad_corner >= 0)[:, None, None], 3, axis=1).astype(float),
        ],
        axis=-1,
    )
    return ext.reshape(-1, ext.shape[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scenes", type=int, default=160)
    parser.add_argument("--cap", type=int, default=600, help="training orderings per target at most")
    parser.add_argument("--extended", action=argparse.BooleanOptionalAction, default=False)
    args = parser.parse_args()
    xs, ys, seeds = [], [], []
    t0 = time.perf_counter()
    for seed in range(args.scenes):
        labelled = label_scene(make_scene(seed, n_folds=1 + seed % 2))
        if labelled is None:
            continue
        xs.append(_features(labelled, args.extended))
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
