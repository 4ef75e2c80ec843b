"""The loop the sweeps share: one-fold scenes drawn with some overrides, through ``foldsense.analyze``."""

from __future__ import annotations

import argparse

import foldsense as fs
from foldsense.evaluate import score_scene
from foldsense.synth import make_scene


def print_sweep(variants: dict, *, n: int, first_seed: int, method: str, what: str) -> None:
    """For each ``{name: SceneConfig overrides}`` variant (or ``{name: (overrides, analyze's keyword
    arguments)}``), one table row: axes and flaps (IoU ≥ 0.8) right and frames refused over the
    one-fold scenes of seeds ``first_seed …``."""
    print(f"{n} one-fold scenes from seed {first_seed}, method {method}")
    print(f"| {what} | axes right | flaps right | refused |\n|---|---|---|---|")
    for name, variant in variants.items():
        overrides, options = variant if isinstance(variant, tuple) else (variant, {})
        axes = flaps = refused = 0
        for seed in range(first_seed, first_seed + n):
            scene = make_scene(seed, n_folds=1, **overrides)
            try:
                result = fs.analyze(scene.depth, n_folds=1, method=method, intrinsics=scene.intrinsics, **options)
            except fs.FoldsenseError:
                refused += 1
                continue
            outcome = score_scene(scene, result)
            axes += outcome.axes_matched
            flaps += outcome.flaps_correct
        print(f"| {name} | {axes} | {flaps} | {refused} |", flush=True)


def sweep_main(variants: dict, *, what: str, n: int, first_seed: int, method: str) -> None:
    """The sweeps' command line: ``--n``, ``--first-seed`` and ``--method`` (defaults as given),
    then :func:`print_sweep` over ``variants``."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=n)
    parser.add_argument("--first-seed", type=int, default=first_seed)
    parser.add_argument("--method", default=method)
    args = parser.parse_args()
    print_sweep(variants, n=args.n, first_seed=args.first_seed, method=args.method, what=what)
