"""Depth input: validation and loading, the table plane, height above the table, the garment mask.

This is the first stage of the pipeline (``depth → edges → junctions → …``). It accepts what a
depth sensor or a file gives and returns a :class:`~foldsense.types.DepthFrame`: depth in metres,
the fitted table plane, the height map with the sensor's structured artefacts removed, and the
garment mask.

The table plane is fitted in inverse depth, where every plane is exactly linear in the pixel
coordinates, by RANSAC whose score penalises points *below* a hypothesis: nothing lies under
the table, so a garment that covers most of the view cannot win over the table. The fit is
refined by least squares with an asymmetric window (the garment only ever lies above). Real
Kinect-type frames add column banding of a few millimetres and a slightly warped table; with
``DepthParams.remove_bands`` and ``remove_warp`` the band offsets (jumps between adjacent columns, or rows,
that run across the whole image) and a robust quadratic surface through the table pixels are
subtracted from the height map before the garment is segmented by hysteresis thresholding at
multiples of the measured noise. A mask that reaches the image's border is segmented again with
the low threshold at the table's upper tail before the frame is refused: with the camera square
to the table the sensor's quantisation levels lie on it in patches that a threshold from the
noise alone lets the garment's region run over.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np
from scipy import ndimage

from .errors import (
    DepthBinningError,
    DepthDtypeError,
    DepthFileError,
    DepthShapeError,
    DepthValueError,
    EmptyDepthError,
    GarmentMaskError,
    GarmentTouchesBorderError,
    NoGarmentError,
    NoValidDepthError,
)
from .raster import blocks, column_trimmed_mean, fill_holes, grown_box, median, square_of_disk, thinned_at
from .types import KINECT, DepthFrame, Intrinsics, TablePlane, readonly

__all__ = [
    "DepthParams",
    "as_depth_metres",
    "bin_depth",
    "bin_mask",
    "load_depth",
    "load_mask",
    "fit_table_plane",
    "prepare_depth",
    "DEPTH_SCALE_MM",
    "DEPTH_SCALE_TUM",
    "BAND_ORIENTATIONS",
]

logger = logging.getLogger(__name__)

DEPTH_SCALE_MM = 1000.0
"""Integer depth units per metre for millimetre images (Kinect, RealSense, CloPeMa)."""
DEPTH_SCALE_TUM = 5000.0
"""Integer depth units per metre in the TUM RGB-D benchmark's PNG files."""

_MIN_SIDE_PX = 16
_MAX_PLAUSIBLE_DEPTH_M = 20.0


@dataclass(frozen=True, slots=True)
class DepthParams:
    """Knobs of the depth stage. Lengths in metres, sizes in pixels.

    Attributes
    ----------
    min_valid_fraction : float
        Fewer valid readings than this fraction of the image is :class:`NoValidDepthError`.
    ransac_iterations : int
        Plane hypotheses drawn by RANSAC.
    ransac_threshold_m : float
        Inlier band of a plane hypothesis (metres). Narrower than the thinnest cloth layer
        stands above the table, so that a plane half-way between table and cloth cannot count
        both as inliers.
    ransac_below_penalty : float
        Score penalty per point lying below a hypothesis by more than the threshold: nothing
        lies under the table, so the lowest well-supported plane wins.
    off_table_m : float
        Readings lying more than this far below the table plane (metres) are not the table but
        what lies past its edge (the floor, where the table does not fill the view): they count
        neither for nor against a plane hypothesis, and after the fit they are treated as
        missing readings. Far above a real table's warp (its frames reach 14 mm under their
        plane) and far below any floor (tens of centimetres).
    remove_bands : bool
        Subtract the sensor's banding (column, or row, offsets).
    remove_warp : bool
        Subtract a robust quadratic table warp.
    band_orientation : {"vertical", "horizontal", "both", "none"}
        Direction of the sensor's bands ("vertical": stripes running down the image, as on the
        real Kinect-type frames), or none.
    band_jump_steps : float
        ... and at least this many quantisation steps of the sensor at the frame's depth: a
        steeply tilted table's steps leave partial jumps in the columns' differences.
    quantisation_step : float
        The sensor's inverse-depth quantisation step (1/m): 2.9e-3 on the real frames, so a
        depth step is ``q·z²`` (2.9 mm at 1 m).
    band_jump_m : float
        Smallest offset between adjacent sensor bands that is removed (metres). The synthetic
        sensor's bands jump by 2.6 mm · z² (±30 %), 1.3–2.4 mm at 0.7–1 m; the real frames' by
        ~3.5 mm. At 1 mm (with 0.4 steps) the real frames' three jumps are found and nothing
        else; at 0.7 mm (0.25 steps) a spurious jump of the other sign appears on one of them.
    smoothing_sigma_px : float
        Gaussian smoothing of the height map before thresholding (pixels); wide enough to
        average out the quantisation sawtooth a tilted table makes (a period of ~8 px on the
        real frames), since thin layers stand only one quantisation step above the table.
    rim_sigma_px : float
        Lighter smoothing used to place the outline on the region's rim (pixels).
    k_high, k_low : float
        Hysteresis thresholds in units of the smoothed table noise: a garment region must
        contain a pixel higher than ``k_high·σ`` and extends over pixels higher than ``k_low·σ``.
    retry_k_high, retry_k_low, retry_area_ratio : float
        The second reading of a frame: where the first mask found with ``retry_k_high`` and
        ``retry_k_low`` (instead of ``k_high``, ``k_low``) is over ``retry_area_ratio`` times the
        size of the first mask found with the defaults, the table is flattened around each, and
        the reading leaving the flatter table (the lower robust sigma of its heights) is kept.
        Chosen on training seeds (mask IoU ≥ 0.8 with the true garment, one-fold 440,000–440,149 /
        unfolded 425,000–425,149): the first reading alone 136 / 109 of 150, with the second 138 /
        119, none worse by more than 0.05; it runs on 10 / 27 % of those frames and is kept on 9 /
        25. In a replica of the stage (without the border retry; the first reading 135 / 109),
        always taking the lower thresholds instead gave 136 / 119 with 7 / 1 frames worse.
    grow_passes, grow_min_px, grow_min_fraction, grow_noise_drop : int, int, float, float
        The third reading: the garment grown on the flattened map. Where the table's warp took in
        thin cloth the masks missed (its fit leans on the single layer, which then stands half
        as high and under the thresholds), the mask found with the ``retry_*`` thresholds on the
        flattened map reaches past the mask (by ``grow_min_px`` and ``grow_min_fraction`` of it,
        beyond the smoothing's reach). The warp left around both is then taken out by one more
        quadratic fit and the mask found again, up to ``grow_passes`` times while it grows by as
        much, the table's noise does not rise (by 1 %) and the mask stays clear of the border
        (``max_border_contact``); the growth that left the quietest table is read in full (bands,
        warp and mask) and kept if that table is ``grow_noise_drop`` quieter than the reading's
        before. Chosen on training seeds (mask IoU with the true garment; one fold
        416,000–416,149 and 440,000–440,149, unfolded 425,000–425,149, two folds
        411,000–411,149): IoU ≥ 0.8 in 143 / 145 / 127 / 147 → 145 / 145 / 130 / 147 masks; the
        third reading was kept on five frames of the 600, each a rescue (IoU 0.05–0.40 → 0.83–0.97,
        1.8–2.4 mm cloth, tables 7–25 % quieter), and changed no other; +1.7 ms a frame in the
        median (the gate's quarter-resolution mask; a full reading per pass cost +8 ms). In that
        first form, without the border check two table blobs by the border were taken (IoU 0.97
        → 0.70 and 0.74 → 0.61), and growing as long as the noise fell instead of keeping the
        quietest made 4 / 6 masks worse on the first two sets. At a 2.5 % drop one more synthetic
        mask gained (0.90 → 0.93), but the real pants frame (``cloD00023.png``, its table 4.7–5.2 %
        quieter) grew by 38 % into the table between its legs, 6 % of the mask outside the
        hand-drawn hull: the 6 % drop keeps it out.
    warp_refit_fraction : float
        The table's warp is fitted again around the garment found on the flattened map where
        that garment (grown by 4 px) covers more than this fraction of the table pixels the
        first fit used. Fitting once, then again only so, instead of always twice with a
        half-resolution mask between: the depth stage 4.7 ms faster per frame, the masks on 135
        training frames (405,000–, 406,000–, 407,000–, 408,000–, 477,000–, 478,240–) median IoU
        0.9996 with the two-fit masks', against the truth mean 0.8521 → 0.8533 (never fitting
        again: 0.8508, three masks fewer at IoU ≥ 0.8; the refit runs where the first mask missed
        thin cloth, 1–11 % of its table).
    edge_fraction : float
        A garment pixel must also reach this fraction of the highest smoothed height within
        about two smoothing sigmas (a square of that disk's area), which undoes the swelling of
        the region around thick cloth.
    min_high_m, min_low_m : float
        Floors of the two thresholds (metres), for noise-free input.
    min_garment_area_px : int
        A region smaller than this is not a garment: the smallest garment the generator draws
        (0.25 m, folded twice) covers ~2,200 px at 1.3 m, while pure sensor noise raises
        blobs of up to ~950 px on an empty table.
    max_border_contact : float
        Fraction of the garment's outline allowed to run along the image border or the
        sensor's dead band; more means the outline is cut (:class:`GarmentTouchesBorderError`).
        A real frame whose sleeve grazes the dead band for a few pixels is still analysed.
    """

    min_valid_fraction: float = 0.05
    ransac_iterations: int = 256
    ransac_threshold_m: float = 0.003
    ransac_below_penalty: float = 3.0
    off_table_m: float = 0.05
    remove_bands: bool = True
    remove_warp: bool = True
    band_jump_m: float = 0.001
    band_jump_steps: float = 0.4
    quantisation_step: float = 0.0029
    band_orientation: str = "vertical"
    smoothing_sigma_px: float = 4.0
    rim_sigma_px: float = 4.0
    k_high: float = 3.5
    k_low: float = 2.0
    retry_k_high: float = 2.0
    retry_k_low: float = 1.0
    retry_area_ratio: float = 2.0
    grow_passes: int = 4
    grow_min_px: int = 500
    grow_min_fraction: float = 0.03
    grow_noise_drop: float = 0.06
    warp_refit_fraction: float = 0.01
    edge_fraction: float = 0.5
    min_high_m: float = 0.002
    min_low_m: float = 0.0008
    min_garment_area_px: int = 1500
    max_border_contact: float = 0.05

    def __post_init__(self) -> None:
        if self.band_orientation not in BAND_ORIENTATIONS:
            raise ValueError(f"band_orientation must be one of {BAND_ORIENTATIONS}, got {self.band_orientation!r}")


