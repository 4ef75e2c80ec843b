"""From a folded garment on the table to a noise-free depth image and pixel ground truth.

The garment's surface height is built on a table-frame raster (metres, ``_RES_M`` per cell):
cloth thickness per piece (with hems, trims and pockets carried along by each piece's map
from the unfolded garment), rounded bends and a bulge at each fold, wrinkles, and a slight
roll-off at every cloth edge. Each image pixel's ray is then intersected with that surface by
a fixed-point iteration (exact for a flat table, sub-pixel for cloth a few centimetres high).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from ..types import Intrinsics
from .folding import FoldedGarment

__all__ = ["Camera", "SurfaceRaster", "Decorations", "rasterise_surface", "render_depth"]

_RES_M = 0.001  # table raster cell (metres); an image pixel covers 1.3–2 mm of table


@dataclass(frozen=True, slots=True)
class Camera:
    """Where the camera looks at the table from.

    Attributes
    ----------
    intrinsics : Intrinsics
    normal : (3,) array
        The table's unit normal in the camera frame, pointing away from the camera.
    distance : float
        Camera to table plane (metres).
    """

    intrinsics: Intrinsics
    normal: np.ndarray
    distance: float

    @classmethod
    def looking_down(cls, intrinsics: Intrinsics, distance: float, tilt_rad: float, azimuth_rad: float) -> "Camera":
        n = np.array([np.sin(tilt_rad) * np.cos(azimuth_rad), np.sin(tilt_rad) * np.sin(azimuth_rad), np.cos(tilt_rad)])
        return cls(intrinsics, n, float(distance))

    @property
    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Origin (foot of the camera's perpendicular) and the table frame's two axes."""
        n = self.normal
        e1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        return self.distance * n, e1, e2

    def to_camera(self, xy: np.ndarray, height: np.ndarray | float = 0.0) -> np.ndarray:
        """Table-frame points (..., 2) at ``height`` above the table → camera frame (..., 3)."""
        origin, e1, e2 = self.basis
        xy = np.asarray(xy, dtype=np.float64)
        h = np.asarray(height, dtype=np.float64)[..., None]
        return origin + xy[..., :1] * e1 + xy[..., 1:2] * e2 - h * self.normal

    def to_pixels(self, xy: np.ndarray, height: np.ndarray | float = 0.0) -> np.ndarray:
        """Table-frame points (..., 2) at ``height`` → pixels (..., 2) as (x, y)."""
        return self.intrinsics.project(self.to_camera(xy, height))

    def table_coords(self, rays: np.ndarray, height: np.ndarray | float = 0.0) -> np.ndarray:
        """Where each ray (..., 3) meets the surface ``height`` above the table, in table coords."""
        origin, e1, e2 = self.basis
        lam = (self.distance - np.asarray(height)) / (rays @ self.normal)
        pts = rays * lam[..., None] - origin
        return np.stack([pts @ e1, pts @ e2], axis=-1)

    def view_polygon(self, margin_px: float, dead_band_px: tuple[int, int, int, int]) -> Polygon:
        """The part of the table seen inside the image, away from the dead bands, table frame."""
        k = self.intrinsics
        top, bottom, left, right = dead_band_px
        x0, x1 = left + margin_px, k.width - 1 - right - margin_px
        y0, y1 = top + margin_px, k.height - 1 - bottom - margin_px
        corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)
        rays = np.stack([(corners[:, 0] - k.cx) / k.fx, (corners[:, 1] - k.cy) / k.fy, np.ones(4)], axis=1)
        return Polygon(self.table_coords(rays))


@dataclass(frozen=True, slots=True)
class Decorations:
    """Thickness added to the unfolded garment (garment frame, metres).

    Attributes
    ----------
    thickness : float
        Cloth thickness of one layer.
    hem_width, hem_extra : float
        Width of the hem band along the outline and its extra thickness.
    trim : (shapely geometry or None, float, float)
        Collar / waistband line, its band width and extra thickness.
    pockets : list of (Polygon, float)
        Pocket or patch outlines and their extra thickness.
    """

    thickness: float
    hem_width: float
    hem_extra: float
    trim: tuple[BaseGeometry | None, float, float]
    pockets: tuple[tuple[Polygon, float], ...]


