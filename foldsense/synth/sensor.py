"""A Kinect-type depth sensor model, matched to the two real frames in ``shared/real``.

What the real frames show (measured by :func:`sensor_statistics`, see the README):

* depth comes from quantised disparity: steps are uniform in inverse depth, about
  2.9·10⁻³ m⁻¹ (2.9 mm at 1 m, 4 mm at 1.2 m), then rounded to whole millimetres;
* about 88 % of horizontally adjacent table pixels read exactly the same value: the noise is
  spatially correlated, not white;
* column banding: the table drops by about 3.5 mm at a few columns and climbs back linearly
  in between (a sawtooth);
* a table that is not quite planar (a smooth warp of a millimetre or two);
* dead bands with no reading along the borders: 12 rows at the top, 15 at the bottom, 10
  columns on the left and about 31 on the right; no missing pixels inside.

Every effect can be switched off or scaled, for robustness sweeps.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import cv2
import numpy as np

from ..types import DepthFrame

__all__ = ["SensorModel", "sensor_statistics"]

_ORIENTATIONS = ("vertical", "horizontal")


@dataclass(frozen=True, slots=True)
class SensorModel:
    """Depth sensor artefacts applied to a noise-free depth image. Lengths in metres.

    Attributes
    ----------
    lateral_blur_px : float
        Gaussian blur of the true depth (pixels): the matching window of a structured-light
        sensor. 0 disables it.
    noise : bool
        Axial noise on/off.
    noise_sigma_m : float
        Axial noise standard deviation at ``noise_reference_m``; grows with depth squared.
    noise_reference_m : float
        Depth at which ``noise_sigma_m`` holds.
    noise_correlation_px : float
        Spatial correlation length of the noise (Gaussian sigma, pixels).
    noise_white_fraction : float
        Share of the noise variance that is uncorrelated from pixel to pixel.
    quantisation : bool
        Disparity quantisation on/off.
    inverse_depth_step : float
        Quantisation step of inverse depth (1/m).
    output_resolution_m : float
        Rounding of the reported depth (the sensor's millimetre integers).
    banding : bool
        Banding on/off.
    band_amplitude_m : float
        Mean depth jump at a band edge at 1 m (scaled with depth squared; ±30 % per edge).
    band_count : tuple of int
        Range (inclusive) of the number of bands across the image.
    band_orientation : {"vertical", "horizontal"}
        "vertical": stripes of constant offset run down the image (the real frames).
    table_warp : bool
        Smooth non-planarity on/off.
    table_warp_m : float
        Amplitude of the warp.
    dead_bands : bool
        Missing border bands on/off.
    dead_band_px : tuple of int
        Widths (top, bottom, left, right) of the border bands, pixels.
    missing_fraction : float
        Fraction of the remaining pixels dropped in random blobs.
    discontinuity_dropout : float
        Probability that a pixel on a depth step of more than 4 mm has no reading (shadow).
    flying_pixels : float
        Probability that a pixel on such a step reads a depth between the two sides.
    """

    lateral_blur_px: float = 0.8
    noise: bool = True
    noise_sigma_m: float = 0.001
    noise_reference_m: float = 0.8
    noise_correlation_px: float = 4.0
    noise_white_fraction: float = 0.02
    quantisation: bool = True
    inverse_depth_step: float = 0.0029
    output_resolution_m: float = 0.001
    banding: bool = True
    band_amplitude_m: float = 0.0026
    band_count: tuple[int, int] = (3, 6)
    band_orientation: str = "vertical"
    table_warp: bool = True
    table_warp_m: float = 0.003
    dead_bands: bool = True
    dead_band_px: tuple[int, int, int, int] = (12, 15, 10, 31)
    missing_fraction: float = 0.0
    discontinuity_dropout: float = 0.0
    flying_pixels: float = 0.0

    def __post_init__(self) -> None:
        if self.band_orientation not in _ORIENTATIONS:
            raise ValueError(f"band_orientation must be one of {_ORIENTATIONS}, got {self.band_orientation!r}")
        for name in ("missing_fraction", "discontinuity_dropout", "flying_pixels", "noise_white_fraction"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {value}")

    @classmethod
    def ideal(cls) -> "SensorModel":
        """A perfect sensor: true depth, every pixel valid."""
        return cls(
            lateral_blur_px=0.0, noise=False, quantisation=False, banding=False,
            table_warp=False, dead_bands=False, output_resolution_m=0.0,
        )

    def scaled(self, factor: float) -> "SensorModel":
        """The same sensor with noise, banding, warp and every missing-pixel rate times ``factor``."""
        return replace(
            self,
            noise_sigma_m=self.noise_sigma_m * factor,
            band_amplitude_m=self.band_amplitude_m * factor,
            table_warp_m=self.table_warp_m * factor,
            missing_fraction=min(1.0, self.missing_fraction * factor),
            discontinuity_dropout=min(1.0, self.discontinuity_dropout * factor),
            flying_pixels=min(1.0, self.flying_pixels * factor),
        )

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def _band_profile(self, shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
        """Banding offsets at 1 m: a sawtooth, as on the real frames.

        On the real pants frame the table drops by ~3.5 mm at three columns (89, 313, 536) and
        climbs back linearly in between: sharp edges of one sign, ramps between them.
        """
        h, w = shape
        length = w if self.band_orientation == "vertical" else h
        n_edges = int(rng.integers(self.band_count[0], self.band_count[1] + 1)) - 1
        period = length / max(n_edges, 1)
        edges = np.sort((np.arange(n_edges) + rng.uniform(0.2, 0.8, n_edges)) * period)
        sign = rng.choice([-1.0, 1.0])
        jumps = sign * self.band_amplitude_m * rng.uniform(0.7, 1.3, n_edges)
        x = np.arange(length, dtype=np.float64)
        profile = np.zeros(length)
        for edge, jump in zip(edges, jumps):
            # a ramp over two or three columns, as the real edges are
            profile += jump * np.clip((x - edge) / 2.5 + 0.5, 0.0, 1.0)
        # climb back linearly between the edges, so the bands add no overall slope
        profile -= np.polyval(np.polyfit(x, profile, 1), x)
        return profile[None, :] if self.band_orientation == "vertical" else profile[:, None]

    def apply(self, depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Turn a noise-free depth image (metres) into what the sensor reports.

        Parameters
        ----------
        depth : (H, W) float array
            True depth in metres, every pixel valid.
        rng : numpy.random.Generator

        Returns
        -------
        (H, W) float32 array
            Measured depth in metres, NaN where the sensor gives no reading.
        """
        z = np.asarray(depth, dtype=np.float64)
        h, w = z.shape
        if self.lateral_blur_px > 0:
            z = cv2.GaussianBlur(z, (0, 0), self.lateral_blur_px, borderType=cv2.BORDER_REPLICATE)
        steps = np.zeros_like(z, dtype=bool)
        if self.discontinuity_dropout > 0 or self.flying_pixels > 0:
            dil = cv2.dilate(z, np.ones((3, 3)))
            ero = cv2.erode(z, np.ones((3, 3)))
            steps = (dil - ero) > 0.004
        out = z.copy()
        if self.table_warp and self.table_warp_m > 0:
            yy, xx = np.mgrid[0:h, 0:w] / max(h, w)
            warp = np.zeros_like(z)
            for _ in range(3):
                kx, ky = rng.uniform(-0.8, 0.8, 2) * np.pi  # smooth, nearly quadratic, as on the real frames
                warp += np.cos(kx * xx + ky * yy + rng.uniform(0, 2 * np.pi))
            out += self.table_warp_m * warp / 3.0 * 1.7
        if self.banding and self.band_amplitude_m > 0:
            out += z * z * self._band_profile(z.shape, rng)
        if self.noise and self.noise_sigma_m > 0:
            white = rng.standard_normal(z.shape)
            if self.noise_correlation_px > 0:
                corr = cv2.GaussianBlur(rng.standard_normal(z.shape), (0, 0), self.noise_correlation_px)
                corr /= corr.std()
            else:
                corr = rng.standard_normal(z.shape)
            field = np.sqrt(self.noise_white_fraction) * white + np.sqrt(1 - self.noise_white_fraction) * corr
            out += field * self.noise_sigma_m * (z / self.noise_reference_m) ** 2
        if self.flying_pixels > 0:
            fly = steps & (rng.random(z.shape) < self.flying_pixels)
            lo = cv2.erode(out, np.ones((3, 3)))
            hi = cv2.dilate(out, np.ones((3, 3)))
            out[fly] = (lo + rng.random(z.shape) * (hi - lo))[fly]
        if self.quantisation and self.inverse_depth_step > 0:
            out = 1.0 / (np.round(1.0 / (out * self.inverse_depth_step)) * self.inverse_depth_step)
        if self.output_resolution_m > 0:
            out = np.round(out / self.output_resolution_m) * self.output_resolution_m

        missing = np.zeros_like(z, dtype=bool)
        if self.dead_bands:
            top, bottom, left, right = self.dead_band_px
            rows = np.arange(h)[:, None]
            cols = np.arange(w)[None, :]
            ragged_l = left + rng.integers(-1, 2, (h, 1))
            ragged_r = right + rng.integers(-1, 2, (h, 1))
            missing |= (rows < top) | (rows >= h - bottom) | (cols < ragged_l) | (cols >= w - ragged_r)
        if self.missing_fraction > 0:
            blobs = cv2.GaussianBlur(rng.standard_normal(z.shape), (0, 0), 4.0)
            missing |= blobs > np.quantile(blobs, 1.0 - self.missing_fraction)
        if self.discontinuity_dropout > 0:
            missing |= steps & (rng.random(z.shape) < self.discontinuity_dropout)
        out = out.astype(np.float32)
        out[missing] = np.nan
        return out


def sensor_statistics(frame: DepthFrame) -> dict[str, float]:
    """Noise statistics of a frame's table region, to compare a real sensor with the model.

    Parameters
    ----------
    frame : DepthFrame
        The output of :func:`foldsense.prepare_depth` on the frame.

    Returns
    -------
    dict
        ``missing_fraction``; ``inner_missing_fraction`` (inside the border dead bands);
        ``step_inverse_m`` (median gap between distinct depth values, in inverse depth, 1/m);
        ``same_neighbour_fraction`` (horizontally adjacent table pixels with equal depth);
        ``neighbour_diff_mm`` (std of horizontal differences / √2); ``table_sigma_mm`` (robust
        std of the height above the fitted plane, before artefact removal);
        ``table_sigma_clean_mm`` (after it); ``column_range_mm`` and ``row_range_mm`` (5–95 %
        range of per-column and per-row median table height, before artefact removal).
    """
    depth = frame.depth
    valid = frame.valid
    grown = cv2.dilate(frame.garment_mask.astype(np.uint8), np.ones((15, 15), np.uint8)).astype(bool)
    table = valid & ~grown
    raw = frame.table.height(depth, frame.intrinsics)
    rows = np.flatnonzero(valid.mean(axis=1) > 0.5)
    cols = np.flatnonzero(valid.mean(axis=0) > 0.5)
    inner = valid[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    values = np.unique(np.round(depth[valid] * 1000.0)) / 1000.0
    pair = table[:, 1:] & table[:, :-1]
    diff = (depth[:, 1:] - depth[:, :-1])[pair]

    def line_range(arr: np.ndarray) -> float:
        med = [np.median(line[m]) for line, m in zip(arr, table if arr.shape == table.shape else table.T) if m.sum() > 20]
        return float(np.ptp(np.percentile(med, [5, 95])) * 1000.0) if med else float("nan")

    def robust(v: np.ndarray) -> float:
        return float(1.4826 * np.median(np.abs(v - np.median(v))) * 1000.0)

    return {
        "missing_fraction": float(1.0 - valid.mean()),
        "inner_missing_fraction": float(1.0 - inner.mean()),
        "step_inverse_m": float(np.median(-np.diff(1.0 / values))) if values.size > 2 else float("nan"),
        "same_neighbour_fraction": float(np.mean(np.abs(diff) < 1e-6)),
        "neighbour_diff_mm": float(diff.std() / np.sqrt(2) * 1000.0),
        "table_sigma_mm": robust(raw[table]),
        "table_sigma_clean_mm": robust(frame.height[table]),
        "column_range_mm": line_range(raw.T),
        "row_range_mm": line_range(raw),
    }