BAND_ORIENTATIONS = ("vertical", "horizontal", "both", "none")


def as_depth_metres(depth: np.ndarray, /, *, depth_scale: float = DEPTH_SCALE_MM) -> np.ndarray:
    """Validate a depth image and convert it to float32 metres with NaN for missing readings.

    Parameters
    ----------
    depth : (H, W) array
        Float depth in metres (0, NaN or ±inf = no reading), or integer depth in sensor units
        (``depth_scale`` units per metre; 0 = no reading), e.g. uint16 millimetres.
    depth_scale : float
        Units per metre of integer input: 1000 for millimetres, 5000 for TUM-style PNGs.

    Returns
    -------
    (H, W) float32 array
        Depth in metres, NaN where there is no reading. Always a new array.

    Raises
    ------
    DepthDtypeError, DepthShapeError, EmptyDepthError, DepthValueError, NoValidDepthError
    """
    return _metres_and_median(depth, depth_scale)[0]


def bin_depth(
    depth: np.ndarray,
    factor: int,
    /,
    *,
    intrinsics: Intrinsics = KINECT,
    depth_scale: float = DEPTH_SCALE_MM,
    min_valid_share: float = 0.5,
) -> tuple[np.ndarray, Intrinsics]:
    """A depth image binned ``factor`` × ``factor``, with the camera that sees it.

    The pipeline's pixel thresholds are the paper's, set for a 640×480 Kinect: a frame of twice
    that size loses flaps (``benchmarks/resolution_sweep.py``), so :func:`foldsense.analyze` bins a
    frame at least 960 px wide by itself (its ``working_width_px``) and maps its results back;
    this is that step on its own, for a caller who wants the binned frame. Each output pixel is the
    mean of the readings in its block; a block with fewer than ``min_valid_share`` of its pixels
    read is missing (NaN). Rows and columns past the last whole block are dropped. A pixel (x, y)
    of the binned image is ((x + 0.5)·factor − 0.5, (y + 0.5)·factor − 0.5) of the input, and a
    mask on the binned grid maps back by ``np.repeat`` along both axes (padded with the rows and
    columns dropped).

    Parameters
    ----------
    depth : (H, W) array
        Float metres (0 or NaN = no reading) or integer sensor units (see :func:`as_depth_metres`).
    factor : int
        Block side (pixels), at least 1.
    intrinsics : Intrinsics
        The camera of ``depth``.
    depth_scale : float
        Integer units per metre.
    min_valid_share : float
        Share of a block's pixels that must hold a reading, in (0, 1].

    Returns
    -------
    depth : (H // factor, W // factor) float32
        Metres, NaN = no reading.
    intrinsics : Intrinsics
        ``fx`` and ``fy`` divided by ``factor``, the principal point moved to the binned grid.

    Raises
    ------
    DepthBinningError
        ``factor`` not a positive integer, ``min_valid_share`` outside (0, 1], or blocks larger
        than the image allows.
    DepthDtypeError, DepthShapeError, EmptyDepthError, DepthValueError, NoValidDepthError
        Bad depth input (see :func:`as_depth_metres`).
    """
    f = _binning_factor(factor)
    if not 0.0 < min_valid_share <= 1.0:
        raise DepthBinningError(f"min_valid_share must lie in (0, 1], got {min_valid_share}")
    metres = as_depth_metres(depth, depth_scale=depth_scale)
    rows, cols = metres.shape[0] // f, metres.shape[1] // f
    if min(rows, cols) < _MIN_SIDE_PX:
        raise DepthBinningError(f"binning {metres.shape} by {f} leaves {rows} x {cols} px: both sides must be >= {_MIN_SIDE_PX} px")
    block = blocks(metres, f)
    valid = np.isfinite(block)
    count = valid.sum(axis=(1, 3))
    total = np.where(valid, block, np.float32(0.0)).sum(axis=(1, 3), dtype=np.float64)
    binned = np.full((rows, cols), np.nan, np.float32)
    enough = count >= min_valid_share * f * f
    binned[enough] = (total[enough] / count[enough]).astype(np.float32)
    camera = replace(intrinsics, fx=intrinsics.fx / f, fy=intrinsics.fy / f, cx=(intrinsics.cx + 0.5) / f - 0.5,
                     cy=(intrinsics.cy + 0.5) / f - 0.5, width=cols, height=rows)
    return binned, camera


