"""Robustness of ``foldsense.analyze`` to what a real rig brings and the generator does not draw.

    python benchmarks/rig_sweep.py [--n 60] [--first-seed 2100000] [--method dfs]

One-fold scenes from seeds ``first_seed …`` (outside the training seeds and the evaluation seeds)
drawn with the default :class:`~foldsense.synth.SceneConfig`; each variant edits the sensor's frame
after the fact (the truth is unchanged, or resampled with the frame), and prints how many axes and
flaps (IoU ≥ 0.8) were right and how many frames the pipeline refused, against the same scenes
unedited ("default").
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import cv2
import numpy as np

import foldsense as fs
from foldsense.evaluate import AXIS_MATCH_FRAC, FLAP_IOU, match_axes
from foldsense.synth import make_scene
from foldsense.training import garment_extent_px


def _clear_of_garment(scene, px: int) -> np.ndarray:
    return ~cv2.dilate(scene.garment_mask.astype(np.uint8), np.ones((2 * px + 1,) * 2, np.uint8)).astype(bool)


def floor_band(scene, rng):
    """The table ends 25–60 px from one border; the floor lies 0.75 m further (off the garment)."""
    depth = scene.depth.copy()
    side, width = int(rng.integers(4)), int(rng.integers(25, 60))
    floor = np.zeros(depth.shape, bool)
    sides = ((slice(None), slice(None, width)), (slice(None), slice(-width, None)),
             (slice(None, width), slice(None)), (slice(-width, None), slice(None)))
    floor[sides[side]] = True
    floor &= _clear_of_garment(scene, 7)
    depth[floor] += 0.75
    return depth


def missing_blobs(scene, rng):
    """40 round holes of 2–7 px radius anywhere (specular spots, dust)."""
    depth = scene.depth.copy()
    h, w = depth.shape
    for _ in range(40):
        cv2.circle(depth, (int(rng.integers(w)), int(rng.integers(h))), int(rng.integers(2, 7)), float("nan"), -1)
    return depth


def coarser_quantisation(scene, rng):
    """Inverse depth re-quantised at 1.5× the default sensor's step (4.3e-3 per metre)."""
    step = 2.85e-3 * 1.5
    return (1.0 / (np.round(1.0 / scene.depth.astype(np.float64) / step) * step)).astype(np.float32)


def uint16_millimetres(scene, rng):
    """The frame as a 16-bit PNG would hold it: whole millimetres, 0 = missing."""
    return np.round(np.nan_to_num(scene.depth, nan=0.0) * 1000).astype(np.uint16)


def box_beside(scene, rng):
    """A 6 cm high box of 40–90 px beside the garment (at least 15 px from it)."""
    depth = scene.depth.copy()
    h, w = depth.shape
    clear = _clear_of_garment(scene, 15)
    for _ in range(50):
        bw, bh = (int(v) for v in rng.integers(40, 90, 2))
        x, y = int(rng.integers(0, w - bw)), int(rng.integers(0, h - bh))
        if clear[y:y + bh, x:x + bw].all():
            depth[y:y + bh, x:x + bw] -= 0.06
            break
    return depth


VARIANTS = {
    "default": None,
    "floor past the table's edge": floor_band,
    "40 holes": missing_blobs,
    "coarser quantisation (1.5x)": coarser_quantisation,
    "uint16 millimetres": uint16_millimetres,
    "a box beside the garment": box_beside,
    "half resolution (320x240)": 0.5,
    "double resolution (1280x960)": 2.0,
}


def _resampled(scene, f: float):
    """The frame, the camera and the truth at ``f`` times the resolution (nearest neighbour)."""
    k = scene.intrinsics
    size = (int(round(k.width * f)), int(round(k.height * f)))

    def resize(a):
        return cv2.resize(a.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST).astype(bool)

    depth = cv2.resize(np.nan_to_num(scene.depth), size, interpolation=cv2.INTER_NEAREST)
    depth[depth == 0] = np.nan
    camera = replace(k, fx=k.fx * f, fy=k.fy * f, cx=(k.cx + 0.5) * f - 0.5, cy=(k.cy + 0.5) * f - 0.5,
                     width=size[0], height=size[1])
    axes = (scene.axes + 0.5) * f - 0.5
    return depth, camera, axes, np.stack([resize(m) for m in scene.layers]), resize(scene.garment_mask)


def run(n: int, first_seed: int, method: str) -> None:
    print(f"{n} one-fold scenes from seed {first_seed}, method {method}")
    print("| variant | axes right | flaps right | refused |\n|---|---|---|---|")
    for name, variant in VARIANTS.items():
        axes = flaps = refused = 0
        for seed in range(first_seed, first_seed + n):
            scene = make_scene(seed, n_folds=1)
            rng = np.random.default_rng(seed + 7)
            camera, true_axes, true_layers, garment = scene.intrinsics, scene.axes, scene.layers, scene.garment_mask
            if variant is None:
                depth = scene.depth
            elif isinstance(variant, float):
                depth, camera, true_axes, true_layers, garment = _resampled(scene, variant)
            else:
                depth = variant(scene, rng)
            try:
                result = fs.analyze(depth, n_folds=1, method=method, intrinsics=camera)
            except fs.FoldsenseError:
                refused += 1
                continue
            pairs = match_axes(result.axes, true_axes, AXIS_MATCH_FRAC * garment_extent_px(garment))
            axes += len(pairs)
            for k, i in pairs:
                pred, true = result.layers[k], true_layers[i]
                flaps += int((pred & true).sum() >= FLAP_IOU * max((pred | true).sum(), 1))
        print(f"| {name} | {axes} | {flaps} | {refused} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=60)
    parser.add_argument("--first-seed", type=int, default=2_100_000)
    parser.add_argument("--method", default="dfs")
    args = parser.parse_args()
    run(args.n, args.first_seed, args.method)


if __name__ == "__main__":
    main()
