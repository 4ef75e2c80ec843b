"""Robustness of ``foldsense.analyze`` to the sensor: the same scenes under other sensor models.

    python benchmarks/sensor_sweep.py [--n 30] [--first-seed 480100] [--method graph]

One-fold scenes from training seeds (``first_seed …``; never the evaluation seeds) are rendered
with the default sensor and with each variant below; prints, per variant, how many axes and flaps
(IoU ≥ 0.8) were right and how many frames the pipeline refused.
"""

from __future__ import annotations

from dataclasses import replace

from _sweep import sweep_main

from foldsense.synth import SensorModel

VARIANTS = {
    "default": SensorModel(),
    "horizontal bands": replace(SensorModel(), band_orientation="horizontal"),
    "no dead bands": replace(SensorModel(), dead_bands=False),
    "noise, bands, warp x2": SensorModel().scaled(2.0),
    "ideal sensor": SensorModel.ideal(),
    "10 % missing pixels": replace(SensorModel(), missing_fraction=0.1),
    "flying pixels + dropout at steps": replace(SensorModel(), flying_pixels=0.3, discontinuity_dropout=0.3),
    # one artefact of the default sensor taken away at a time
    "no noise": replace(SensorModel(), noise=False),
    "no quantisation": replace(SensorModel(), quantisation=False, output_resolution_m=0.0),
    "no banding": replace(SensorModel(), banding=False),
    "no table warp": replace(SensorModel(), table_warp=False),
    "no lateral blur": replace(SensorModel(), lateral_blur_px=0.0),
}


def main() -> None:
    sweep_main({name: {"sensor": sensor} for name, sensor in VARIANTS.items()}, what="sensor", n=30,
               first_seed=480_100, method="graph")


if __name__ == "__main__":
    main()