def bin_mask(mask: np.ndarray, factor: int, /, *, shape: tuple[int, int] | None = None) -> np.ndarray:
    """A garment mask on the grid :func:`bin_depth` bins its depth image onto: a block is garment
    where at least half its pixels are.

    Parameters
    ----------
    mask : (H, W) bool or integer array
        Non-zero = garment.
    factor : int
        Block side (pixels), at least 1.
    shape : (H, W), optional
        The depth image's shape, which the mask must have.

    Returns
    -------
    (H // factor, W // factor) bool

    Raises
    ------
    GarmentMaskError
        Not a 2-D boolean or integer image (of ``shape``, when given).
    DepthBinningError
        ``factor`` not a positive integer.
    """
    arr = np.asarray(mask)
    if arr.ndim != 2 or (shape is not None and arr.shape != tuple(shape)):
        raise GarmentMaskError(f"the garment mask has shape {arr.shape}, the depth image {tuple(shape or ())}: they must match")
    garment = _as_mask(arr, "the garment mask")
    return blocks(garment, _binning_factor(factor)).mean(axis=(1, 3)) >= 0.5


def _binning_factor(factor) -> int:
    """``factor`` as a block side for :func:`bin_depth` and :func:`bin_mask`: a positive int."""
    if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise DepthBinningError(f"factor must be a positive int (pixels), got {factor!r}")
    return int(factor)


def _metres_and_median(depth: np.ndarray, depth_scale: float) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`as_depth_metres`, with its valid-pixel mask and the median depth of a sample of them."""
    arr = np.asarray(depth)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise DepthDtypeError(
            f"depth must have an integer (e.g. uint16 millimetres) or floating (metres) dtype, got {arr.dtype}"
        )
    if arr.size == 0:
        raise EmptyDepthError(f"depth image is empty (shape {arr.shape})")
    if arr.ndim != 2:
        raise DepthShapeError(f"depth must be a 2-D (H, W) image, got {arr.ndim}-D shape {arr.shape}")
    if min(arr.shape) < _MIN_SIDE_PX:
        raise DepthShapeError(f"depth image {arr.shape} is too small: both sides must be >= {_MIN_SIDE_PX} px")
    if not depth_scale > 0:
        raise DepthValueError(f"depth_scale must be positive, got {depth_scale}")

    if np.issubdtype(arr.dtype, np.integer):
        if arr.min() < 0:
            raise DepthValueError("integer depth must not be negative (0 means no reading)")
        metres = arr.astype(np.float32) / np.float32(depth_scale)
        metres[arr == 0] = np.nan
    else:
        metres = arr.astype(np.float32, copy=True)
        metres[~np.isfinite(metres) | (metres == 0)] = np.nan
        if np.nanmin(metres, initial=np.inf) < 0:
            raise DepthValueError("float depth must not be negative (0 or NaN means no reading)")

    valid = np.isfinite(metres)
    n_valid = int(np.count_nonzero(valid))
    if n_valid == 0:
        raise NoValidDepthError("depth image has no valid reading (all 0, NaN or inf)")
    median_m = float(median(thinned_at(metres, valid)))  # a plausibility check: a sample will do
    if median_m > _MAX_PLAUSIBLE_DEPTH_M:
        hint = " (float input is read as metres: pass uint16 millimetres or divide by 1000)" if arr.dtype.kind == "f" else ""
        raise DepthValueError(f"median depth {median_m:.1f} m is implausible for a table-top scene{hint}")
    return metres, valid, median_m


def _read_array(path: Path, error: type, what: str, key: str | None = None) -> np.ndarray:
    """The array in a ``.npy``, ``.npz`` (array ``key``, if ``key`` is given) or ``.png`` file
    (read unchanged); ``error`` names what is wrong with a missing or unreadable file."""
    if not path.is_file():
        raise error(f"no {what} file at {path}")
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return np.load(path, allow_pickle=False)
    if suffix == ".npz" and key is not None:
        with np.load(path, allow_pickle=False) as archive:
            if key not in archive:
                raise error(f"{path.name} has no array {key!r} (it has {sorted(archive.files)})")
            return archive[key]
    if suffix == ".png":
        data = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if data is None:
            raise error(f"{path.name} is not a readable PNG image")
        return data
    kinds = ".npy, .npz or .png" if key is not None else ".npy or .png"
    raise error(f"unknown {what} file type {suffix!r}: expected {kinds}")


def load_depth(path: str | Path, /, *, depth_scale: float = DEPTH_SCALE_MM, key: str = "depth") -> np.ndarray:
    """Read a depth image from ``.npy``, ``.npz`` (array ``key``) or 16-bit ``.png``.

    Parameters
    ----------
    path : str or Path
        The file. Its suffix chooses the reader.
    depth_scale : float
        Units per metre of integer data (PNG or integer arrays): 1000 for millimetres (default),
        5000 for TUM-style PNGs. Float arrays are taken as metres.
    key : str
        The array inside an ``.npz`` archive.

    Returns
    -------
    (H, W) float32 array
        Depth in metres, NaN where there is no reading (see :func:`as_depth_metres`).

    Raises
    ------
    DepthFileError
        The file is missing, of an unknown type, lacks ``key``, or is not a single-channel image.
    """
    path = Path(path)
    data = _read_array(path, DepthFileError, "depth", key)
    if path.suffix.lower() == ".png" and (data.ndim != 2 or data.dtype != np.uint16):
        raise DepthFileError(
            f"{path.name} must be a single-channel 16-bit PNG, got {data.dtype} with shape {data.shape}"
        )
    return as_depth_metres(data, depth_scale=depth_scale)


def load_mask(path: str | Path, /) -> np.ndarray:
    """Read a garment mask from ``.npy`` (bool or integer) or a single-channel ``.png`` (8 or 16
    bit): non-zero = garment.

    Raises
    ------
    GarmentMaskError
        The file is missing, of an unknown type, unreadable, not one channel, or not boolean or integer.
    """
    path = Path(path)
    data = _read_array(path, GarmentMaskError, "mask")
    if data.ndim != 2:
        raise GarmentMaskError(f"{path.name} must be a single-channel image, got shape {data.shape}")
    return _as_mask(data, path.name)


def _plane_samples(depth: np.ndarray, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (n, 3) as (x, y, 1) and depths (n,) of valid pixels on a grid."""
    sub = depth[::stride, ::stride]
    ys, xs = np.nonzero(np.isfinite(sub) & (sub > 0))
    coords = np.stack([xs * stride, ys * stride, np.ones_like(xs)], axis=1).astype(np.float64)
    return coords, sub[ys, xs].astype(np.float64)