@dataclass(frozen=True, slots=True)
class SurfaceRaster:
    """The garment's surface on a table-frame raster.

    Attributes
    ----------
    height : (Hr, Wr) float32 array
        Surface height above the table (metres).
    top_piece : (Hr, Wr) int16 array
        Index of the topmost piece in the stack at each cell; -1 = bare table.
    origin : (2,) array
        Table-frame coordinates (metres) of cell (0, 0).
    res : float
        Cell size (metres).
    """

    height: np.ndarray
    top_piece: np.ndarray
    origin: np.ndarray
    res: float

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        return (np.asarray(xy) - self.origin) / self.res


def _polys(geom: BaseGeometry) -> list[Polygon]:
    if isinstance(geom, Polygon):
        return [geom]
    if isinstance(geom, MultiPolygon):
        return list(geom.geoms)
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon)]


def _fill(mask_shape: tuple[int, int], geom: BaseGeometry, to_cells, value: float = 1.0) -> np.ndarray:
    """Rasterise a (multi)polygon with holes; sub-cell precise vertices."""
    out = np.zeros(mask_shape, np.float32)
    shift = 4
    for poly in _polys(geom):
        rings = [np.asarray(poly.exterior.coords)] + [np.asarray(r.coords) for r in poly.interiors]
        pts = [np.round(to_cells(r) * (1 << shift)).astype(np.int32) for r in rings]
        cv2.fillPoly(out, pts[:1], value, lineType=cv2.LINE_8, shift=shift)
        if len(pts) > 1:
            cv2.fillPoly(out, pts[1:], 0.0, lineType=cv2.LINE_8, shift=shift)
    return out


def _thickness_raster(outline: Polygon, deco: Decorations) -> tuple[np.ndarray, np.ndarray]:
    """Cloth thickness of the unfolded garment on its own raster, and that raster's origin."""
    minx, miny, maxx, maxy = outline.bounds
    origin = np.array([minx - 0.02, miny - 0.02])
    shape = (int(np.ceil((maxy - miny + 0.04) / _RES_M)), int(np.ceil((maxx - minx + 0.04) / _RES_M)))

    def cells(p):
        return (p - origin) / _RES_M

    inside = _fill(shape, outline, cells)
    thick = inside * deco.thickness
    if deco.hem_width > 0 and deco.hem_extra > 0:
        dist = cv2.distanceTransform((inside > 0).astype(np.uint8), cv2.DIST_L2, 5) * _RES_M
        thick += ((dist > 0) & (dist < deco.hem_width)) * deco.hem_extra
    line, width, extra = deco.trim
    if line is not None and extra > 0:
        thick += _fill(shape, line.buffer(width / 2).intersection(outline), cells, extra)
    for pocket, extra in deco.pockets:
        thick += _fill(shape, pocket, cells, extra)
        # the stitched border stands a little proud of the patch
        thick += _fill(shape, pocket.exterior.buffer(0.002).intersection(outline), cells, 0.4 * extra)
    return thick.astype(np.float32), origin


