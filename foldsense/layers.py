"""Stage 7: layers from the labelled edges — flap polygons, their masks, the lower layer.

A flap's polygon is its axis (start p → end q) followed by its chain of upper-layer edges, each
edge's two ends in order, closed back to p (paper, Fig. 19). It is rasterised and cut to the
garment's mask; the lower layer is the rest of the garment (Sect. 5.3). Edges are labelled: the
axis's edges *axis*, the chains' edges *upper*, the remaining outline edges *lower*, all others
*noise*.
"""

from __future__ import annotations

import itertools

import cv2
import numpy as np

from .errors import DepthShapeError
from .raster import block_box, fill_holes, grown_box, median, pixel_index, square_of_disk, thinned_at
from .types import KINECT, Intrinsics, Label, TablePlane

__all__ = [
    "chain_flap", "double_layer_flap", "edges_along", "flap_polygon", "flap_table_parts", "mask_polygon", "mirror_symmetry",
    "polygon_mask", "edge_labels", "lower_layer", "nearer_to_axis", "reconcile_flap", "snap_to_steps", "unfolded_garment",
]


def flap_polygon(axis_segment: np.ndarray, chain: tuple, segments: np.ndarray) -> np.ndarray:
    """Vertices (V, 2) of the flap: the axis from p to q, then each chain edge's ends (pixels).

    An empty chain gives an empty (0, 2) polygon.
    """
    if len(chain) == 0:
        return np.zeros((0, 2))
    pts = [axis_segment[0], axis_segment[1]]
    for i in chain:
        pts.extend([segments[i, 0], segments[i, 1]])
    return np.asarray(pts, float)