def fit_table_plane(
    depth: np.ndarray,
    /,
    *,
    params: DepthParams = DepthParams(),
    rng: np.random.Generator | int | None = 0,
) -> TablePlane:
    """Fit the table plane to a depth image in metres (NaN = missing).

    RANSAC over inverse depth (exactly linear in the pixel coordinates for any plane), scoring
    each hypothesis by its inliers minus a penalty for points lying below it, then least-squares
    refinement over an asymmetric window: points above the plane (the garment) are cut at
    2σ, points below at 3σ.

    Parameters
    ----------
    depth : (H, W) float array
        Depth in metres, NaN (or 0) where missing (the output of :func:`as_depth_metres`).
    params : DepthParams
        ``ransac_iterations``, ``ransac_threshold_m``, ``ransac_below_penalty`` and
        ``off_table_m`` are used.
    rng : Generator, int or None
        Randomness of the RANSAC draws.

    Returns
    -------
    TablePlane
    """
    rng = np.random.default_rng(rng)
    coords, z = _plane_samples(depth, stride=8)
    if z.size < 3:
        raise NoValidDepthError("too few valid pixels to fit the table plane")
    inv_z = 1.0 / z
    score_idx = rng.choice(z.size, size=min(z.size, 1500), replace=False)
    c_s, z_s = coords[score_idx], z[score_idx]

    triples = rng.integers(0, z.size, size=(params.ransac_iterations, 3))
    a_mat = coords[triples]  # (K, 3, 3)
    ok = np.abs(np.linalg.det(a_mat)) > 1e-6
    planes = np.linalg.solve(a_mat[ok], inv_z[triples[ok]][..., None])[..., 0]  # (K, 3)
    t = params.ransac_threshold_m
    # |1/(c·plane) - z| < t, read in inverse depth without dividing the (n, K) table: with
    # z > t (a table a few metres away at most), 1/(z + t) < c·plane < 1/(z - t); a point
    # lies below the plane by more than t where c·plane > 1/(z - t) or the plane passes
    # behind the camera there (c·plane < 0)
    inverse = c_s @ planes.T  # (n, K) inverse depths of the planes at the scored points

    def below_by(d: float) -> np.ndarray:  # (n, 1): the plane's inverse depth above which a point lies d under it
        with np.errstate(divide="ignore"):
            return np.where(z_s > d, 1.0 / np.maximum(z_s - d, 0.0), np.inf)[:, None]

    far_end = below_by(t)
    near_end = (1.0 / (z_s + t))[:, None]
    inliers = np.count_nonzero((inverse > near_end) & (inverse < far_end), axis=0)
    # ... but a point more than ``off_table_m`` below is past the table's edge, not under it
    below = np.count_nonzero(((inverse > far_end) & (inverse < below_by(params.off_table_m))) | (inverse < 0.0), axis=0)
    best = planes[np.argmax(inliers - params.ransac_below_penalty * below)]

    sigma = t / 2
    # columns scaled to ≤ 1 (coordinates are never negative): the normal equations are safe
    col = np.maximum(np.array([coords[:, 0].max(), coords[:, 1].max(), 1.0]), 1.0)
    scaled = coords / col
    resid = 1.0 / (coords @ best) - z
    for _ in range(6):
        keep = (resid > -3 * sigma) & (resid < 2 * sigma)
        a = np.compress(keep, scaled, axis=0)  # the rows scaled[keep], 5x faster
        previous, best = best, np.linalg.solve(a.T @ a, a.T @ inv_z[keep]) / col
        resid = 1.0 / (coords @ best) - z
        below_half = -resid[(resid < 0) & (resid > -3 * sigma)]
        previous_sigma = sigma
        if below_half.size > 10:
            sigma = max(1.4826 * float(median(below_half)), 1e-4)
        if sigma == previous_sigma and np.allclose(best, previous, rtol=1e-12, atol=0.0):
            break  # the same window again: the same plane
    return TablePlane(float(best[0]), float(best[1]), float(best[2]))


def _smooth(values: np.ndarray, sigma_px: float) -> np.ndarray:
    """Gaussian smoothing that ignores NaN (normalised convolution); NaN only where no support."""
    valid = np.isfinite(values)
    filled = np.where(valid, values, np.float32(0.0)).astype(np.float32, copy=False)
    weight = valid.astype(np.float32)
    num = cv2.GaussianBlur(filled, (0, 0), sigma_px, borderType=cv2.BORDER_REPLICATE)
    den = cv2.GaussianBlur(weight, (0, 0), sigma_px, borderType=cv2.BORDER_REPLICATE)
    return _normalised(num, den)


