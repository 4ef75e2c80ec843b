"""Why a fold has no axis candidate: how much of it the outline edges cover, how broken the outline
is, and what stops the candidate's run, at a given camera distance.

    python benchmarks/outline_probe.py [--n 100] [--first-seed 477000] [--distance 1.0 1.3]

One-fold scenes from training seeds (never the evaluation seeds), drawn with the default
:class:`~foldsense.synth.SceneConfig` but the camera distance. Prints

* the share of the true axis's length lying within ``max(3 px, 0.02·max_dx)`` of an outline edge
  aligned with it (within 15°), by cloth thickness;
* the median number of outline edges a garment and the share of them no corner leaves;
* for the scenes with no raw candidate within the match tolerance (0.07·max_dx, Hausdorff): whether
  the fold is covered (80 % of its length), and if so which corner readings join the outline
  edges along it (an L or an arrow inside the chain cuts the run; with only I or T inside, the
  readings at its ends fail it or the run ends elsewhere).
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

import foldsense as fs
from foldsense.axis import CORNER_TYPES, outline_successors, read_corners
from foldsense.evaluate import AXIS_MATCH_FRAC, EVAL_SEEDS
from foldsense.synth import make_scene
from foldsense.training import axis_truth, garment_extent_px


def _distance_to_segments(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(P, S) distances (pixels) from each point to each segment."""
    p, q = segments[:, 0][None], segments[:, 1][None]
    d = q - p
    t = np.clip(((points[:, None] - p) * d).sum(-1) / np.maximum((d**2).sum(-1), 1e-9), 0.0, 1.0)
    return np.linalg.norm(points[:, None] - (p + t[..., None] * d), axis=-1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--first-seed", type=int, default=477_000)
    parser.add_argument("--distance", type=float, nargs=2, default=(1.0, 1.3), metavar=("MIN", "MAX"))
    args = parser.parse_args()
    if args.first_seed + args.n > EVAL_SEEDS.start and args.first_seed < EVAL_SEEDS.stop:
        parser.error("use training seeds: the evaluation seeds are never probed")
    cover, thickness, outline_edges, open_share = [], [], [], []
    misses: Counter = Counter()
    for seed in range(args.first_seed, args.first_seed + args.n):
        scene = make_scene(seed, n_folds=1, distance_range=tuple(args.distance))
        try:
            res = fs.analyze(scene.depth, n_folds=1, intrinsics=scene.intrinsics)
        except fs.FoldsenseError:
            misses["refused"] += 1
            continue
        edges, junctions = res.edge_set, res.junctions
        axis = scene.axes[0]
        length = float(np.linalg.norm(axis[1] - axis[0]))
        u = (axis[1] - axis[0]) / length
        normal = np.array([-u[1], u[0]])
        segs = edges.segments
        direction = segs[:, 1] - segs[:, 0]
        cosine = np.abs(direction @ u) / np.maximum(np.linalg.norm(direction, axis=1), 1e-9)
        aligned = cosine > np.cos(np.radians(15))
        along_axis = axis[0] + np.linspace(0.05, 0.95, 30)[:, None] * (axis[1] - axis[0])
        near = _distance_to_segments(along_axis, segs) < max(3.0, 0.02 * edges.max_dx)
        cover.append((near & (aligned & edges.outline)[None]).any(axis=1).mean())
        thickness.append(scene.thickness_m * 1e3)
        outline_edges.append(int(edges.outline.sum()))
        left = np.zeros(len(edges), bool)
        left[junctions.corners[:, 0]] = True
        open_share.append(((edges.outline & ~left).sum(), int(edges.outline.sum())))

        tol = AXIS_MATCH_FRAC * garment_extent_px(scene.garment_mask)
        candidates = res.axis_set.candidates.segment
        if axis_truth(candidates, scene.axes, tol).any():
            misses["a raw candidate within the tolerance"] += 1
            continue
        on_line = [k for k in np.flatnonzero(edges.outline)
                   if np.abs((segs[k] - axis[0]) @ normal).max() < 0.04 * edges.max_dx]
        covered = np.zeros(60, bool)
        samples = np.linspace(0.0, length, 60)
        for k in on_line:
            a = (segs[k] - axis[0]) @ u
            covered |= (samples >= a.min() - 2) & (samples <= a.max() + 2)
        if covered.mean() < 0.8:
            misses["no candidate: under 80 % of the fold covered"] += 1
            continue
        reading = read_corners(edges, junctions, res.beliefs)
        successor = outline_successors(edges, junctions)
        inner = [CORNER_TYPES[reading.kind[c]] for c in (successor[k] for k in on_line)
                 if c >= 0 and junctions.corners[c, 1] in on_line]
        if not inner:
            misses["no candidate: covered, pieces not chained by corners"] += 1
        elif {"L", "arrow"} & set(inner):
            misses["no candidate: covered, an L or arrow inside the chain"] += 1
        else:
            misses["no candidate: covered, only I or T inside (its start or end reading fails the run)"] += 1

    cover_a, thick_a = np.array(cover), np.array(thickness)
    print(f"{len(cover)} scenes analysed, camera {args.distance[0]}-{args.distance[1]} m, seeds {args.first_seed}-")
    for lo, hi in ((1.5, 3.0), (3.0, 6.0), (6.0, 16.0)):
        k = (thick_a >= lo) & (thick_a < hi)
        if k.any():
            print(f"  cloth {lo}-{hi} mm: {k.sum()} scenes, fold covered by aligned outline edges "
                  f"{cover_a[k].mean():.1%}")
    opened = np.array(open_share)
    print(f"  outline edges a garment: median {np.median(outline_edges):.1f}; no corner after "
          f"{opened[:, 0].sum() / max(opened[:, 1].sum(), 1):.1%} of them")
    for what, count in misses.most_common():
        print(f"  {what}: {count}")


if __name__ == "__main__":
    main()
