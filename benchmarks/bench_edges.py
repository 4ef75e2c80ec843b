"""Edge and junction counts and timings on the real frames and on held-out synthetic scenes.

    python benchmarks/bench_edges.py [--n 30] [--real ../shared/real]

The junction stage must not be flooded by the sensor's banding and speckle: compare the counts.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import foldsense as fs
from foldsense.evaluate import EVAL_SEEDS
from foldsense.synth import make_scene


def _run(frame: fs.DepthFrame) -> tuple[int, int, float]:
    t0 = time.perf_counter()
    edges = fs.detect_edges(frame)
    junctions = fs.find_junctions(edges)
    return len(edges), len(junctions.triads), 1e3 * (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=30)
    parser.add_argument("--real", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "real")
    args = parser.parse_args()
    print("| frame | edges | triads | edges + junctions (ms) |")
    print("|---|---|---|---|")
    for path in sorted(args.real.glob("cloD*.png")):
        n_e, n_t, ms = _run(fs.prepare_depth(fs.load_depth(path)))
        print(f"| {path.name} | {n_e} | {n_t} | {ms:.0f} |")
    for folds in (1, 2):
        rows = []
        for seed in range(EVAL_SEEDS.start, EVAL_SEEDS.start + args.n):
            try:
                rows.append(_run(fs.prepare_depth(make_scene(seed, n_folds=folds).depth)))
            except fs.FoldsenseError:
                continue
        r = np.array(rows)
        print(
            f"| synthetic, {folds} fold(s), median (p10–p90) of {len(r)} | {np.median(r[:, 0]):.0f} "
            f"({np.percentile(r[:, 0], 10):.0f}–{np.percentile(r[:, 0], 90):.0f}) | {np.median(r[:, 1]):.0f} "
            f"({np.percentile(r[:, 1], 10):.0f}–{np.percentile(r[:, 1], 90):.0f}) | {np.median(r[:, 2]):.0f} |"
        )


if __name__ == "__main__":
    main()
