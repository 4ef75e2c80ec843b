"""Folding a flat garment: a stack of cloth pieces, cut and reflected along fold lines.

The folded garment is a stack of pieces, bottom to top. Each piece is a polygon in the table
frame (metres) with the affine map that carried it there from the unfolded garment, and the
index of the fold that last moved it (-1: never moved, the lower layer). Folding along a line
cuts every piece in two; the part on the flap side is reflected across the line and, flipped
over as a whole, goes on top in reverse order (what was on top of the flap ends up lowest).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely import affinity
from shapely.errors import GEOSException
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

__all__ = ["Piece", "Fold", "FoldedGarment", "fold", "flat", "sample_fold"]

_EPS_AREA = 1e-8  # m²: slivers below 0.01 cm² left by clipping are dropped


@dataclass(frozen=True, slots=True)
class Piece:
    """One piece of cloth in the stack.

    Attributes
    ----------
    shape : Polygon or MultiPolygon
        Where it lies, table frame (metres).
    transform : (3, 3) array
        Homogeneous affine map from the unfolded garment's frame to the table frame.
    moved_by : int
        Index of the last fold that moved this piece; -1 for the lower layer.
    """

    shape: BaseGeometry
    transform: np.ndarray
    moved_by: int = -1


@dataclass(frozen=True, slots=True)
class Fold:
    """A fold line and the flap it turned over.

    Attributes
    ----------
    axis : (2, 2) array
        The fold axis: the segment of the fold line inside the garment when it was folded
        (two points on the outline, metres).
    normal : (2,) array
        Unit normal of the line pointing to the side that stayed (the flap now lies there).
    offset : float
        The line is ``normal · p = offset``.
    flap_fraction : float
        Area of the cloth turned over, as a fraction of the unfolded garment's area.
    """

    axis: np.ndarray
    normal: np.ndarray
    offset: float
    flap_fraction: float


@dataclass(frozen=True, slots=True)
class FoldedGarment:
    """The stack of pieces (bottom to top) and the folds that made it."""

    pieces: tuple[Piece, ...]
    folds: tuple[Fold, ...] = field(default=())

    @property
    def footprint(self) -> BaseGeometry:
        """Everything the garment covers on the table."""
        return unary_union([p.shape for p in self.pieces])

    def transformed(self, matrix: np.ndarray) -> "FoldedGarment":
        """The same garment moved by a similarity ``matrix`` (3×3) in the table frame."""
        pieces = tuple(
            Piece(_apply(p.shape, matrix), matrix @ p.transform, p.moved_by) for p in self.pieces
        )
        folds = []
        for f in self.folds:
            axis = (matrix[:2, :2] @ f.axis.T).T + matrix[:2, 2]
            normal = matrix[:2, :2] @ f.normal
            normal /= np.linalg.norm(normal)
            folds.append(Fold(axis, normal, float(normal @ axis[0]), f.flap_fraction))
        return FoldedGarment(pieces, tuple(folds))


def _apply(geom: BaseGeometry, m: np.ndarray) -> BaseGeometry:
    return affinity.affine_transform(geom, [m[0, 0], m[0, 1], m[1, 0], m[1, 1], m[0, 2], m[1, 2]])


def _reflection(normal: np.ndarray, offset: float) -> np.ndarray:
    """Homogeneous reflection across the line ``normal · p = offset``."""
    n = normal.reshape(2, 1)
    m = np.eye(3)
    m[:2, :2] = np.eye(2) - 2.0 * (n @ n.T)
    m[:2, 2] = 2.0 * offset * normal
    return m


def _half_plane(normal: np.ndarray, offset: float, side: float, extent: float) -> Polygon:
    """The half-plane ``side · (normal · p - offset) >= 0`` clipped to a square of ``extent``."""
    t = np.array([-normal[1], normal[0]])
    base = normal * offset
    far = side * normal * extent
    return Polygon([base - t * extent, base + t * extent, base + t * extent + far, base - t * extent + far])


def _clean(geom: BaseGeometry) -> BaseGeometry | None:
    if geom.is_empty:
        return None
    if isinstance(geom, (Polygon, MultiPolygon)):
        polys = [geom] if isinstance(geom, Polygon) else list(geom.geoms)
    else:
        polys = [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon)]
    polys = [p for p in polys if p.area > _EPS_AREA]
    if not polys:
        return None
    return polys[0] if len(polys) == 1 else MultiPolygon(polys)


def flat(outline: Polygon) -> FoldedGarment:
    """The unfolded garment: one piece in the lower layer."""
    return FoldedGarment((Piece(outline, np.eye(3), -1),), ())


def fold(garment: FoldedGarment, normal: np.ndarray, offset: float, area_unfolded: float) -> FoldedGarment:
    """Fold ``garment`` along ``normal · p = offset``; the side ``normal · p < offset`` is the flap.

    Parameters
    ----------
    garment : FoldedGarment
    normal : (2,) array
        Unit normal pointing to the side that stays.
    offset : float
        Line offset (metres).
    area_unfolded : float
        Area of the unfolded garment (m²), to express the flap as a fraction of it.

    Returns
    -------
    FoldedGarment
        With one more :class:`Fold`.
    """
    normal = np.asarray(normal, dtype=np.float64)
    normal = normal / np.linalg.norm(normal)
    minx, miny, maxx, maxy = garment.footprint.bounds
    extent = 4.0 * max(maxx - minx, maxy - miny, 1e-3) + abs(offset)
    stay_h = _half_plane(normal, offset, +1.0, extent)
    flap_h = _half_plane(normal, offset, -1.0, extent)
    reflect = _reflection(normal, offset)
    index = len(garment.folds)

    stay, flap = [], []
    for p in garment.pieces:
        s = _clean(p.shape.intersection(stay_h))
        f = _clean(p.shape.intersection(flap_h))
        if s is not None:
            stay.append(Piece(s, p.transform, p.moved_by))
        if f is not None:
            flap.append(Piece(_apply(f, reflect), reflect @ p.transform, index))
    flap_area = sum(p.shape.area for p in flap)

    foot = garment.footprint
    chord = foot.intersection(_line(normal, offset, extent))
    axis = _axis_points(chord)
    new_fold = Fold(axis, normal, float(offset), float(flap_area / area_unfolded))
    return FoldedGarment(tuple(stay + flap[::-1]), garment.folds + (new_fold,))


def _line(normal: np.ndarray, offset: float, extent: float) -> LineString:
    t = np.array([-normal[1], normal[0]])
    base = normal * offset
    return LineString([base - t * extent, base + t * extent])


def _axis_points(chord: BaseGeometry) -> np.ndarray:
    """The two ends of a single chord; NaN if the line crosses the garment more than once."""
    if chord.geom_type != "LineString" or chord.is_empty:
        return np.full((2, 2), np.nan)
    return np.asarray(chord.coords, dtype=np.float64)[[0, -1]]


def sample_fold(
    garment: FoldedGarment,
    area_unfolded: float,
    fraction_range: tuple[float, float],
    rng: np.random.Generator,
    *,
    allow_refold: bool = False,
    tries: int = 200,
) -> FoldedGarment | None:
    """Fold ``garment`` once more along a random line, or return None if no line fits.

    The line must cross the garment's footprint in one chord (so the axis ends lie on the
    outline and the flap is one piece of cloth); the flap must turn over a fraction of the
    unfolded area within ``fraction_range``. Unless ``allow_refold``, the flap may contain
    only lower-layer cloth and must land clear of earlier flaps (non-overlapping folds, each
    flap fully visible); earlier axes must stay where they are in either case. A line along
    which GEOS cannot cut the footprint (a topology error on a nearly self-touching outline) is
    one more line that does not fit.
    """
    foot = garment.footprint
    radius = float(np.sqrt(foot.area / np.pi))
    for _ in range(tries):
        try:
            folded = _try_fold(garment, foot, radius, area_unfolded, fraction_range, rng, allow_refold)
        except GEOSException:
            continue
        if folded is not None:
            return folded
    return None


def _try_fold(garment, foot, radius, area_unfolded, fraction_range, rng, allow_refold):
    """One random line for :func:`sample_fold`: the folded garment, or None if the line does not fit."""
    angle = rng.uniform(0.0, 2.0 * np.pi)
    normal = np.array([np.cos(angle), np.sin(angle)])
    proj = np.asarray(foot.exterior.coords if foot.geom_type == "Polygon" else foot.convex_hull.exterior.coords) @ normal
    offset = float(rng.uniform(proj.min(), proj.max()))
    chord = foot.intersection(_line(normal, offset, 10.0 * radius + abs(offset)))
    if chord.geom_type != "LineString" or chord.length < 0.15 * radius:
        return None
    # earlier axes must lie entirely on the staying side
    if any((f.axis @ normal - offset).min() < 1e-4 for f in garment.folds):
        return None
    flap_side = _half_plane(normal, offset, -1.0, 10.0 * radius + abs(offset))
    on_flap = [p for p in garment.pieces if p.shape.intersection(flap_side).area > _EPS_AREA]
    if not allow_refold and any(p.moved_by >= 0 for p in on_flap):
        return None
    folded = fold(garment, normal, offset, area_unfolded)
    new = folded.folds[-1]
    if not fraction_range[0] <= new.flap_fraction <= fraction_range[1]:
        return None
    if not allow_refold and garment.folds:
        moved = unary_union([p.shape for p in folded.pieces if p.moved_by == len(garment.folds)])
        earlier = unary_union([p.shape for p in garment.pieces if p.moved_by >= 0])
        if moved.intersection(earlier).area > _EPS_AREA * 100:
            return None
    return folded
