"""Robustness of ``foldsense.analyze`` to the scene: one drawing parameter changed at a time.

    python benchmarks/scene_sweep.py [--n 60] [--first-seed 480200] [--method dfs]

One-fold scenes from training seeds (``first_seed …``; never the evaluation seeds) drawn with the
default :class:`~foldsense.synth.SceneConfig` and with each variant below; prints, per variant, how
many axes and flaps (IoU ≥ 0.8) were right and how many frames the pipeline refused. A variant
that draws fewer random numbers (no hems, say) draws other garments from the same seeds, so
compare rows over enough scenes.
"""

from __future__ import annotations

from _sweep import sweep_main

VARIANTS = {
    "default": {},
    "camera 0.55-0.70 m": {"distance_range": (0.55, 0.70)},
    "camera 1.0-1.3 m": {"distance_range": (1.0, 1.3)},
    "camera square to the table": {"tilt_max_deg": 0.0},
    "towels only": {"garment_types": ("towel",)},
    "no wrinkles": {"wrinkles": 0.0},
    "wrinkles x2": {"wrinkles": 2.0},
    "no hems, trims or pockets": {"hems": False, "trims": False, "pocket_probability": 0.0},
    "small flaps (0.1-0.25)": {"flap_fraction": (0.1, 0.25)},
    "large flaps (0.5-0.8)": {"flap_fraction": (0.5, 0.8)},
    "half folds (0.47-0.53)": {"flap_fraction": (0.47, 0.53)},
}


def main() -> None:
    sweep_main(VARIANTS, what="scene", n=60, first_seed=480_200, method="dfs")


if __name__ == "__main__":
    main()
