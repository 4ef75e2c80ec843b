"""Shared fixtures: real frames from ../shared/real and small synthetic scenes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
REAL_DIR = HERE.parent.parent / "shared" / "real"
REAL_FRAMES = ("cloD00023.png", "cloD01158.png")


@pytest.fixture(scope="session")
def real_dir() -> Path:
    """The real CloPeMa frames beside the checkout (as CI lays out ../shared)."""
    if not all((REAL_DIR / f).is_file() for f in REAL_FRAMES):
        pytest.fail(f"the real frames are missing from {REAL_DIR}: CI must have ../shared beside the checkout")
    return REAL_DIR


@pytest.fixture(scope="session")
def real_reference() -> dict:
    return json.loads((DATA / "real_garments.json").read_text())


@pytest.fixture(scope="session")
def scene_one_fold():
    from foldsense.synth import make_scene

    # cloth of 3-10 mm: well above the sensor noise (thinner cloth is measured in the README)
    return make_scene(101, n_folds=1, thickness_range=(0.003, 0.010))


def polygon_mask(shape: tuple[int, int], points) -> np.ndarray:
    import cv2

    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.asarray(points, np.int32)], 1)
    return mask.astype(bool)


def one_layer_with_flap(shape: tuple[int, int], garment_box: tuple, flap_box: tuple) -> tuple[np.ndarray, np.ndarray]:
    """A height map (metres) of one 3 mm layer on ``garment_box`` with a 6 mm double layer on
    ``flap_box``, plus 0.3 mm of white noise (seed 0); and the garment mask."""
    height = np.zeros(shape, np.float32)
    garment = np.zeros(shape, bool)
    garment[garment_box] = True
    height[garment] = 0.003
    height[flap_box] = 0.006
    height += np.random.default_rng(0).normal(0, 0.0003, shape).astype(np.float32)
    return height, garment