def _normalised(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """A normalised convolution's result from its blurred values and weights: NaN where the
    weights are all but none (no valid pixel near)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        out = num / den
    out[den < 1e-3] = np.nan
    return out


def _smooth_wide(values: np.ndarray, sigma_px: float) -> np.ndarray:
    """:func:`_smooth` for a wide ``sigma_px`` (3 px or more), at half the resolution and brought
    back by bilinear interpolation, at a quarter of the work (3.6–3.8 → 1.0 ms on 640×480).

    A Gaussian that wide leaves almost nothing the half-resolution grid cannot hold (its response
    at that grid's Nyquist frequency is 1.5e-5 at 3 px). On three training frames' flattened height
    maps (seeds 400,001, 400,002, 405,000) the two differ by 0.013–0.017 mm in the median, 0.06–0.14
    mm at the 99th percentile and at most 0.2–0.33 mm, on the cloth's steps; NaN (no valid pixel
    near) differs on ~750 pixels at the edges of the dead bands.
    """
    h, w = values.shape
    if sigma_px < 3.0 or h < 8 or w < 8:
        return _smooth(values, sigma_px)
    h2, w2 = h // 2, w // 2
    valid = np.isfinite(values[: 2 * h2, : 2 * w2])
    filled = np.where(valid, values[: 2 * h2, : 2 * w2], np.float32(0.0)).astype(np.float32, copy=False)
    num = cv2.resize(filled, (w2, h2), interpolation=cv2.INTER_AREA)
    den = cv2.resize(valid.astype(np.float32), (w2, h2), interpolation=cv2.INTER_AREA)
    num = cv2.GaussianBlur(num, (0, 0), sigma_px / 2, borderType=cv2.BORDER_REPLICATE)
    den = cv2.GaussianBlur(den, (0, 0), sigma_px / 2, borderType=cv2.BORDER_REPLICATE)
    return _normalised(cv2.resize(num, (w, h), interpolation=cv2.INTER_LINEAR),
                       cv2.resize(den, (w, h), interpolation=cv2.INTER_LINEAR))


def _robust_sigma(values: np.ndarray) -> float:
    return _mad_sigma(thinned_at(values, np.isfinite(values)))


def _mad_sigma(values: np.ndarray) -> float:
    """The normal sigma of ``values``' median absolute deviation (0 if empty)."""
    if values.size == 0:
        return 0.0
    return 1.4826 * float(median(np.abs(values - median(values))))


def _band_profile(height: np.ndarray, valid: np.ndarray, axis: int, jump_m: float, gap: int = 4) -> np.ndarray:
    """Offsets of the sensor's bands: columns (axis=0) or rows (axis=1) of constant bias.

    A band edge is a jump, spread over two or three columns on the real frames, that runs down
    the whole image; it shows as the difference between columns ``gap`` apart in the
    top strip (15 % of the rows), the middle and the bottom strip alike. A garment never
    reaches the border, so its edge between the same columns can move the middle strip's
    difference but hardly those of the strips next to the border; where a garment near the border
    leaves a strip no table, the other two must agree. A strip's difference is the
    trimmed mean of its rows' (:func:`column_trimmed_mean`): a median of quantised depths snaps
    to a whole step or none, and misses or doubles a jump smaller than a step (the bands of a
    frame at 0.7–1 m jump by 1.3–2.4 mm against 2–3 mm steps). Jumps smaller than ``jump_m`` are
    taken as noise, so the profile does not drift as a sum of small errors would.
    """
    h = height if axis == 0 else height.T
    v = valid if axis == 0 else valid.T
    n = h.shape[1]
    # every second row: a band runs down the whole image, and half the rows read it about as well
    # at half the sorting (the largest jump of the table's column medians left, training seeds
    # 400,000–400,059: median 0.86 → 0.87 mm, p90 1.21 → 1.29 mm with the rest of that change)
    h, v = h[::2], v[::2]
    both = v[:, gap:] & v[:, :-gap]
    diff = np.where(both, h[:, gap:] - h[:, :-gap], np.nan)
    rows_valid = np.flatnonzero(both.any(axis=1))
    if rows_valid.size < 30:
        return np.zeros(n)
    top, bottom = rows_valid[0], rows_valid[-1] + 1
    strip = max((bottom - top) * 15 // 100, 10)
    means, counts = [], []
    for rows in (slice(top, top + strip), slice(top + strip, bottom - strip), slice(bottom - strip, bottom)):
        part = diff[rows]
        count = np.isfinite(part).sum(axis=0)
        ok = count >= 10
        mean = np.zeros(part.shape[1])
        mean[ok] = column_trimmed_mean(part[:, ok])
        means.append(mean)
        counts.append(np.where(ok, count, 0))
    means, counts = np.array(means), np.array(counts)
    level = (means * counts).sum(axis=0) / np.maximum(counts.sum(axis=0), 1)
    # a garment near the border can leave a strip without table in some columns: the strips with
    # table there (at least two) must agree
    seen = counts > 0
    strong = (np.abs(means) > jump_m / 2) | ~seen
    agree = strong.all(axis=0) & (seen.sum(axis=0) >= 2) & (np.abs(np.sign(means).sum(axis=0)) == seen.sum(axis=0))
    strength = np.where(agree & (np.abs(level) > jump_m), np.abs(level), 0.0)
    # one jump per edge: keep the strongest difference within each run of gap columns
    peak = strength > 0
    peak &= strength >= ndimage.maximum_filter1d(strength, size=2 * gap + 1)
    profile = np.zeros(n)
    for i in np.flatnonzero(peak):
        profile[i + gap // 2 + 1 :] += level[i]
    return profile - median(profile)


def _quadratic_fit(height: np.ndarray, table: np.ndarray, stride: int = 8) -> tuple[np.ndarray, np.ndarray] | None:
    """Robust quadratic surface in (x, y) through ``height`` on the ``table`` pixels of a grid of
    every ``stride``-th pixel: its six coefficients (float32) over (1, x, y, x², xy, y²) with x, y
    scaled to [-0.5, 0.5), and its residuals (metres) at those grid pixels; None with too few.

    Refitted with the same asymmetric window as the plane: cloth the table mask missed only
    ever lies above the surface.
    """
    h, w = height.shape
    ys, xs = np.nonzero(table[::stride, ::stride])
    if ys.size < 12:
        return None
    ys, xs = ys * stride, xs * stride
    x, y = xs / w - 0.5, ys / h - 0.5
    basis = np.stack([np.ones_like(x), x, y, x * x, x * y, y * y], axis=1)
    values = height[ys, xs]
    coef = np.zeros(6)  # start from the plane, so cloth the mask missed cannot pull the first fit
    for _ in range(4):
        resid = values - basis @ coef
        below = -resid[resid < 0]
        sigma = 1.4826 * float(median(below)) if below.size > 10 else 1e-3
        keep = (resid > -3 * sigma) & (resid < 2 * sigma)
        if keep.sum() < 12:
            break
        b = np.compress(keep, basis, axis=0)  # basis[keep], 5x faster
        # normal equations: the basis is scaled to [-0.5, 0.5], so they are well conditioned, and
        # a 6×6 solve is ~10× faster than lstsq on the tall matrix
        coef = np.linalg.solve(b.T @ b, b.T @ values[keep])
    return coef.astype(np.float32), values - basis @ coef


def _surface(coef: np.ndarray | None, shape: tuple[int, int]) -> np.ndarray:
    """The quadratic surface ``coef`` on the whole (H, W) grid (float32; zero for None)."""
    h, w = shape
    if coef is None:
        return np.zeros(shape, np.float32)
    gx = (np.arange(w, dtype=np.float32) / w - np.float32(0.5))[None, :]
    gy = (np.arange(h, dtype=np.float32) / h - np.float32(0.5))[:, None]
    c0, c1, c2, c3, c4, c5 = coef
    return (c0 + c1 * gx + c3 * gx * gx) + gy * (c2 + c4 * gx + c5 * gy)


def _quadratic_surface(height: np.ndarray, table: np.ndarray, stride: int = 8) -> np.ndarray:
    """:func:`_quadratic_fit`'s surface on the whole grid (zero with too few pixels)."""
    fit = _quadratic_fit(height, table, stride)
    return _surface(None if fit is None else fit[0], height.shape)


def _flattened_sigma(height: np.ndarray, table: np.ndarray) -> float:
    """Robust sigma (metres) of ``height`` on the ``table`` pixels once the quadratic surface
    through them is taken out, read at the pixels the surface was fitted to (a grid of every
    8th pixel: thousands of them, plenty for a median)."""
    fit = _quadratic_fit(height, table)
    return 0.0 if fit is None else _mad_sigma(fit[1][np.isfinite(fit[1])])


def _lower_sigma(values: np.ndarray, valid: np.ndarray) -> float:
    """Noise sigma from the part of the distribution below zero.

    The table's noise is symmetric and the garment lies only above it, so the lower half of the
    residual distribution measures the noise without being biased by the garment. A large image
    is read on every second row and column: the median needs no more, and its pixels hold the
    noise of their neighbours, as smooth as the map is.
    """
    if values.ndim == 2 and values.size > 80_000:
        values, valid = values[::2, ::2], valid[::2, ::2]
    below = thinned_at(values, valid & (values < 0))
    return 1.4826 * float(median(-below)) if below.size > 10 else 0.0


def _segment(height: np.ndarray, valid: np.ndarray, params: DepthParams, smooth: np.ndarray | None = None,
             allowed: np.ndarray | None = None, sigma: float | None = None) -> np.ndarray:
    """Garment mask by hysteresis on the smoothed height map.

    The region is found on a strongly smoothed map (the sensor's noise is correlated over a
    few pixels, so only wide smoothing lifts thin cloth out of it). Smoothing widens every
    step by about its sigma, so the region swells around thick cloth; a pixel on the region's
    rim (within about two smoothing sigmas of its edge) therefore also has to reach
    ``params.edge_fraction`` of the highest lightly smoothed height near it, which puts the
    outline back within a pixel or two of the step whatever the cloth's thickness, and cuts the necks by which table noise clings to the garment. Inside the rim,
    wrinkles and hems standing above the cloth do not punch holes. ``allowed`` (bool, the image's
    shape) limits the region, e.g. to pixels off the border and the dead bands. ``sigma`` is
    :func:`_lower_sigma` of ``smooth``, when the caller segments one map more than once.
    """
    if smooth is None:  # ``_smooth_wide(height, params.smoothing_sigma_px)``, when the caller has it
        smooth = _smooth_wide(height, params.smoothing_sigma_px)
    finite = np.isfinite(smooth)
    if sigma is None:
        sigma = _lower_sigma(smooth, finite)
    high = max(params.k_high * sigma, params.min_high_m)
    low = max(params.k_low * sigma, params.min_low_m)
    filled = np.where(finite, smooth, np.float32(0.0)).astype(np.float32, copy=False)
    region = finite & (filled > low)
    if allowed is not None:
        region &= allowed
    coarse = _largest_seeded(region, finite & (filled > high))
    if coarse is None:
        return np.zeros_like(valid)
    coarse = fill_holes(coarse)
    if params.rim_sigma_px == params.smoothing_sigma_px:  # the default: the same map twice
        fine = filled
    else:
        fine = np.nan_to_num(_smooth_wide(height, params.rim_sigma_px)).astype(np.float32)
    radius = int(np.ceil(2 * params.smoothing_sigma_px))
    # everything below stays within the coarse region or a disk's radius of it: work on its box
    # (the same masks as on the whole image; 21.6 → 15.6 ms per full-resolution call)
    box = grown_box(coarse, radius + 2)
    coarse, fine = coarse[box], fine[box]
    # "near" and "the rim": a square of the disk's area (0.13 + 0.05 against 0.97 + 0.32 ms for
    # the 17 px ellipse on a garment's box)
    square = square_of_disk(radius)
    local_max = cv2.dilate(fine, square)
    rim = coarse & ~cv2.erode(coarse.astype(np.uint8), square).astype(bool)
    mask = coarse & ~(rim & (fine < params.edge_fraction * local_max))
    mask = _largest_seeded(mask, mask)
    if mask is None:
        return np.zeros_like(valid)
    mask = fill_holes(mask)
    # a one-pixel opening removes spurs that speckle attaches to the outline
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)).astype(bool)
    mask = _largest_seeded(mask, mask)
    out = np.zeros_like(valid)
    if mask is not None:
        out[box] = mask
    return out


def _segment_coarse(height: np.ndarray, valid: np.ndarray, params: DepthParams,
                    relaxed: DepthParams | None = None, factor: int = 2) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """:func:`_segment` at 1 / ``factor`` of the resolution, the mask brought back to full size.

    For the intermediate masks that only mark where the table is (for the band and warp fits,
    which dilate them by several pixels anyway): ``factor``² times fewer pixels to smooth and
    label. With ``relaxed`` (other thresholds), also the mask those give on the same smoothed map:
    (mask, relaxed mask).
    """
    h, w = height.shape
    f = int(factor)
    h2, w2 = h // f, w // f
    filled = np.where(valid, height, 0.0).astype(np.float32)[: f * h2, : f * w2]
    count = cv2.resize(valid[: f * h2, : f * w2].astype(np.float32), (w2, h2), interpolation=cv2.INTER_AREA)
    total = cv2.resize(filled, (w2, h2), interpolation=cv2.INTER_AREA)
    with np.errstate(invalid="ignore", divide="ignore"):
        small = np.where(count > 0, total / count, np.nan)

    def full_size(mask: np.ndarray) -> np.ndarray:
        full = np.zeros((h, w), bool)
        full[: f * h2, : f * w2] = cv2.resize(mask.astype(np.uint8), (f * w2, f * h2), interpolation=cv2.INTER_NEAREST) > 0
        return full & valid

    coarse = replace(params, smoothing_sigma_px=params.smoothing_sigma_px / f, rim_sigma_px=params.rim_sigma_px / f)
    smooth = _smooth(small, coarse.smoothing_sigma_px)
    sigma = _lower_sigma(smooth, np.isfinite(smooth))
    mask = full_size(_segment(small, count > 0, coarse, smooth=smooth, sigma=sigma))
    if relaxed is None:
        return mask
    relaxed_coarse = replace(relaxed, smoothing_sigma_px=coarse.smoothing_sigma_px, rim_sigma_px=coarse.rim_sigma_px)
    return mask, full_size(_segment(small, count > 0, relaxed_coarse, smooth=smooth, sigma=sigma))


def _table_tails(smooth: np.ndarray, valid: np.ndarray, mask: np.ndarray, params: DepthParams, qs: tuple):
    """Candidate upper tails of the smoothed table (metres), for each ``q`` in ``qs`` in turn.

    First its upper ``100 - q`` percentile as its lower ``q`` one mirrored about its median, off
    ``mask`` (the table under the cloth is never raised by it, so its lower tail is clean); then
    the upper ``100 - q`` percentile read directly on the table more than 15 px from any pixel
    standing ``params.min_high_m`` above it. 0 where too few pixels are left.
    """
    finite = np.isfinite(smooth)
    values = thinned_at(smooth, valid & ~mask & finite)
    centre = float(np.percentile(values, 50.0)) if values.size >= 100 else 0.0
    for q in qs:
        yield float(2.0 * centre - np.percentile(values, q)) if values.size >= 100 else 0.0
    clear = np.nan_to_num(smooth) > params.min_high_m
    table = valid & finite & ~cv2.dilate(clear.astype(np.uint8), np.ones((31, 31), np.uint8)).astype(bool)
    values = thinned_at(smooth, table)
    for q in qs:
        yield float(np.percentile(values, 100.0 - q)) if values.size >= 100 else 0.0


def _segment_off_the_border(height: np.ndarray, valid: np.ndarray, mask: np.ndarray, params: DepthParams) -> tuple | None:
    """A garment mask clear of the border and the dead bands, for a ``mask`` that reaches them,
    with its :func:`_border_contact`; None if there is none.

    The region may have leaked over the table to the border rather than the garment reaching
    it: with the camera square to the table (or no noise to dither them) the sensor's
    quantisation levels lie on the table in patches, whose upper tail the noise estimate (from
    the lower half) does not see. The garment is segmented again with the low threshold at the
    table's upper tail, ever further out: first mirrored from its lower tail, then (the table's
    levels skewed above the fitted plane) read off the table away from where the cloth stands
    clear of it. Last, the region is kept off the border and the dead bands, which the smoothing
    lets a garment lying a few pixels off them run into. A garment that does reach the border
    reaches it at every threshold.
    """
    smooth = _smooth_wide(height, params.smoothing_sigma_px)
    sigma = _lower_sigma(smooth, np.isfinite(smooth))

    def attempts():  # made one at a time: the first clear of the border ends the search
        for tail in _table_tails(smooth, valid, mask, params, (1.0, 0.3, 0.1)):
            yield _segment(height, valid, replace(params, min_low_m=max(params.min_low_m, tail)), smooth, sigma=sigma)
        # The smoothing carries the cloth's height a few pixels into a dead band beside it (the
        # normalised convolution reads only the valid side there), so a garment lying a few pixels
        # off the band seems to run into it at every threshold. Kept off the band, the region's rim
        # test then finds the table between them; a garment cut by the band still runs along it.
        yield _segment(height, valid, params, smooth, allowed=~_outside_region(valid), sigma=sigma)

    for strict in attempts():
        contact, outline_length = _border_contact(strict, valid)
        if np.count_nonzero(strict) >= params.min_garment_area_px and contact <= params.max_border_contact * outline_length:
            return strict, contact, outline_length
    return None


def _warp_table(valid: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The pixels a table warp is fitted to around a garment ``mask``: valid and more than 4 px
    off it."""
    return valid & ~cv2.dilate(mask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)


def _cut_by_border(mask: np.ndarray, valid: np.ndarray, params: DepthParams) -> bool:
    """Whether more of ``mask``'s outline than ``params.max_border_contact`` runs along the border
    or a dead band (:func:`_border_contact`)."""
    contact, outline_length = _border_contact(mask, valid)
    return contact > params.max_border_contact * outline_length


def _retry_params(params: DepthParams) -> DepthParams:
    """``params`` with the second reading's lower mask thresholds (``retry_k_high``, ``retry_k_low``),
    which the third reading grows its masks with too."""
    return replace(params, k_high=params.retry_k_high, k_low=params.retry_k_low)


def _grown_reading(height: np.ndarray, valid: np.ndarray, flat: np.ndarray, mask: np.ndarray, noise: float,
                   median_depth: float, params: DepthParams) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The third reading of a frame (``DepthParams.grow_*``): (flattened height, mask, noise)
    from masks grown on the flattened map, or None where no growth leaves a table quieter by
    ``params.grow_noise_drop``. ``height`` is the map before the band and warp removal, ``flat``,
    ``mask`` and ``noise`` the reading so far.

    The growth is tried cheaply: the warp left in ``flat`` around the grown mask is taken out by
    one more quadratic fit and the mask found again at half resolution; only the growth kept is
    then read in full (bands, warp and mask from ``height``), and kept if its table is quieter.
    """
    relaxed = _retry_params(params)
    # the lower thresholds' mask swells past the rim by about the smoothing's reach on every frame
    rim = square_of_disk(int(np.ceil(2 * params.smoothing_sigma_px)))
    start, best = noise, None
    for _ in range(params.grow_passes):
        least = max(params.grow_min_px, params.grow_min_fraction * np.count_nonzero(mask))
        candidate = _segment_coarse(flat, valid, relaxed, factor=4)  # a seed for the table's exclusion only
        if np.count_nonzero(candidate & ~cv2.dilate(mask.astype(np.uint8), rim).astype(bool)) < least:
            break
        seed = candidate | mask
        flat_b = flat - _quadratic_surface(flat, _warp_table(valid, seed))
        mask_b = _segment_coarse(flat_b, valid, params)
        noise_b = _table_noise(flat_b, valid, mask_b)
        if _cut_by_border(mask_b, valid, params):
            break  # table relief by the border, not cloth
        if noise_b < (best[1] if best is not None else noise):
            best = (seed, noise_b)
        if np.count_nonzero(mask_b & ~mask) < least or noise_b > 1.01 * noise:
            break
        flat, mask, noise = flat_b, mask_b, noise_b
    # the passes' noise is an estimate (no bands, a coarse mask): half the drop there lets the
    # full reading decide
    if best is None or best[1] > (1.0 - 0.5 * params.grow_noise_drop) * start:
        return None
    flat_b, mask_b, noise_b = _remove_relief(height, valid, best[0], median_depth, params, False)
    if noise_b > (1.0 - params.grow_noise_drop) * start or _cut_by_border(mask_b, valid, params):
        return None
    return flat_b, mask_b, noise_b


def _table_noise(height: np.ndarray, valid: np.ndarray, mask: np.ndarray) -> float:
    """Robust sigma of the height (metres) on the table more than 3 px from the garment."""
    grown = cv2.dilate(mask.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    # every second row and column: a median of tens of thousands of pixels needs no more
    height, valid, grown = height[::2, ::2], valid[::2, ::2], grown[::2, ::2]
    return _mad_sigma(thinned_at(height, valid & ~grown & np.isfinite(height)))


def _largest_seeded(region: np.ndarray, seeds: np.ndarray) -> np.ndarray | None:
    """The largest 8-connected component of ``region`` that contains a ``seeds`` pixel."""
    # the areas by one bincount: OpenCV's statistics cost 4× the labelling on a noisy table
    n, labels = cv2.connectedComponents(region.astype(np.uint8), connectivity=8)
    seeded = np.bincount(labels[seeds & region], minlength=n)[:n] > 0
    seeded[0] = False
    picks = np.flatnonzero(seeded)
    if picks.size == 0:
        return None
    if picks.size == 1:
        return labels == int(picks[0])
    if picks.size <= 8:  # a few seeded components (the usual case): count only theirs
        area = np.array([np.count_nonzero(labels == k) for k in picks])
        return labels == int(picks[np.argmax(area)])
    area = np.bincount(labels.ravel(), minlength=n)
    return labels == int(np.argmax(np.where(seeded, area, -1)))


def _outside_region(valid: np.ndarray, box: tuple[slice, slice] | None = None) -> np.ndarray:
    """The image border ring plus every missing pixel connected to it (the sensor's dead bands);
    within ``box`` only, if given (the labelling still spans the image)."""
    border = np.zeros_like(valid)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    _, labels = cv2.connectedComponents((~valid).astype(np.uint8), connectivity=8)
    touching = np.zeros(int(labels.max()) + 1, bool)
    touching[labels[border & ~valid]] = True
    touching[0] = False  # the valid pixels
    box = box or (slice(None), slice(None))
    return border[box] | touching[labels[box]]


def _border_contact(mask: np.ndarray, valid: np.ndarray) -> tuple[int, int]:
    """Outline pixels of ``mask`` next to the outside region, and the outline's length (pixels)."""
    if not mask.any():
        return 0, 0
    # the outline and its 4-neighbours lie within the mask's box grown by 2 px: work on that
    box = grown_box(mask, 2)
    cross = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8)
    inside = mask[box]
    outline = inside & ~cv2.erode(inside.astype(np.uint8), cross, borderType=cv2.BORDER_CONSTANT, borderValue=0).astype(bool)
    near_outside = cv2.dilate(_outside_region(valid, box).astype(np.uint8), cross).astype(bool)
    return int(np.count_nonzero(outline & near_outside)), int(np.count_nonzero(outline))


def _as_mask(arr: np.ndarray, what: str) -> np.ndarray:
    """A boolean or integer mask as a fresh bool array (non-zero = garment)."""
    if not (arr.dtype == bool or np.issubdtype(arr.dtype, np.integer)):
        raise GarmentMaskError(
            f"{what} must be a boolean or integer mask (non-zero = garment), got {arr.dtype}; "
            "threshold a probability map first"
        )
    return arr != 0


def _given_mask(mask: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """A caller's garment mask as a fresh bool array, checked against the depth image's shape."""
    arr = np.asarray(mask)
    if arr.ndim != 2 or arr.shape != tuple(shape):
        raise GarmentMaskError(f"the garment mask has shape {arr.shape}, the depth image {tuple(shape)}: they must match")
    return _as_mask(arr, "the garment mask")


def _remove_relief(height: np.ndarray, valid: np.ndarray, mask: np.ndarray, median_depth: float,
                   params: DepthParams, given_mask: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """The table's bands and warp taken out of ``height`` (metres) around a first garment
    ``mask``, and the garment found again on the flattened map: (height, mask, the table's noise
    sigma off that mask, :func:`_table_noise`). With ``given_mask`` the mask is the caller's and
    stays."""
    if params.remove_bands:
        # band edges cross the whole image, so they show on the table above and below the
        # garment; the garment's own edges are kept out of the estimate
        table = valid & ~cv2.dilate(mask.astype(np.uint8), np.ones((15, 15), np.uint8)).astype(bool)
        step = params.quantisation_step * median_depth**2
        jump = max(params.band_jump_m, params.band_jump_steps * step)
        for axis, orientation in ((0, "vertical"), (1, "horizontal")):
            if params.band_orientation in (orientation, "both"):
                profile = _band_profile(height, table, axis, jump)
                if not profile.any():
                    continue
                corrected = height - (profile[None, :] if axis == 0 else profile[:, None])
                # Keep the correction only if it makes the table flatter (when the first mask
                # missed the garment, its own edges can pose as band edges). Between its edges
                # the sawtooth climbs back, so both are compared after taking out a smooth
                # surface, as the warp removal below will.
                if _flattened_sigma(corrected, table) < _flattened_sigma(height, table):
                    height = corrected
    if params.remove_warp:
        # The warp is fitted to the table around the first mask, found before the bands were
        # removed (what is left of the sawtooth between its edges is a smooth slope that can hide
        # thin cloth). Where the garment found on the flattened map reaches into that table (thin
        # cloth the first mask missed, lifting the fit), the warp is fitted again around it
        # (``params.warp_refit_fraction``). A given mask is the table's complement already.
        table = _warp_table(valid, mask)
        flat = height - _quadratic_surface(height, table)
        if not given_mask:
            mask = _segment(flat, valid, params)
            around = _warp_table(valid, mask)
            if np.count_nonzero(table & ~around) > params.warp_refit_fraction * np.count_nonzero(table):
                table = around
                flat = height - _quadratic_surface(height, table)
                mask = _segment(flat, valid, params)
        height = flat
    elif params.remove_bands and not given_mask:
        mask = _segment(height, valid, params)
    return height, mask, _table_noise(height, valid, mask)


def prepare_depth(
    depth: np.ndarray,
    /,
    *,
    params: DepthParams = DepthParams(),
    intrinsics: Intrinsics = KINECT,
    depth_scale: float = DEPTH_SCALE_MM,
    rng: np.random.Generator | int | None = 0,
    garment_mask: np.ndarray | None = None,
) -> DepthFrame:
    """Validate a depth image, fit the table, and find the garment.

    Parameters
    ----------
    depth : (H, W) array
        Float metres (0/NaN = missing) or integer sensor units (``depth_scale`` per metre).
    params : DepthParams
        Thresholds of the stage.
    intrinsics : Intrinsics
        The camera, used to turn the inverse-depth plane into metric heights.
    depth_scale : float
        Units per metre of integer input.
    rng : Generator, int or None
        Randomness of the RANSAC plane fit (deterministic by default).
    garment_mask : (H, W) bool or integer array, optional
        The garment's pixels (non-zero = garment), when the caller knows them better than the
        height map does: a segmentation of a registered colour image, or the ground truth for an
        ablation. It replaces the segmentation: the table plane, the band and warp removal and the
        noise are still measured, on the pixels outside it.

    Returns
    -------
    DepthFrame

    Raises
    ------
    DepthDtypeError, DepthShapeError, EmptyDepthError, DepthValueError, NoValidDepthError
        Bad input (see :func:`as_depth_metres`).
    GarmentMaskError
        ``garment_mask`` is not a 2-D boolean or integer image of the depth's shape.
    NoGarmentError
        Nothing stands above the table by more than the noise (or ``garment_mask`` holds fewer
        than ``params.min_garment_area_px`` pixels).
    GarmentTouchesBorderError
        The garment reaches the image border or the sensor's dead band.
    """
    metres, valid, median_depth = _metres_and_median(depth, depth_scale)
    given = None if garment_mask is None else _given_mask(garment_mask, metres.shape)
    valid_share = np.count_nonzero(valid) / valid.size
    if valid_share < params.min_valid_fraction:
        raise NoValidDepthError(
            f"only {valid_share:.1%} of pixels have a reading (need {params.min_valid_fraction:.0%})"
        )
    plane = fit_table_plane(metres, params=params, rng=rng)
    height = plane.height(metres, intrinsics)
    # past the table's edge (the floor): no reading of the table or the garment
    off_table = valid & (height < -params.off_table_m)
    if off_table.any():
        valid = valid & ~off_table
        height[off_table] = np.nan

    second = third = False
    if given is not None:
        height, mask, noise = _remove_relief(height, valid, given, median_depth, params, True)
    else:
        first, relaxed = _segment_coarse(height, valid, params, _retry_params(params))
        flat, mask, noise = _remove_relief(height, valid, first, median_depth, params, False)
        # When the table's warp and bands stand as high as thin cloth, the noise they inflate
        # lifts the first mask's thresholds above the garment: the mask is a blob of relief and
        # the warp fit then takes the garment's height. Lower thresholds find it (with some
        # relief); of the two readings, the one leaving the flatter table stands.
        if np.count_nonzero(relaxed) > params.retry_area_ratio * max(np.count_nonzero(first), 1):
            flat_b, mask_b, noise_b = _remove_relief(height, valid, relaxed, median_depth, params, False)
            if noise_b < noise:
                flat, mask, noise, second = flat_b, mask_b, noise_b, True
        grown = _grown_reading(height, valid, flat, mask, noise, median_depth, params)
        if grown is not None:
            flat, mask, noise = grown
            third = True
        height = flat

    area = int(np.count_nonzero(mask))
    if area < params.min_garment_area_px:
        found = "the garment mask passed in has" if given is not None else "the largest raised region has"
        raise NoGarmentError(
            f"no garment above the table: {found} {area} px "
            f"(need {params.min_garment_area_px}); table noise {noise * 1e3:.2f} mm"
        )
    contact, outline_length = _border_contact(mask, valid)
    if contact > params.max_border_contact * outline_length and given is None:
        retry = _segment_off_the_border(height, valid, mask, params)
        if retry is not None:
            mask, contact, outline_length = retry
            noise = _table_noise(height, valid, mask)
    if contact > params.max_border_contact * outline_length:
        area = int(np.count_nonzero(mask))
        # a small region reaching the border on a noisy table is more often the table's bands or
        # warp than cloth (thin garments filling the view are lost so: see the README)
        small = area < 5 * params.min_garment_area_px
        hint = "; so small a region may be the table's own relief, not cloth" if small else ""
        raise GarmentTouchesBorderError(
            f"the garment touches the image border or the sensor's dead band along {contact} of its "
            f"{outline_length} outline pixels (allowed {params.max_border_contact:.0%}); its outline is "
            f"cut, so folds cannot be analysed (the region found: {area} px, table noise {noise * 1e3:.2f} mm{hint})"
        )
    height = height.astype(np.float32)
    height[~valid] = np.nan
    return DepthFrame(
        depth=readonly(metres),
        valid=readonly(valid),
        table=plane,
        height=readonly(height),
        noise_sigma=noise,
        garment_mask=readonly(mask),
        intrinsics=intrinsics,
        second_reading=second,
        grown_reading=third,
    )