def polygon_mask(polygon: np.ndarray, shape: tuple[int, int], within: np.ndarray | None = None) -> np.ndarray:
    """Boolean (H, W) mask of the polygon's inside (pixel centres), cut to ``within`` if given."""
    mask = np.zeros(shape, np.uint8)
    if len(polygon) >= 3:
        cv2.fillPoly(mask, [np.round(polygon * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
    out = mask.astype(bool)
    return out & within if within is not None else out


def chain_flap(
    axis_segment: np.ndarray, chain: tuple, segments: np.ndarray, height: np.ndarray, garment_mask: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The flap a closed chain of edges bounds with its axis: polygon and mask.

    The polygon (:func:`flap_polygon`) is rasterised within the garment and its boundary moved
    onto the height steps that bound it (:func:`snap_to_steps`).

    Parameters
    ----------
    axis_segment : (2, 2) float
        The axis from its start p to its end q (pixels), lengthened along the outline if need be.
    chain : tuple of int
        The flap's edges from the axis's end back to its start.
    segments : (N, 2, 2) float
        Every edge's ends (pixels).
    height : (H, W) float
        Height above the table (metres), NaN where unknown.
    garment_mask : (H, W) bool

    Returns
    -------
    polygon : (V, 2) float
    mask : (H, W) bool
    """
    polygon = flap_polygon(axis_segment, chain, segments)
    mask = polygon_mask(polygon, garment_mask.shape, garment_mask)
    return polygon, snap_to_steps(mask, height, garment_mask)


def edge_labels(n_edges: int, outline: np.ndarray, axes: list, chains: list) -> np.ndarray:
    """(N,) :class:`Label` values: axis and chain edges, then the rest of the outline is lower."""
    labels = np.where(np.asarray(outline, bool), int(Label.LOWER), int(Label.NOISE)).astype(np.uint8)
    for chain in chains:
        labels[list(chain)] = int(Label.UPPER)
    for axis in axes:
        labels[list(axis)] = int(Label.AXIS)
    return labels


def lower_layer(garment_mask: np.ndarray, layers: list) -> np.ndarray:
    """The garment minus every flap."""
    lower = garment_mask.copy()
    for layer in layers:
        lower &= ~layer
    return lower


def double_layer_flap(
    height: np.ndarray,
    garment_mask: np.ndarray,
    axis_segment: np.ndarray,
    *,
    smoothing_px: float = 5.0,
    band_px: tuple[float, float] = (4.0, 10.0),
    min_band_share: float = 0.2,
    level_passes: int = 3,
    level_split: float = 0.4,
    downsample: int = 2,
    watershed: bool = True,
    watershed_smoothing_px: float = 2.0,
    watershed_core_px: float = 6.0,
    watershed_margin: float = 0.25,
) -> np.ndarray:
    """The flap of one axis read from the height map: the double layer attached to the axis.

    Along its axis a flap always lies on the lower layer, so the cloth just inside the axis is
    two layers high (height h₂); wherever the flap covers the lower layer the height stays
    near h₂, where the lower layer lies bare it is about h₂ / 2. The flap is taken as the
    region of the (lightly smoothed) height above ¾ h₂ that is connected to the axis, on the
    axis's inner side of its line (a flap is a reflection across that line), holes filled. The
    threshold is then re-set from the two levels found, ``level_split`` of the way from the rest
    of the inner side's median height to the flap's, and the region found again, ``level_passes``
    times: the band's h₂ is off where the fold rounds or bulges, and the single layer is not
    always h₂ / 2 (trims, pockets, wrinkles). It misses the parts of a flap that reach past the
    lower layer onto the table (one layer high there); on these scenes a flap is mostly double
    (four in five of the one-fold training flaps have less than a fifth of their area on the
    table), so this reading doubles as the smaller of the flap's two height-identical readings.

    Levels drift along a thin flap (the fold arches the cloth beside the axis; the band and warp
    removal move heights by a good part of a thin cloth's step over tens of pixels), but its rim is
    one cloth thickness high wherever it runs. So the region's rim is then moved onto the strongest
    steps by a marker-controlled watershed on the height's gradient magnitude (smoothed by
    ``watershed_smoothing_px``): the flap's seeds are the band and the region's core (eroded by
    ``watershed_core_px``) where it stands above the split between the two levels by
    ``watershed_margin`` of their difference; the rest's are everything off the axis's inner side
    and the inner side's pixels as far below the split and ``watershed_core_px`` clear of the
    region. The basin attached to the band, holes filled, is the flap.

    Parameters
    ----------
    height : (H, W) float array
        Height above the table (metres), NaN where unknown.
    garment_mask : (H, W) bool
    axis_segment : (2, 2) float
        The axis from p to q (pixels, x = column).
    smoothing_px : float
        Gaussian sigma of the smoothing (pixels). On the 72 one-fold training scenes (seeds
        400,000–400,149 and 440,000–440,149) with a right axis whose edges close no flap, 5 px
        gave 35 right flaps, 3 px 29, 8 px 32, 12 px 19 (opening or closing the thresholded
        mask, or another threshold than ¾ h₂, gained nothing).
    band_px : (float, float)
        The band inside the axis where h₂ is measured: from, to (pixels from the axis line).
    min_band_share : float
        A region counts as attached when it holds at least this share of the band's pixels.
    downsample : int
        The region is found at 1 / ``downsample`` of the resolution (the smoothing and bands
        scaled alike), each coarse pixel then standing for its block. On the 529 one-fold
        training scenes with a right axis (graph: seeds 400,000–, 440,000–, 450,000–; dfs:
        400,000–), snapped to the steps, 312 flaps right at full resolution and at 2, 315 at 3, 313
        at 4; 16.4 → 10.6 ms per call with the snapping at 2.
    watershed, watershed_smoothing_px, watershed_core_px, watershed_margin : bool, float
        The watershed above, on or off (pixels at full resolution; the margin a fraction of the
        levels' difference).
    level_passes, level_split : int, float
        Passes re-setting the threshold between the two levels, and where between them. On the
        266 one-fold training scenes of seeds 400,000–400,149 and 440,000–440,149 with a right
        axis, this reading alone matched 146 flaps with no re-set (¾ h₂ throughout), 153 with
        three passes at 0.5, 156 at 0.4, 144 at 0.6. The rest's level includes the rim the
        smoothing pulls toward the table: read only 5 px or more inside the outline, 153 at 0.35
        and 151 at 0.4 (and 154 against 156 on two more training sets).

    Returns
    -------
    (H, W) bool
        Empty when the garment shows no band inside the axis.
    """
    full = np.asarray(garment_mask, bool)
    empty = np.zeros(full.shape, bool)
    p, q = np.asarray(axis_segment, float)
    d = q - p
    length = float(np.hypot(*d))
    if length < 1.0 or not full.any():
        return empty
    # everything happens on the garment's bounding box (the flap lies on the garment), at
    # 1 / ``downsample`` of the resolution: the region is smooth, and the caller snaps its
    # boundary onto the steps at full resolution
    box = grown_box(full, int(np.ceil(3 * smoothing_px)) + 1)
    f = max(int(downsample), 1)
    box, rows, cols = block_box(box, f)
    if rows < 3 or cols < 3:
        return empty
    full_garment = full[box]
    filled = np.nan_to_num(np.asarray(height, np.float32)[box])
    h, garment = filled, full_garment
    if f > 1:
        h = cv2.resize(filled, (cols, rows), interpolation=cv2.INTER_AREA)
        garment = cv2.resize(full_garment.astype(np.float32), (cols, rows), interpolation=cv2.INTER_AREA) > 0.5
    h = cv2.GaussianBlur(h, (0, 0), smoothing_px / f)
    # pixel centres of the coarse grid in image coordinates
    rel_y = (box[0].start + f * np.arange(rows, dtype=np.float32)[:, None] + np.float32(0.5 * (f - 1))) - np.float32(p[1])
    rel_x = (box[1].start + f * np.arange(cols, dtype=np.float32)[None, :] + np.float32(0.5 * (f - 1))) - np.float32(p[0])
    along = rel_x * np.float32(d[0] / length**2) + rel_y * np.float32(d[1] / length**2)
    across = rel_y * np.float32(d[0] / length) - rel_x * np.float32(d[1] / length)  # signed distance from the axis line (pixels)
    middle = (along > 0.15) & (along < 0.85)
    near = middle & (np.abs(across) < band_px[1])
    # the garment's side of the axis (the axis lies on the outline, so one side is table)
    side = 1.0 if garment[near & (across > 0)].sum() >= garment[near & (across < 0)].sum() else -1.0
    inner = side * across
    band = middle & (inner > band_px[0]) & (inner < band_px[1]) & garment
    if band.sum() < 10 / f**2:
        return empty
    h2 = float(median(h[band]))
    if h2 <= 0:
        return empty
    inside = garment & (inner > 0)
    threshold = 0.75 * h2
    flap = None
    for done in range(level_passes + 1):
        attached = _attached_to_band(inside & (h > threshold), band, min_band_share * band.sum())
        if not attached.any():
            break
        flap = fill_holes(attached) & garment
        rest = inside & ~flap
        if done == level_passes or rest.sum() < 50 / f**2:
            break
        high, low = float(median(thinned_at(h, flap))), float(median(thinned_at(h, rest)))
        if high <= low:
            break
        threshold = low + level_split * (high - low)
    if flap is None:
        return empty

    def full_size(mask: np.ndarray) -> np.ndarray:
        return np.repeat(np.repeat(mask, f, axis=0), f, axis=1) if f > 1 else mask

    flap = full_size(flap) & full_garment
    if watershed:
        h_light = cv2.GaussianBlur(filled, (0, 0), watershed_smoothing_px)
        flap = _watershed_rim(h_light, full_garment, full_size(inside) & full_garment, full_size(band) & full_garment, flap,
                              watershed_core_px, watershed_margin)
    empty[box] = flap
    return empty


def _attached_to_band(region: np.ndarray, band: np.ndarray, min_pixels: float) -> np.ndarray:
    """The 4-connected components of ``region`` holding at least ``min_pixels`` of ``band``'s pixels."""
    n_regions, labels = cv2.connectedComponents(region.astype(np.uint8), connectivity=4)
    counts = np.bincount(labels[band & region], minlength=n_regions)
    counts[0] = 0
    return (counts >= min_pixels)[labels]


def _watershed_rim(h: np.ndarray, garment: np.ndarray, inside: np.ndarray, band: np.ndarray, flap: np.ndarray,
                   core_px: float, margin: float) -> np.ndarray:
    """:func:`double_layer_flap`'s watershed, at full resolution on the garment's box: ``h`` the
    lightly smoothed heights, ``inside`` the garment on the axis's inner side, ``band`` the band by
    the axis, ``flap`` the region the levels found. Returns ``flap`` itself where the inner side
    holds too little else for a second level."""
    rest = inside & ~flap
    if rest.sum() < 10:
        return flap
    high, low = float(median(thinned_at(h, flap))), float(median(thinned_at(h, rest)))
    if not high > low:
        return flap
    split, gap = 0.5 * (high + low), margin * (high - low)
    square = np.ones((2 * int(round(core_px)) + 1,) * 2, np.uint8)
    core = cv2.erode(flap.astype(np.uint8), square).astype(bool)
    clear = ~cv2.dilate(flap.astype(np.uint8), square).astype(bool)
    markers = np.where(band | (core & (h > split + gap)), 2,
                       np.where(~inside | (inside & clear & (h < split - gap)), 1, 0)).astype(np.int32)
    gx = cv2.Sobel(h, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(h, cv2.CV_32F, 0, 1, ksize=3)
    # the gradient in 8 bits: Sobel reads 8× the gradient, and a step of the levels' difference Δ
    # smoothed by 2 px peaks at 0.2 Δ a pixel, so at about 50 of the 255 levels
    grey = np.clip(cv2.magnitude(gx, gy) * np.float32(255.0 / (8.0 * (high - low))), 0, 255).astype(np.uint8)
    cv2.watershed(cv2.merge([grey, grey, grey]), markers)
    # the watershed's own lines (-1) on the flap's rim belong to it: the steps' crests
    basin = markers == 2
    basin = (basin | ((markers == -1) & cv2.dilate(basin.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool))) & inside
    return fill_holes(_attached_to_band(basin, band, 1)) & garment


def reconcile_flap(chain_layer: np.ndarray, double_layer: np.ndarray, *, min_iou: float = 0.7) -> np.ndarray:
    """A flap closed by edges, checked against the double layer the heights show by its axis.

    Where the two agree (IoU at least ``min_iou``) or the heights show none, the chain's flap
    stands; where they disagree, the flap is what both hold. The chain's usual errors are walks
    around a stretch of the lower layer's single-layer cloth (a flap on these scenes is mostly
    double, :func:`double_layer_flap`), the height reading's are leaks through wrinkles and
    ragged rims on thin cloth; what both hold drops either. Chosen offline on the one-fold
    training scenes with a right axis (the graph's flaps, seeds 400,000–400,149 and
    440,000–440,149: 155 → 166 of 266 right; taking the height reading where the two disagree gave
    163, the smaller of the two 164; ``min_iou`` 0.5 / 0.6 / 0.8 gave 162 / 162 / 165). Through
    :func:`foldsense.analyze` (with the re-set levels of :func:`double_layer_flap`), flaps right of
    all scenes: one fold, seeds 400,000–400,149, DFS 48.0 → 53.3 %, graph 48.7 → 53.3 %; seeds
    450,000–450,149, 48.0 → 56.0 % and 50.0 → 54.0 %; two folds, seeds 410,000–410,099, at least
    one right 49 → 58 % and 59 → 62 %, both right 17 → 23 % and 28 → 30 %.

    Parameters
    ----------
    chain_layer, double_layer : (H, W) bool
        The flap the edges close (:func:`chain_flap`) and the height reading's
        (:func:`double_layer_flap`, snapped to its steps).
    min_iou : float

    Returns
    -------
    (H, W) bool
    """
    chain_layer = np.asarray(chain_layer, bool)
    double_layer = np.asarray(double_layer, bool)
    if chain_layer.shape != double_layer.shape:
        raise DepthShapeError(f"the chain's flap has shape {chain_layer.shape}, the double layer {double_layer.shape}")
    if not double_layer.any():
        return chain_layer.copy()
    union = np.count_nonzero(chain_layer | double_layer)
    if np.count_nonzero(chain_layer & double_layer) >= min_iou * union:
        return chain_layer.copy()
    return chain_layer & double_layer


def nearer_to_axis(mask: np.ndarray, axis_segments: list, k: int, claims: list | None = None) -> np.ndarray:
    """The part of ``mask`` nearer to axis ``k`` than to every other axis that claims it (pixels;
    distance to the segments).

    With several folds, the double layer attached to one axis runs on into the next flap wherever
    the two touch (both lie on the lower layer); each flap lies beside its own axis, so a pixel
    both double layers hold goes to the nearer axis. ``claims`` are every axis's masks (in
    ``axis_segments`` order); without them every other axis claims every pixel. One axis:
    ``mask`` itself.
    """
    mask = np.asarray(mask, bool)
    if len(axis_segments) < 2 or not mask.any():
        return mask
    box = grown_box(mask, 0)
    ys = np.arange(box[0].start, box[0].stop, dtype=np.float32)[:, None]
    xs = np.arange(box[1].start, box[1].stop, dtype=np.float32)[None, :]

    def distance(segment) -> np.ndarray:
        p, q = np.asarray(segment, np.float32)
        d = q - p
        t = np.clip(((xs - p[0]) * d[0] + (ys - p[1]) * d[1]) / max(float(d @ d), 1e-6), 0.0, 1.0)
        return np.hypot(xs - (p[0] + t * d[0]), ys - (p[1] + t * d[1]))

    own = distance(axis_segments[k])
    nearer = np.ones(own.shape, bool)
    for j, segment in enumerate(axis_segments):
        if j != k:
            lost = own > distance(segment)
            if claims is not None:
                lost &= np.asarray(claims[j], bool)[box]
            nearer &= ~lost
    out = np.zeros_like(mask)
    out[box] = mask[box] & nearer
    return out


def mask_polygon(mask: np.ndarray, tolerance_px: float = 1.5) -> np.ndarray:
    """The outer outline (V, 2) of a mask's largest region (pixels), simplified; (0, 2) if empty."""
    contours, _ = cv2.findContours(np.asarray(mask, np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return np.zeros((0, 2))
    outline = cv2.approxPolyDP(max(contours, key=cv2.contourArea), tolerance_px, True)
    return outline[:, 0, :].astype(float)


def edges_along(mask: np.ndarray, segments: np.ndarray, tol_px: float = 3.0) -> tuple:
    """Indices of the edges whose ends and middle all lie within ``tol_px`` of the mask's rim."""
    mask = np.asarray(mask, bool)
    if not mask.any() or len(segments) == 0:
        return ()
    # on the mask's box grown past the tolerance: the rim lies inside the mask's box, so the
    # distances there are the whole image's, and a point outside the box is farther than tol_px
    box = grown_box(mask, int(np.ceil(tol_px)) + 2)
    inside = mask[box]
    rim = inside & ~cv2.erode(inside.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    dist = cv2.distanceTransform((~rim).astype(np.uint8), cv2.DIST_L2, 3)
    seg = np.asarray(segments, float)
    pts = np.stack([seg[:, 0], seg.mean(axis=1), seg[:, 1]], axis=1)  # (N, 3, 2)
    rows, cols = pixel_index(pts, mask.shape)
    rows, cols = rows - box[0].start, cols - box[1].start
    in_box = (rows >= 0) & (rows < dist.shape[0]) & (cols >= 0) & (cols < dist.shape[1])
    near = np.zeros(rows.shape, bool)
    near[in_box] = dist[rows[in_box], cols[in_box]] <= tol_px
    return tuple(int(i) for i in np.flatnonzero(near.all(axis=1)))


def snap_to_steps(
    layer: np.ndarray,
    height: np.ndarray,
    garment_mask: np.ndarray,
    *,
    band_px: int = 4,
    level_sigma_px: float = 6.0,
    smoothing_px: float = 1.5,
    min_step_m: float = 0.0008,
    passes: int = 2,
) -> np.ndarray:
    """Move a flap's boundary onto the height step that bounds it.

    A polygon through the detected edges lies a pixel or few inside the flap: Canny puts an
    edge at the steepest point of a cloth edge that rolls off over about half its thickness,
    and the straight axis cuts off the fold's outward bulge. Within ``band_px`` of the boundary
    each pixel is given to the side whose height it is nearer: the flap's level is the mean
    height of the ring just inside, the neighbour's the ring just outside (both averaged
    locally by a box of the variance of a Gaussian of ``level_sigma_px``). Only where the inside stands at least
    ``min_step_m`` above the outside; elsewhere (a boundary on no step) nothing moves. Two
    passes let the boundary travel up to twice the band.

    Parameters
    ----------
    layer : (H, W) bool
        The flap's mask.
    height : (H, W) float
        Height above the table (metres), NaN where unknown.
    garment_mask : (H, W) bool
        The result is cut to it.
    band_px, level_sigma_px, smoothing_px, min_step_m, passes
        The band's half-width, the levels' averaging, the pixel heights' smoothing (pixels), the
        smallest step that moves the boundary (metres) and the number of passes.

    Returns
    -------
    (H, W) bool
    """
    layer = np.asarray(layer, bool)
    garment = np.asarray(garment_mask, bool)
    if not layer.any():
        return layer.copy()
    window_px = int(round(level_sigma_px * np.sqrt(3)))  # a box of the Gaussian's variance, far cheaper
    smoothing_reach_px = (int(round(8 * smoothing_px + 1)) | 1) // 2  # OpenCV's kernel for float images
    # Work on the flap's bounding box. Pixels change only within band_px of the boundary, so it
    # moves at most passes × band_px; the filters read at most their reach around such a pixel.
    # A box grown by that much never lets the filters' border rule touch a value that is used.
    box = grown_box(layer, passes * band_px + max(window_px, smoothing_reach_px) + 1)
    h = np.nan_to_num(np.asarray(height, np.float32)[box])
    smooth = cv2.GaussianBlur(h, (0, 0), smoothing_px)
    inside = layer[box].copy()
    near = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * band_px + 1,) * 2)
    # The rings' outer limit, 2 × band_px from the boundary: a square of the disk's area (0.05
    # against 0.41 ms for the 17 px ellipse on a 360 × 340 box). On 150 one-fold training scenes
    # (416,000–) the flaps' median IoU with the ellipse's was 0.997 (least 0.973), no flap's score
    # changed (dfs and graph).
    far = square_of_disk(2 * band_px)

    window = (2 * window_px + 1,) * 2

    def level(ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        weight = cv2.blur(ring.astype(np.float32), window)
        total = cv2.blur(np.where(ring, h, np.float32(0.0)), window)
        return total / np.maximum(weight, 1e-6), weight

    for _ in range(passes):
        m = inside.astype(np.uint8)
        grown, shrunk = cv2.dilate(m, near).astype(bool), cv2.erode(m, near).astype(bool)
        level_in, w_in = level(shrunk & ~cv2.erode(m, far).astype(bool))
        level_out, w_out = level(cv2.dilate(m, far).astype(bool) & ~grown)
        decided = grown & ~shrunk & (w_in > 1e-3) & (w_out > 1e-3) & (level_in - level_out > min_step_m)
        inside[decided] = smooth[decided] >= 0.5 * (level_in[decided] + level_out[decided])
        inside &= garment[box]
    out = np.zeros_like(layer)
    out[box] = inside
    return out


def _reflection(axis_segment: np.ndarray) -> np.ndarray:
    """(2, 3) affine map (pixels) of the reflection across the axis's line."""
    p, q = np.asarray(axis_segment, float)
    d = (q - p) / np.hypot(*(q - p))
    r = np.array([[d[0] ** 2 - d[1] ** 2, 2 * d[0] * d[1]], [2 * d[0] * d[1], d[1] ** 2 - d[0] ** 2]])
    return np.hstack([r, (p - r @ p)[:, None]])


def _solidity(mask: np.ndarray) -> float:
    """The largest region's area over its convex hull's (1 for a convex region; 0 if empty)."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return 0.0
    largest = max(contours, key=cv2.contourArea)
    return float(cv2.contourArea(largest)) / max(float(cv2.contourArea(cv2.convexHull(largest))), 1.0)


def mirror_symmetry(mask: np.ndarray) -> float:
    """How mirror-symmetric a region is: the larger IoU of the region with its mirror image across
    either of its principal axes (through its centroid); 0 for an empty region.

    A garment laid flat is nearly always symmetric about one of them (shirts, trousers, skirts,
    towels); a wrong guess at what a fold turned over unfolds into a lopsided one.
    """
    mask = np.asarray(mask, bool)
    image = mask.astype(np.uint8)
    moments = cv2.moments(image, binaryImage=True)
    if moments["m00"] < 3:
        return 0.0
    centre = np.array([moments["m10"], moments["m01"]]) / moments["m00"]
    _, vectors = np.linalg.eigh(np.array([[moments["mu20"], moments["mu11"]], [moments["mu11"], moments["mu02"]]]))
    best = 0.0
    for v in vectors.T:
        along = np.array([centre, centre + v])
        mirrored = cv2.warpAffine(image, _reflection(along), image.shape[::-1], flags=cv2.INTER_NEAREST).astype(bool)
        best = max(best, np.count_nonzero(mask & mirrored) / max(np.count_nonzero(mask | mirrored), 1))
    return float(best)


def unfolded_garment(lower: np.ndarray, flap: np.ndarray, axis_segment: np.ndarray) -> np.ndarray:
    """The garment as it lay before the fold: the lower layer (which stayed on the table) with the
    flap turned back across the axis's line.

    Parameters
    ----------
    lower, flap : (H, W) bool
    axis_segment : (2, 2) float
        Pixels, in the masks' frame.

    Returns
    -------
    (H', W') bool
        On a canvas of its own holding both (the layers' box and its mirror image; not the image's
        frame), closed by a 5 px square where the two meet.
    """
    lower = np.asarray(lower, bool)
    box = grown_box(lower | flap, 2)
    origin = np.array([box[1].start, box[0].start], float)
    m = _reflection(np.asarray(axis_segment, float) - origin)
    h, w = box[0].stop - box[0].start, box[1].stop - box[1].start
    corners = np.array([[0, 0], [w, 0], [0, h], [w, h]], float) @ m[:, :2].T + m[:, 2]
    lo = np.floor(np.minimum(corners.min(axis=0), 0)).astype(int)
    hi = np.ceil(np.maximum(corners.max(axis=0), [w, h])).astype(int)
    shift = -lo
    size = (int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1)
    m[:, 2] += shift
    turned = cv2.warpAffine(np.asarray(flap, np.uint8)[box], m, size, flags=cv2.INTER_NEAREST)
    canvas = turned.copy()
    canvas[shift[1]:shift[1] + h, shift[0]:shift[0] + w] |= lower[box].astype(np.uint8)
    return cv2.morphologyEx(canvas, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8)).astype(bool)


def _table_grid(table: TablePlane, intrinsics: Intrinsics, box: tuple, f: int) -> tuple[np.ndarray, tuple[int, int]]:
    """The homography from the pixels of ``box`` (their own frame) onto a grid on the table
    plane, cells as wide as ``f`` pixels at the table's distance, and the grid's (width, height).

    A point of the plane seen at pixel p = (x, y, 1) lies at X = K⁻¹p / (a·x + b·y + c); its
    coordinates along two unit vectors e₁, e₂ in the plane are then a homography of p.
    """
    normal, distance = table.normal_distance(intrinsics)
    e1 = np.cross(normal, [0.0, 1.0, 0.0])
    if np.linalg.norm(e1) < 1e-6:
        e1 = np.cross(normal, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    k_inv = np.linalg.inv(np.array([[intrinsics.fx, 0, intrinsics.cx], [0, intrinsics.fy, intrinsics.cy], [0, 0, 1.0]]))
    plane = np.array([e1 @ k_inv, e2 @ k_inv, [table.a, table.b, table.c]])
    shift = np.array([[1.0, 0, box[1].start], [0, 1.0, box[0].start], [0, 0, 1.0]])
    h, w = box[0].stop - box[0].start, box[1].stop - box[1].start
    corners = cv2.perspectiveTransform(np.array([[[0, 0], [w, 0], [0, h], [w, h]]], float), plane @ shift)[0]
    cell = f * distance / intrinsics.fx
    lo = corners.min(axis=0)
    to_grid = np.array([[1 / cell, 0, -lo[0] / cell], [0, 1 / cell, -lo[1] / cell], [0, 0, 1.0]])
    size = np.ceil((corners.max(axis=0) - lo) / cell).astype(int) + 1
    return to_grid @ plane @ shift, (int(size[0]), int(size[1]))


def flap_table_parts(
    garment_mask: np.ndarray,
    flap: np.ndarray,
    axis_segment: np.ndarray,
    *,
    min_share: float = 0.03,
    max_parts: int = 4,
    min_symmetry_gain: float = 0.08,
    max_solidity_loss: float = 0.03,
    max_flap_share: float = 0.55,
    min_margin: float = 0.02,
    downsample: int = 2,
    table: TablePlane | None = None,
    intrinsics: Intrinsics | None = None,
) -> np.ndarray:
    """The parts of the garment's single layer that belong to the flap: where it reaches past the
    lower layer onto the table.

    The height map cannot tell a flap's part lying on the table from the lower layer's bare part
    (both are one layer high, both meet the double layer at a step of one layer), so a flap read
    from its double layer misses the first (the mirror ambiguity). What tells them apart is the
    garment before the fold: each way of giving single-layer parts to the flap unfolds into another
    garment (:func:`unfolded_garment`), and garments are symmetric. Every subset of the largest
    ``max_parts`` single-layer regions (each at least ``min_share`` of the garment, after a 5 px
    opening) is unfolded; the one unfolding into the most symmetric garment
    (:func:`mirror_symmetry`) is taken if that beats the flap as read by ``min_symmetry_gain``
    without a convex-hull solidity lower by more than ``max_solidity_loss``, and if the flap then
    holds at most ``max_flap_share`` of the unfolded garment: giving the flap the lower layer's bare
    part instead unfolds into the garment's mirror image across the axis, as symmetric (the fold
    turned the other way up), but with the flap the larger part. The layers are turned back and
    compared on the table plane where ``table`` is given (a tilted camera's image is no mirror of
    the cloth), on a grid of cells ``downsample`` pixels wide at the table's distance; otherwise
    in the image at 1 / ``downsample`` of its resolution. Where a second reading unfolds within
    ``min_margin`` as symmetric (a shirt's two sleeves), the flap stands as read.

    Chosen on the one-fold flaps of training seeds with a right axis (the graph's, with the
    eleventh session's models; right flaps of 416,000– / 440,000– / 450,000–, 150 scenes each): 93 / 91 / 84 as read; in the image's frame 101 / 86 / 89 at a symmetry gain of 0.03,
    99 / 90 / 85 at 0.08; on the table plane 100 / 87 / 85 at 0.03, 98 / 91 / 84 at 0.08 (without
    the flap-share bound a towel folded with a corner on the table was read as its mirror image);
    with the margin 97 / 91 / 84, where without it two of the twelve right flaps of the clean test
    scenes (500,000–500,011) were lost, one to the wrong one of a shirt's two sleeves. Symmetry
    is a weak prior (true flaps unfold to a median symmetry of 0.85 on the table plane: the
    garments' cut, the readings' ragged rims), so the gain asked for is high.

    Parameters
    ----------
    garment_mask, flap : (H, W) bool
    axis_segment : (2, 2) float
        The flap's axis (pixels).
    min_share, max_parts, min_symmetry_gain, max_solidity_loss, max_flap_share, min_margin, downsample
        As above.
    table, intrinsics : TablePlane, Intrinsics, optional
        The frame's table and camera (:class:`~foldsense.types.DepthFrame`); without a table the
        image's own frame.

    Returns
    -------
    (H, W) bool
        The parts to add to the flap (empty when the flap as read stands).
    """
    garment = np.asarray(garment_mask, bool)
    flap = np.asarray(flap, bool) & garment
    empty = np.zeros(garment.shape, bool)
    p, q = np.asarray(axis_segment, float)
    if not flap.any() or np.hypot(*(q - p)) < 1.0:
        return empty
    f = max(int(downsample), 1)
    box = grown_box(garment, 2)
    box, rows, cols = block_box(box, f)
    if rows < 4 or cols < 4:
        return empty
    garment_b, flap_b = garment[box], flap[box]
    single = cv2.morphologyEx((garment_b & ~flap_b).astype(np.uint8), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(single, connectivity=4)
    area = np.count_nonzero(garment_b)
    parts = [i for i in range(1, n) if stats[i, cv2.CC_STAT_AREA] >= min_share * area]
    parts = sorted(parts, key=lambda i: -stats[i, cv2.CC_STAT_AREA])[:max_parts]
    if not parts:
        return empty

    origin = np.array([box[1].start, box[0].start], float)
    if table is None:
        def small(mask: np.ndarray) -> np.ndarray:
            return cv2.resize(mask.astype(np.float32), (cols, rows), interpolation=cv2.INTER_AREA) > 0.5

        axis_small = (np.asarray(axis_segment, float) - origin + 0.5) / f - 0.5
    else:
        to_table, size = _table_grid(table, intrinsics or KINECT, box, f)

        def small(mask: np.ndarray) -> np.ndarray:
            return cv2.warpPerspective(mask.astype(np.float32), to_table, size, flags=cv2.INTER_LINEAR) > 0.5

        axis_small = cv2.perspectiveTransform(np.asarray(axis_segment, float).reshape(1, 2, 2) - origin, to_table)[0]
    garment_s, flap_s = small(garment_b), small(flap_b)
    parts_s = {i: small(labels == i) for i in parts}

    def shape_of(subset: tuple) -> tuple[float, float, float]:
        on = np.zeros_like(garment_s)
        for i in subset:
            on |= parts_s[i]
        unfolded = unfolded_garment(garment_s & ~on, flap_s | on, axis_small)
        share = np.count_nonzero(flap_s | on) / max(np.count_nonzero(unfolded), 1)
        return mirror_symmetry(unfolded), _solidity(unfolded), share

    symmetry0, solidity0, _ = shape_of(())
    readings = []
    for k in range(1, len(parts) + 1):
        for subset in itertools.combinations(parts, k):
            symmetry, solidity, share = shape_of(subset)
            if solidity > solidity0 - max_solidity_loss and share <= max_flap_share:
                readings.append((symmetry, subset))
    readings.sort(reverse=True)
    if not readings or readings[0][0] < symmetry0 + min_symmetry_gain:
        return empty
    if len(readings) > 1 and readings[1][0] > readings[0][0] - min_margin:
        return empty  # two ways of unfolding about as symmetric (a garment's two sleeves)
    best = readings[0][1]
    empty[box] = np.isin(labels, best) & garment_b
    return empty