def rasterise_surface(
    garment: FoldedGarment,
    outline: Polygon,
    deco: Decorations,
    *,
    fold_bend: list[float],
    fold_bulge: list[tuple[float, float]],
    wrinkles: list[tuple[np.ndarray, float, float]],
    bumps: list[tuple[np.ndarray, float, float]],
) -> SurfaceRaster:
    """Height of the folded garment's surface on a table-frame raster.

    Parameters
    ----------
    garment : FoldedGarment
        The stack, table frame (metres).
    outline : Polygon
        The unfolded garment (garment frame), for the thickness raster.
    deco : Decorations
    fold_bend : list of float
        Per fold, the radius (metres) over which the cloth rounds off at the axis.
    fold_bulge : list of (amplitude, decay)
        Per fold, how far the flap arches above its flat height near the axis (metres).
    wrinkles : list of (points (P, 2), width sigma, amplitude)
        Ridges along table-frame polylines (metres).
    bumps : list of (centre (2,), radius sigma, amplitude)
        Smooth bumps (metres).
    """
    foot = garment.footprint
    minx, miny, maxx, maxy = foot.bounds
    origin = np.array([minx - 0.03, miny - 0.03])
    shape = (int(np.ceil((maxy - miny + 0.06) / _RES_M)), int(np.ceil((maxx - minx + 0.06) / _RES_M)))

    def cells(p):
        return (np.asarray(p) - origin) / _RES_M

    thick0, origin0 = _thickness_raster(outline, deco)
    to_grid = np.array([[1 / _RES_M, 0, -origin[0] / _RES_M], [0, 1 / _RES_M, -origin[1] / _RES_M], [0, 0, 1]])
    from_grid0 = np.array([[_RES_M, 0, origin0[0]], [0, _RES_M, origin0[1]], [0, 0, 1]])
    height = np.zeros(shape, np.float32)
    top = np.full(shape, -1, np.int16)
    for i, piece in enumerate(garment.pieces):
        m = (to_grid @ piece.transform @ from_grid0)[:2]
        warped = cv2.warpAffine(thick0, m, (shape[1], shape[0]), flags=cv2.INTER_LINEAR, borderValue=0.0)
        mask = _fill(shape, piece.shape, cells) > 0
        height[mask] += warped[mask]
        top[mask] = i

    gy, gx = np.mgrid[0 : shape[0], 0 : shape[1]].astype(np.float32)
    px = origin[0] + gx * _RES_M
    py = origin[1] + gy * _RES_M
    on_cloth = top >= 0
    moved = np.array([p.moved_by for p in garment.pieces] + [-2], dtype=np.int16)[top]
    for k, f in enumerate(garment.folds):
        a, b = f.axis
        ab = b - a
        t = np.clip(((px - a[0]) * ab[0] + (py - a[1]) * ab[1]) / (ab @ ab), 0.0, 1.0)
        dist = np.hypot(px - (a[0] + t * ab[0]), py - (a[1] + t * ab[1]))
        amp, decay = fold_bulge[k]
        if amp > 0:
            height += (moved == k) * (amp * np.exp(-dist / decay)).astype(np.float32)
        r = fold_bend[k]
        near = on_cloth & (dist < r)
        height[near] *= np.sqrt(np.clip(1.0 - (1.0 - dist[near] / r) ** 2, 0.0, 1.0)).astype(np.float32)

    relief = np.zeros(shape, np.float32)
    for points, width, amp in wrinkles:
        line = np.zeros(shape, np.float32)
        cv2.polylines(line, [np.round(cells(points) * 16).astype(np.int32)], False, 1.0, thickness=1, lineType=cv2.LINE_AA, shift=4)
        sigma = width / _RES_M
        line = cv2.GaussianBlur(line, (0, 0), sigma) * (np.sqrt(2 * np.pi) * sigma)
        relief += amp * line
    for centre, radius, amp in bumps:
        relief += amp * np.exp(-((px - centre[0]) ** 2 + (py - centre[1]) ** 2) / (2 * radius**2)).astype(np.float32)
    height += relief * on_cloth
    # cloth edges roll off over about half the cloth's thickness
    height = cv2.GaussianBlur(height, (0, 0), max(0.8, 0.5 * deco.thickness / _RES_M))
    return SurfaceRaster(height=height, top_piece=top, origin=origin, res=_RES_M)


def render_depth(surface: SurfaceRaster, camera: Camera, iterations: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free depth (metres) and the top piece index seen at every pixel (-1 = table).

    Each pixel's ray meets the surface where its table-frame coordinates and the height there
    agree; three fixed-point steps put it within a small fraction of a pixel for cloth up to a
    few centimetres high.
    """
    rays = camera.intrinsics.rays()
    n_dot_r = rays @ camera.normal
    h = np.zeros(rays.shape[:2])
    for _ in range(iterations):
        cells = surface.to_cells(camera.table_coords(rays, h)).astype(np.float32)
        h = cv2.remap(surface.height, cells[..., 0], cells[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    depth = (camera.distance - h) / n_dot_r
    top = cv2.remap(surface.top_piece, cells[..., 0], cells[..., 1], cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=-1)
    return depth, top
