"""Small frozen value types shared by the pipeline stages.

Conventions used throughout foldsense:

* pixel coordinates are ``(x, y) = (column, row)``, as in OpenCV; arrays indexed ``[row, col]``;
* depth is the z coordinate in the camera frame, in metres;
* "height" is the distance above the table plane along its normal, in metres, positive towards
  the camera.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from .errors import IntrinsicsError

__all__ = ["Label", "Intrinsics", "KINECT", "TablePlane", "DepthFrame", "readonly"]


def readonly(array: np.ndarray) -> np.ndarray:
    """Return ``array`` with its write flag cleared (a view, no copy)."""
    view = np.asarray(array).view()
    view.flags.writeable = False
    return view


class Label(enum.IntEnum):
    """What a detected edge is, in the paper's words."""

    AXIS = 0
    UPPER = 1
    LOWER = 2
    NOISE = 3

    def __str__(self) -> str:  # "axis", "upper", ...
        return self.name.lower()


@dataclass(frozen=True, slots=True)
class Intrinsics:
    """Pinhole camera intrinsics, in pixels.

    Attributes
    ----------
    fx, fy : float
        Focal lengths (pixels).
    cx, cy : float
        Principal point (pixels, x = column, y = row).
    width, height : int
        Image size (pixels).
    """

    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5
    width: int = 640
    height: int = 480

    def __post_init__(self) -> None:
        if not all(np.isfinite(v) and v > 0 for v in (self.fx, self.fy)):
            raise IntrinsicsError(f"focal lengths must be positive and finite (pixels), got fx={self.fx}, fy={self.fy}")
        if not (np.isfinite(self.cx) and np.isfinite(self.cy)):
            raise IntrinsicsError(f"the principal point must be finite (pixels), got cx={self.cx}, cy={self.cy}")
        if not (self.width >= 1 and self.height >= 1):
            raise IntrinsicsError(f"the image size must be at least 1x1 pixels, got {self.width}x{self.height}")

    def rays(self) -> np.ndarray:
        """Viewing rays ``((x - cx) / fx, (y - cy) / fy, 1)`` of every pixel, shape (H, W, 3)."""
        y, x = np.mgrid[0 : self.height, 0 : self.width].astype(np.float64)
        return np.stack([(x - self.cx) / self.fx, (y - self.cy) / self.fy, np.ones_like(x)], axis=-1)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Project camera-frame points (..., 3) in metres to pixels (..., 2) as (x, y)."""
        points = np.asarray(points, dtype=np.float64)
        z = points[..., 2]
        return np.stack(
            [self.fx * points[..., 0] / z + self.cx, self.fy * points[..., 1] / z + self.cy], axis=-1
        )


KINECT = Intrinsics()
"""The default camera: a Kinect-type 640×480 sensor with fx = fy = 525 px."""


@dataclass(frozen=True, slots=True)
class TablePlane:
    """The table plane, as inverse depth linear in the pixel coordinates.

    For a pinhole camera every plane satisfies exactly ``1 / z(x, y) = a·x + b·y + c``, so the
    plane can be fitted and evaluated without knowing the intrinsics; with them it becomes the
    metric plane ``n · X = d`` (``n`` the unit normal pointing away from the camera, ``d`` the
    camera's distance to the table in metres).

    Attributes
    ----------
    a, b, c : float
        Inverse-depth coefficients (1/m per pixel, 1/m per pixel, 1/m).
    """

    a: float
    b: float
    c: float

    def depth(self, shape: tuple[int, int]) -> np.ndarray:
        """Depth of the table (metres) at every pixel of an image of ``shape`` (H, W)."""
        return 1.0 / self.inverse_depth(shape)

    def inverse_depth(self, shape: tuple[int, int]) -> np.ndarray:
        """Inverse depth of the table (1/m) at every pixel of an image of ``shape`` (H, W)."""
        x = np.arange(shape[1], dtype=np.float64)[None, :]
        y = np.arange(shape[0], dtype=np.float64)[:, None]
        return (self.a * x + self.c) + self.b * y

    def height(self, depth: np.ndarray, intrinsics: Intrinsics = KINECT) -> np.ndarray:
        """Height above the plane (metres, along its normal, positive towards the camera).

        Exact for a pinhole camera: a point at depth z seen where the table is at depth z_t lies
        ``d·(1 - z/z_t)`` above it, d the camera's distance to the table.
        """
        _, distance = self.normal_distance(intrinsics)
        return distance * (1.0 - depth * self.inverse_depth(depth.shape))

    def normal_distance(self, intrinsics: Intrinsics = KINECT) -> tuple[np.ndarray, float]:
        """Unit normal ``n`` (camera frame, away from the camera) and distance ``d`` (metres)."""
        n_over_d = np.array(
            [
                self.a * intrinsics.fx,
                self.b * intrinsics.fy,
                self.c + self.a * intrinsics.cx + self.b * intrinsics.cy,
            ]
        )
        inv_d = float(np.linalg.norm(n_over_d))
        return n_over_d / inv_d, 1.0 / inv_d

    def tilt_deg(self, intrinsics: Intrinsics = KINECT) -> float:
        """Angle between the optical axis and the table normal, in degrees."""
        n, _ = self.normal_distance(intrinsics)
        return float(np.degrees(np.arccos(np.clip(abs(n[2]), 0.0, 1.0))))

    @classmethod
    def from_normal_distance(
        cls, normal: np.ndarray, distance: float, intrinsics: Intrinsics = KINECT
    ) -> "TablePlane":
        """The plane ``n · X = d`` (metres, camera frame) in inverse-depth form."""
        n = np.asarray(normal, dtype=np.float64)
        n = n / np.linalg.norm(n)
        a = n[0] / (intrinsics.fx * distance)
        b = n[1] / (intrinsics.fy * distance)
        c = n[2] / distance - a * intrinsics.cx - b * intrinsics.cy
        return cls(float(a), float(b), float(c))


@dataclass(frozen=True, slots=True)
class DepthFrame:
    """A validated depth image with its table plane, height map and garment mask.

    Attributes
    ----------
    depth : (H, W) float32 array
        Depth in metres; NaN where the sensor gave no reading.
    valid : (H, W) bool array
        Pixels with a reading.
    table : TablePlane
        The fitted table plane.
    height : (H, W) float32 array
        Height above the table (metres, positive towards the camera) after the sensor's
        structured artefacts (banding, table warp) were removed; NaN where ``depth`` is.
    noise_sigma : float
        Robust standard deviation of the table's height residual (metres).
    garment_mask : (H, W) bool array
        The garment: the largest connected region standing above the table.
    intrinsics : Intrinsics
        The camera used to turn inverse depth into metric height.
    second_reading : bool
        The mask and heights are the depth stage's second reading of the frame, from the lower
        first-mask thresholds (:class:`~foldsense.depth.DepthParams`' ``retry_*``), which left
        the flatter table.
    grown_reading : bool
        The mask was grown on the flattened map and the table's bands and warp taken out again
        around it (the third reading, :class:`~foldsense.depth.DepthParams`' ``grow_*``): thin
        cloth the earlier masks missed, which the warp had taken in.
    """

    depth: np.ndarray
    valid: np.ndarray
    table: TablePlane
    height: np.ndarray
    noise_sigma: float
    garment_mask: np.ndarray
    intrinsics: Intrinsics = KINECT
    second_reading: bool = False
    grown_reading: bool = False

    @property
    def shape(self) -> tuple[int, int]:
        return self.depth.shape  # type: ignore[return-value]

    @property
    def max_dx(self) -> float:
        """The garment's horizontal extent in pixels (the paper's ``max_dx``)."""
        cols = np.flatnonzero(self.garment_mask.any(axis=0))
        return float(cols[-1] - cols[0] + 1) if cols.size else 0.0

    def __repr__(self) -> str:
        h, w = self.shape
        return (
            f"DepthFrame({w}x{h}, valid={self.valid.mean():.0%}, garment={self.garment_mask.mean():.1%}, "
            f"tilt={self.table.tilt_deg(self.intrinsics):.1f}°, noise={self.noise_sigma * 1e3:.2f} mm)"
        )
