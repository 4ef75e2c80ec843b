"""Time the scene generator and the depth stage per scene.

    python benchmarks/bench_synth.py [--n 50]

Prints the median and 90th percentile per fold count (milliseconds, one core).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from foldsense import prepare_depth
from foldsense.evaluate import EVAL_SEEDS
from foldsense.synth import make_scene


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=50)
    args = parser.parse_args()
    print("| folds | scene median (ms) | scene p90 (ms) | depth stage median (ms) |")
    print("|---|---|---|---|")
    for folds in (0, 1, 2):
        gen, dep = [], []
        for seed in range(EVAL_SEEDS.start, EVAL_SEEDS.start + args.n):
            t0 = time.perf_counter()
            scene = make_scene(seed, n_folds=folds)
            t1 = time.perf_counter()
            try:
                prepare_depth(scene.depth)
            except ValueError:
                pass
            dep.append(time.perf_counter() - t1)
            gen.append(t1 - t0)
        gen_ms, dep_ms = 1e3 * np.array(gen), 1e3 * np.array(dep)
        print(f"| {folds} | {np.median(gen_ms):.0f} | {np.percentile(gen_ms, 90):.0f} | {np.median(dep_ms):.0f} |")


if __name__ == "__main__":
    main()
