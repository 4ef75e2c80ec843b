"""Garment outlines in metres: the flat, unfolded shapes the scene generator folds.

Each template is a polygon in a garment frame (x to the garment's right, y from the collar or
waist towards the hem, metres) plus the polylines where decorations sit: the neckline (a
collar) or the waist (a waistband). Proportions are jittered per draw so no two garments of a
type are the same, and the whole shape is scaled so that its longest side is the drawn size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import LineString, Polygon

__all__ = ["GARMENT_TYPES", "GarmentShape", "make_garment"]

GARMENT_TYPES = ("towel", "tshirt", "long_sleeved_shirt", "shorts", "skirt", "trousers", "polygon")
"""Every garment type the generator knows, in the order the CLI lists them."""


@dataclass(frozen=True, slots=True)
class GarmentShape:
    """A flat garment outline and its decoration lines, in metres (garment frame).

    Attributes
    ----------
    kind : str
        One of :data:`GARMENT_TYPES`.
    outline : shapely Polygon
        The unfolded garment.
    trim : shapely LineString or None
        Where a collar (shirts) or waistband (shorts, skirt, trousers) is sewn on.
    """

    kind: str
    outline: Polygon
    trim: LineString | None


def _mirror(right_half: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """A symmetric outline from its right half, listed from the top centre clockwise."""
    left = [(-x, y) for x, y in reversed(right_half) if x > 0]
    return right_half + left


def _tshirt(j: np.ndarray, long_sleeves: bool) -> tuple[list, list]:
    bw, bl, nw = 0.30 * j[0], 0.78 * j[1], 0.10 * j[2]
    if long_sleeves:
        sleeve = [(0.62 * j[3], 0.72 * j[4]), (0.50 * j[3], 0.76 * j[4])]
    else:
        sleeve = [(0.52 * j[3], 0.20 * j[4]), (0.45 * j[3], 0.31 * j[4])]
    right = [(0.0, 0.07 * j[2]), (nw, 0.0), (bw, 0.03), *sleeve, (bw, 0.24), (bw * 0.98, bl), (0.0, bl)]
    trim = [(-nw, 0.0), (0.0, 0.07 * j[2]), (nw, 0.0)]
    return _mirror(right), trim


def _shorts(j: np.ndarray, leg_length: float) -> tuple[list, list]:
    ww, hw, crotch = 0.30 * j[0], 0.36 * j[1], 0.32 * j[2]
    right = [(0.0, 0.0), (ww, 0.0), (hw, leg_length * j[3]), (0.04 * j[4], leg_length * j[3] * 1.02), (0.0, crotch)]
    trim = [(-ww, 0.0), (ww, 0.0)]
    return _mirror(right), trim


def _skirt(j: np.ndarray) -> tuple[list, list]:
    ww, hem, length = 0.25 * j[0], 0.42 * j[1], 0.62 * j[2]
    arc = [(hem * np.cos(t), length + 0.06 * j[3] * np.sin(t)) for t in np.linspace(0.0, np.pi / 2, 5)[:-1]]
    right = [(0.0, 0.0), (ww, 0.0), *arc, (0.0, length + 0.06 * j[3])]
    trim = [(-ww, 0.0), (ww, 0.0)]
    return _mirror(right), trim


def _towel(j: np.ndarray) -> tuple[list, None]:
    w, h = 0.5, 0.5 * (1.1 + 0.9 * (j[0] - 0.85) / 0.3)
    return [(-w, 0.0), (w, 0.0), (w, h), (-w, h)], None


def _random_polygon(rng: np.random.Generator) -> tuple[list, None]:
    n = int(rng.integers(5, 10))
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(0.55, 1.0, n)
    return [(float(r * np.cos(a)), float(r * np.sin(a))) for r, a in zip(radii, angles)], None


def make_garment(kind: str, size_m: float, rng: np.random.Generator) -> GarmentShape:
    """Draw one garment outline of ``kind`` whose longest side is ``size_m`` metres.

    Parameters
    ----------
    kind : str
        One of :data:`GARMENT_TYPES`.
    size_m : float
        Longest side of the outline's bounding box (metres).
    rng : numpy.random.Generator
        Source of the proportion and vertex jitter.

    Returns
    -------
    GarmentShape
    """
    j = rng.uniform(0.85, 1.15, 6)
    if kind == "towel":
        pts, trim = _towel(j)
    elif kind == "tshirt":
        pts, trim = _tshirt(j, long_sleeves=False)
    elif kind == "long_sleeved_shirt":
        pts, trim = _tshirt(j, long_sleeves=True)
    elif kind == "shorts":
        pts, trim = _shorts(j, leg_length=0.55)
    elif kind == "trousers":
        pts, trim = _shorts(j * np.array([0.85, 0.85, 1.0, 1.0, 1.0, 1.0]), leg_length=1.0)
    elif kind == "skirt":
        pts, trim = _skirt(j)
    elif kind == "polygon":
        pts, trim = _random_polygon(rng)
    else:
        raise ValueError(f"unknown garment type {kind!r}; expected one of {GARMENT_TYPES}")

    pts_arr = np.asarray(pts, dtype=np.float64)
    extent = float(np.ptp(pts_arr, axis=0).max())
    pts_arr += rng.normal(0.0, 0.006 * extent, pts_arr.shape)  # cloth is never cut perfectly
    outline = Polygon(pts_arr).buffer(0)
    if outline.geom_type != "Polygon":  # jitter split it: keep the main part
        outline = max(outline.geoms, key=lambda g: g.area)
    minx, miny, maxx, maxy = outline.bounds
    scale = size_m / max(maxx - minx, maxy - miny)
    cx, cy = outline.centroid.x, outline.centroid.y
    outline = affinity.scale(affinity.translate(outline, -cx, -cy), scale, scale, origin=(0, 0))
    trim_line = None
    if trim is not None:
        trim_line = affinity.scale(affinity.translate(LineString(trim), -cx, -cy), scale, scale, origin=(0, 0))
    return GarmentShape(kind=kind, outline=outline, trim=trim_line)
