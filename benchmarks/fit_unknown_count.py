"""Score the graph's unknown-count choice over its evidence temperature and count prior, offline.

    python benchmarks/fit_unknown_count.py [--n 100] [--first-seeds 486000 487000 488000] [--spec full]

With ``n_folds=None`` the graph picks the hypothesis (a set of 0, 1 or 2 axis candidates) that
maximises ``β · log Z_h + log prior(h)``, the prior holding the SVM's probabilities and the spec's
``count_prior``. Every solved hypothesis's log Z and log prior are in the result
(:class:`~foldsense.graph.GraphResult`), so one ``analyze`` per scene scores any β and count
prior (over the hypotheses the spec's ``prior_gap`` let through: offsets of more than that gap
would want others solved too): for unfolded, one-fold and two-fold training scenes (seeds from ``--first-seeds``, never
the evaluation seeds) this prints how many get the exact axis set (as many axes as folds, each
within the evaluation's tolerance of a true one) over a grid of β and of log offsets added to the
prior of one and of two axes. The axes are lengthened as :func:`foldsense.analyze` reports them.
"""

from __future__ import annotations

import argparse

import numpy as np

import foldsense as fs
from foldsense.axis import lengthen_axis
from foldsense.evaluate import AXIS_MATCH_FRAC, TRAIN_SEEDS, match_axes
from foldsense.graph import load_spec
from foldsense.synth import SceneConfig, make_scene
from foldsense.training import garment_extent_px

BETAS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2)
OFFSETS = ((0.0, 0.0), (-0.25, 0.0), (0.25, 0.0), (0.0, -0.5), (0.25, 0.25), (0.5, 0.5))


def _exact(scene, result, combo) -> bool:
    """Whether the hypothesis's axes are the scene's, one for one (matched as the evaluation does)."""
    if len(combo) != scene.n_folds:
        return False
    cand = result.axis_set.candidates
    axes = [lengthen_axis(result.frame.height, result.frame.garment_mask, result.edge_set, cand.segment[i]) for i in combo]
    return len(match_axes(axes, scene.axes, AXIS_MATCH_FRAC * garment_extent_px(scene.garment_mask))) == len(combo)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100, help="scenes per fold count")
    parser.add_argument("--first-seeds", type=int, nargs=3, default=(486_000, 487_000, 488_000),
                        metavar=("UNFOLDED", "ONE", "TWO"))
    parser.add_argument("--spec", default="full")
    args = parser.parse_args()
    for first in args.first_seeds:
        if first not in TRAIN_SEEDS or first + args.n - 1 not in TRAIN_SEEDS:
            raise SystemExit(f"seeds must lie in the training range {TRAIN_SEEDS}")
    spec = load_spec(args.spec)
    scenes = []  # (folds, axes per hypothesis, log prior, log Z, exact per hypothesis)
    for folds, first in enumerate(args.first_seeds):
        for seed in range(first, first + args.n):
            scene = make_scene(seed, SceneConfig(n_folds=folds))
            try:
                result = fs.analyze(scene.depth, n_folds=None, method="graph", graph=spec, intrinsics=scene.intrinsics)
            except fs.FoldsenseError:
                continue
            g = result.graph_result
            k = np.array([len(h) for h in g.hypotheses], int)
            exact = np.array([_exact(scene, result, h) for h in g.hypotheses], bool)
            scenes.append((folds, k, np.asarray(g.hypothesis_log_prior, float), np.asarray(g.hypothesis_log_evidence, float),
                           exact))
    totals = np.bincount([s[0] for s in scenes], minlength=3)
    print(f"spec {spec.name}: {len(scenes)} scenes (unfolded / one / two folds {' / '.join(map(str, totals))}); "
          f"now beta {spec.evidence_temperature}, count prior {list(spec.count_prior)}")
    print("   beta  offset(1)  offset(2)   exact unfolded / one / two   all")
    for beta in BETAS:
        for d1, d2 in OFFSETS:
            right = np.zeros(3, int)
            for folds, k, log_prior, log_z, exact in scenes:
                score = beta * log_z + log_prior + np.where(k == 1, d1, 0.0) + np.where(k == 2, d2, 0.0)
                right[folds] += bool(exact[int(np.argmax(score))]) if len(k) else folds == 0
            print(f"  {beta:5.2f}  {d1:9.2f}  {d2:9.2f}   {right[0]:8d} / {right[1]:3d} / {right[2]:3d}   {right.sum():5d}")


if __name__ == "__main__":
    main()
