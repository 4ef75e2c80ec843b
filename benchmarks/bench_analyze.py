"""Time ``foldsense.analyze`` per 640×480 frame, stage by stage.

    python benchmarks/bench_analyze.py [--n 30] [--folds 1] [--method dfs] [--graph full] [--repeat 3]

Held-out scenes (seeds from 1,000,000) are generated first; the models are loaded by one warm-up
call; then the frames are analysed ``--repeat`` times over, and each frame's stage keeps its
fastest run (a shared machine's interruptions only ever add time). Prints the median and p90
over the frames of every stage (ms).
"""

from __future__ import annotations

import argparse

import numpy as np

import foldsense as fs
from foldsense.evaluate import EVAL_SEEDS
from foldsense.synth import make_scene


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=30)
    parser.add_argument("--folds", type=int, default=1)
    parser.add_argument("--method", default="dfs")
    parser.add_argument("--graph", default="full", help='for "graph": a spec name in graphs/ or a TOML path')
    parser.add_argument("--repeat", type=int, default=3, help="passes over the frames; each frame keeps its fastest")
    args = parser.parse_args()
    scenes = [make_scene(s, n_folds=args.folds) for s in range(EVAL_SEEDS.start, EVAL_SEEDS.start + args.n)]
    fs.analyze(scenes[0].depth, n_folds=args.folds, method=args.method, graph=args.graph)  # load the models
    best: dict[tuple[int, str], float] = {}
    for _ in range(max(args.repeat, 1)):
        for i, scene in enumerate(scenes):
            try:
                res = fs.analyze(scene.depth, n_folds=args.folds, method=args.method, graph=args.graph)
            except fs.FoldsenseError:
                continue
            for k, v in res.timings_ms.items():
                best[i, k] = min(best.get((i, k), np.inf), v)
    times: dict[str, list[float]] = {}
    for (_, k), v in best.items():
        times.setdefault(k, []).append(v)
    print(f"{len(times.get('total', []))} frames, {args.folds} fold(s), method {args.method}, best of {args.repeat}"
          + (f", graph {args.graph}" if args.method == "graph" else ""))
    for k, v in times.items():
        print(f"  {k:<11} median {np.median(v):6.1f} ms   p90 {np.percentile(v, 90):6.1f} ms")


if __name__ == "__main__":
    main()
