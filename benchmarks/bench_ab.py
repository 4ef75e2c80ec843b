"""Time two checkouts of foldsense against each other in one process, frame by frame.

    python benchmarks/bench_ab.py TREE_A TREE_B [--stage analyze|depth] [--method dfs|graph] [--n 30] [--repeat 5]

A shared machine's speed drifts by a fifth or more within minutes, so two benchmark runs made one
after the other can differ by more than the change they compare. Here both packages (each tree's
``foldsense/`` with its ``graphs/``, copied to a temporary folder under other names) are imported
into one process and each held-out frame is analysed by both in turn, alternating which goes
first; each frame keeps each tree's fastest run. Prints both medians and the median of the
per-frame differences (B − A), the figure that survives the drift.
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits


def _import_copy(tree: Path, name: str, root: Path):
    shutil.copytree(tree / "foldsense", root / name)
    if (tree / "graphs").is_dir():
        shutil.copytree(tree / "graphs", root / name / "graphs")  # the installed layout
    return importlib.import_module(name)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("tree_a", type=Path)
    parser.add_argument("tree_b", type=Path)
    parser.add_argument("--stage", choices=("analyze", "depth"), default="analyze")
    parser.add_argument("--method", default="dfs")
    parser.add_argument("--folds", type=int, default=1)
    parser.add_argument("--n", type=int, default=30)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        sys.path.insert(0, str(root))
        a = _import_copy(args.tree_a.resolve(), "foldsense_a", root)
        b = _import_copy(args.tree_b.resolve(), "foldsense_b", root)
        from foldsense.evaluate import EVAL_SEEDS
        from foldsense.synth import make_scene

        scenes = [make_scene(s, n_folds=args.folds) for s in range(EVAL_SEEDS.start, EVAL_SEEDS.start + args.n)]

        def run(fs, scene):
            if args.stage == "depth":
                return fs.prepare_depth(scene.depth, intrinsics=scene.intrinsics)
            return fs.analyze(scene.depth, n_folds=args.folds, method=args.method, intrinsics=scene.intrinsics)

        best = {"A": np.full(len(scenes), np.inf), "B": np.full(len(scenes), np.inf)}
        with threadpool_limits(1, "blas"):  # as analyze does; the depth stage alone would not
            for fs in (a, b):  # load the models
                try:
                    run(fs, scenes[0])
                except fs.FoldsenseError:
                    pass
            for rep in range(args.repeat):
                for i, scene in enumerate(scenes):
                    pair = (("A", a), ("B", b)) if (rep + i) % 2 == 0 else (("B", b), ("A", a))
                    for tag, fs in pair:
                        t = time.perf_counter()
                        try:
                            run(fs, scene)
                        except fs.FoldsenseError:
                            continue
                        best[tag][i] = min(best[tag][i], time.perf_counter() - t)
    ok = np.isfinite(best["A"]) & np.isfinite(best["B"])
    ms_a, ms_b = 1e3 * best["A"][ok], 1e3 * best["B"][ok]
    what = "prepare_depth" if args.stage == "depth" else f"analyze ({args.method})"
    print(f"{what}, {ok.sum()} frames, best of {args.repeat}: A {np.median(ms_a):.1f} ms, B {np.median(ms_b):.1f} ms, "
          f"B - A per frame median {np.median(ms_b - ms_a):+.1f} ms")


if __name__ == "__main__":
    main()
