"""Stage 2: depth → oriented edges.

The paper's preprocessing: a bilateral filter on the height map, Canny, DBSCAN clustering of the
edge pixels, Douglas–Peucker line simplification, and short segments dropped. Each segment is then
oriented by its two side heights so that, walking p → q, the higher (nearer) side is on the left as
the image is displayed — ``pq/|pq| = û × ẑ`` with û pointing from the far side to the near side and
ẑ the table normal towards the camera, which in image coordinates (y down) is ``pq = (-u_y, u_x)``.

Side heights are the mean height above the table of two rectangles along the segment, one on each
side (the segment's length × ``side_width_px``, the paper's 10 px); the primed heights set the
table's pixels to zero (the paper's D'), and a segment whose lower side is mostly table is an
*outline* edge.

DBSCAN on a pixel grid with ε = 1.5 px and ``min_samples = 2`` is exactly "8-connected components
of at least two pixels": every pixel with a neighbour is a core point and its ε-neighbourhood is
its 8-neighbourhood. It is computed that way (``cv2.connectedComponents``) because it is two
orders of magnitude faster than a generic DBSCAN on the same points; a test checks the two agree.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from .raster import grown_box, pixel_index
from .types import DepthFrame, readonly

__all__ = ["EdgeParams", "Edges", "detect_edges", "cluster_edge_pixels", "side_heights"]


@dataclass(frozen=True, slots=True)
class EdgeParams:
    """Knobs of the edge stage. Heights in metres, lengths in pixels unless ``*_frac``.

    Attributes
    ----------
    presmooth_sigma_px : float
        Gaussian smoothing before the bilateral filter (pixels, 0 = none). A tilted table's
        quantisation steps are a sawtooth of period P along its slope; a Gaussian of sigma
        ≈ P/3 all but removes it while a single cloth step stays a step.
    bilateral_diameter_px, bilateral_sigma_space_px : float
        Bilateral filter neighbourhood (pixels).
    bilateral_sigma_height_m : float
        Bilateral filter range sigma (metres of height): steps much larger than this are kept.
    canny_low_m_per_px, canny_high_m_per_px : float
        Canny hysteresis thresholds on the height gradient (metres per pixel).
    search_margin_px : int
        Edges are looked for inside the garment mask grown by this many pixels; the table's
        banding and speckle elsewhere never reach the junction stage.
    dbscan_eps_px : float
        DBSCAN radius on the pixel grid; 1.5 px is the 8-neighbourhood (see the module notes).
    dbscan_min_samples : int
        DBSCAN core-point count (including the point).
    min_cluster_px : int
        Clusters with fewer edge pixels are noise.
    dp_epsilon_frac, dp_epsilon_min_px : float
        Douglas–Peucker tolerance: this fraction of the garment's horizontal extent ``max_dx``,
        but at least ``dp_epsilon_min_px``. The floor matters for garments under ~375 px wide
        (far cameras, small garments): at 2 px the sensor's jitter along a cloth edge cut the
        outline into runs of short segments (median outline edge 17.5 px at 1.0–1.3 m against
        37.8 px at 0.7–1.0 m, training seeds 477,000–477,039), each corner another way to start
        or end an axis. Read through the shipped models of the time (dfs, training seeds), 2 → 3
        px took the one-fold axes from 65 to 72 of 100 at 1.0–1.3 m (477,000–; flaps 39 → 44),
        86 → 89 (400,000–) and 94 → 93 (440,000–) of 100 at the default distances, two folds
        both right 80 → 85 of 100 (411,000–), an unknown count's one-fold exact sets 66 → 69 of
        100 (420,100–) and unfolded garments without an axis 137 → 138 of 150 (425,000–); 4 px
        read 70 / 94 at 477,000– / 440,000–. With the four models retrained on 3 px (dfs / graph,
        against 2 px and the models before): 440,000– axes 139 / 140 → 139 / 139 of 150, flaps
        81 / 87 → 84 / 89; two folds both 80 / 80 → 84 / 84; the unknown count's one fold 66 / 62 →
        68 / 66; 477,000– 65 / 64 → 70 / 70; unfolded 137 / 137 → 134 / 135 of 150.
    min_length_frac, min_length_px : float
        The paper's l_min: shorter segments are dropped (fraction of ``max_dx``, floor in px).
    side_width_px : float
        Width w of each side rectangle (the paper's 10 px).
    side_gap_px : float
        Gap between the segment and its side rectangles, past the blur of the step.
    outline_table_fraction : float
        A segment is an outline edge when at least this fraction of its lower side is table.
    """

    presmooth_sigma_px: float = 3.0
    bilateral_diameter_px: int = 7
    bilateral_sigma_height_m: float = 0.003
    bilateral_sigma_space_px: float = 1.5
    canny_low_m_per_px: float = 0.0003
    canny_high_m_per_px: float = 0.0006
    search_margin_px: int = 6
    dbscan_eps_px: float = 1.5
    dbscan_min_samples: int = 2
    min_cluster_px: int = 8
    dp_epsilon_frac: float = 0.008
    dp_epsilon_min_px: float = 3.0
    min_length_frac: float = 0.03
    min_length_px: float = 8.0
    side_width_px: float = 10.0
    side_gap_px: float = 2.0
    outline_table_fraction: float = 0.5

    def __post_init__(self) -> None:
        if not 1.0 <= self.dbscan_eps_px < 2.0:
            raise ValueError(
                f"dbscan_eps_px must be in [1, 2) (the 8-neighbourhood of the pixel grid), got {self.dbscan_eps_px}"
            )
        if self.canny_low_m_per_px > self.canny_high_m_per_px:
            raise ValueError("canny_low_m_per_px must not exceed canny_high_m_per_px")


@dataclass(frozen=True, slots=True)
class Edges:
    """Oriented edge segments of one frame.

    Attributes
    ----------
    segments : (N, 2, 2) float64
        Segment ends ((x_p, y_p), (x_q, y_q)) in pixels, oriented so that the higher side is on
        the left of p → q as displayed.
    near_height, far_height : (N,) float64
        Mean height above the table (metres) of the higher and the lower side rectangle; a side
        with no valid reading at all (a sensor shadow beside a step) takes its masked value.
    near_height_masked, far_height_masked : (N,) float64
        The same with table pixels counted as 0 (the paper's primed depths).
    outline : (N,) bool
        The lower side is table: an edge of the garment's outline.
    cluster : (N,) int64
        The edge-pixel cluster (one Canny curve) each segment was simplified from; consecutive
        segments of a cluster share an end.
    max_dx : float
        The garment's horizontal extent (pixels), the scale of the relative thresholds.
    params : EdgeParams
    """

    segments: np.ndarray
    near_height: np.ndarray
    far_height: np.ndarray
    near_height_masked: np.ndarray
    far_height_masked: np.ndarray
    outline: np.ndarray
    cluster: np.ndarray
    max_dx: float
    params: EdgeParams = field(default_factory=EdgeParams)

    def __len__(self) -> int:
        return int(self.segments.shape[0])

    @property
    def step(self) -> np.ndarray:
        """Height difference across each edge (metres, ≥ 0)."""
        return self.near_height - self.far_height

    @property
    def length(self) -> np.ndarray:
        """Segment lengths (pixels)."""
        d = self.segments[:, 1] - self.segments[:, 0]
        return np.hypot(d[:, 0], d[:, 1])

    def __repr__(self) -> str:
        return f"Edges(n={len(self)}, outline={int(self.outline.sum())}, max_dx={self.max_dx:.0f} px)"


def cluster_edge_pixels(edge_mask: np.ndarray, eps_px: float = 1.5, min_samples: int = 2) -> np.ndarray:
    """DBSCAN of the edge pixels of a binary image on its pixel grid.

    Parameters
    ----------
    edge_mask : (H, W) bool or uint8
        Edge pixels.
    eps_px : float
        DBSCAN radius, in [1, 2): the 8-neighbourhood.
    min_samples : int
        Points (including itself) a core point needs within ``eps_px``.

    Returns
    -------
    (H, W) int32
        Cluster label per pixel: -1 for non-edge and noise pixels, 0… for clusters.
    """
    mask = (np.asarray(edge_mask) > 0).astype(np.uint8)
    if eps_px < np.sqrt(2.0):  # 4-neighbourhood
        connectivity, kernel = 4, np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.float32)
    else:
        connectivity, kernel = 8, np.ones((3, 3), np.float32)
    neighbours = cv2.filter2D(mask.astype(np.float32), -1, kernel, borderType=cv2.BORDER_CONSTANT)
    core = (mask > 0) & (neighbours >= min_samples - 0.5)
    _, core_labels = cv2.connectedComponents(core.astype(np.uint8), connectivity=connectivity)
    labels = core_labels.astype(np.int32) - 1  # -1 where not core
    # border points join the cluster of a core point within eps (the first such, as DBSCAN does)
    border = (mask > 0) & ~core
    if border.any():
        padded = np.pad(labels, 1, constant_values=-1)
        ys, xs = np.nonzero(border)
        offsets = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if kernel[dy + 1, dx + 1] and (dy or dx)]
        for dy, dx in offsets:
            cand = padded[ys + 1 + dy, xs + 1 + dx]
            take = (labels[ys, xs] < 0) & (cand >= 0)
            labels[ys[take], xs[take]] = cand[take]
    return labels


def _segments_from_clusters(labels: np.ndarray, epsilon: float, min_cluster_px: int) -> tuple[np.ndarray, np.ndarray]:
    """Douglas–Peucker polylines of every cluster, as (M, 2, 2) segments and their cluster ids."""
    counts = np.bincount(labels[labels >= 0].ravel())
    keep = np.flatnonzero(counts >= min_cluster_px)
    mask = np.isin(labels, keep).astype(np.uint8)
    contours, _ = cv2.findContours(mask, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    segs, ids = [], []
    for contour in contours:
        if len(contour) < 4:
            continue
        x0, y0 = contour[0, 0]
        poly = cv2.approxPolyDP(contour, epsilon, closed=True)[:, 0, :].astype(np.float64)
        if len(poly) < 2:
            continue
        ends = np.stack([poly, np.roll(poly, -1, axis=0)], axis=1)
        segs.append(ends)
        ids.append(np.full(len(ends), labels[y0, x0]))
    if not segs:
        return np.zeros((0, 2, 2)), np.zeros(0, np.int64)
    return np.concatenate(segs), np.concatenate(ids).astype(np.int64)


def _drop_duplicates(segs: np.ndarray, ids: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Remove segments lying along a longer one (a thin curve's contour runs out and back)."""
    n = len(segs)
    if n < 2:
        return segs, ids
    length = np.hypot(*(segs[:, 1] - segs[:, 0]).T)
    lo, hi = segs.min(axis=1), segs.max(axis=1)  # (n, 2) bounding boxes
    # j can lie along i only if j's box lies inside i's grown by tol: test those pairs alone
    inside = ((lo[None, :, :] >= lo[:, None, :] - tol) & (hi[None, :, :] <= hi[:, None, :] + tol)).all(axis=2)
    np.fill_diagonal(inside, False)
    i, j = np.nonzero(inside)
    a, ab = segs[i, 0], segs[i, 1] - segs[i, 0]
    probes = np.stack([segs[j, 0], 0.5 * (segs[j, 0] + segs[j, 1]), segs[j, 1]], axis=1)  # (P, 3, 2)
    ap = probes - a[:, None, :]
    t = np.clip((ap * ab[:, None, :]).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-9)[:, None], 0.0, 1.0)
    closest = a[:, None, :] + t[..., None] * ab[:, None, :]
    covered = (np.hypot(*(probes - closest).transpose(2, 0, 1)) <= tol).all(axis=1)  # j lies along i
    longer = (length[i] > length[j]) | ((length[i] == length[j]) & (i < j))
    drop = np.zeros(n, bool)
    drop[j[covered & longer]] = True
    return segs[~drop], ids[~drop]


def _side_pixels(segments: np.ndarray, shape: tuple[int, int], width_px: float, gap_px: float, samples: int) -> tuple:
    """Flat pixel indices (N, K) of the rectangles left and right of each segment (as displayed)."""
    p, q = segments[:, 0], segments[:, 1]
    d = q - p
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
    left = np.stack([d[:, 1], -d[:, 0]], axis=1) / length[:, None]
    t = (np.arange(samples) + 0.5) / samples
    rows = max(2, int(round(width_px / 2)))
    s = gap_px + (np.arange(rows) + 0.5) / rows * width_px
    along = p[:, None, :] + t[None, :, None] * d[:, None, :]  # (N, T, 2)
    w = shape[1]
    out = []
    for sign in (1.0, -1.0):
        pts = along[:, :, None, :] + sign * s[None, None, :, None] * left[:, None, None, :]  # (N, T, R, 2)
        yi, xi = pixel_index(pts, shape)
        out.append((yi * w + xi).reshape(len(segments), samples * rows))
    return out[0], out[1]


def _mean_at(values: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Mean of ``values`` over each row of flat ``pixels``, skipping NaN (NaN if none is left)."""
    return _row_means(values.ravel()[pixels])


def _row_means(vals: np.ndarray) -> np.ndarray:
    """Mean of each row of sampled values, skipping NaN (NaN if none is left)."""
    good = np.isfinite(vals)
    count = good.sum(axis=1)
    total = np.where(good, vals, 0.0).sum(axis=1)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def side_heights(height: np.ndarray, segments: np.ndarray, width_px: float, gap_px: float, samples: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``height`` in the rectangles left and right of each segment (as displayed).

    Parameters
    ----------
    height : (H, W) float
        Height above the table (metres); NaN pixels are skipped.
    segments : (N, 2, 2) float
        Segment ends in pixels.
    width_px, gap_px : float
        Rectangle width, and its distance from the segment.
    samples : int
        Sample points along the segment per rectangle row.

    Returns
    -------
    left, right : (N,) float
        Mean heights (NaN if a rectangle has no valid pixel).
    """
    if len(segments) == 0:
        return np.zeros(0), np.zeros(0)
    left, right = _side_pixels(segments, height.shape, width_px, gap_px, samples)
    return _mean_at(height, left), _mean_at(height, right)


def _filled(height: np.ndarray, valid: np.ndarray, sigmas_px: tuple = (2.0, 6.0, 18.0)) -> np.ndarray:
    """``height`` (float32) with its missing pixels filled from the valid ones around them.

    Normalised Gaussian convolution at growing scales; what none reaches is 0 (the table). A hole
    left at 0 would put a depth step around every blob of missing pixels on the cloth.
    """
    valid = valid & np.isfinite(height)
    out = np.where(valid, height, 0.0).astype(np.float32)
    for sigma in sigmas_px:
        if valid.all():
            break
        num = cv2.GaussianBlur(np.where(valid, out, 0.0).astype(np.float32), (0, 0), sigma)
        den = cv2.GaussianBlur(valid.astype(np.float32), (0, 0), sigma)
        fill = ~valid & (den > 1e-3)
        out[fill] = num[fill] / den[fill]
        valid = valid | fill
    return out


def detect_edges(frame: DepthFrame, /, params: EdgeParams = EdgeParams()) -> Edges:
    """Oriented edge segments of a prepared depth frame.

    Parameters
    ----------
    frame : DepthFrame
        The output of :func:`foldsense.prepare_depth`.
    params : EdgeParams

    Returns
    -------
    Edges
        Possibly empty (a garment with no visible depth edge).
    """
    # Everything below works on the garment's bounding box, grown by the search margin and the
    # filters' reach: the same result as on the whole image, at a fraction of the pixels.
    pad = params.search_margin_px + int(np.ceil(3 * params.presmooth_sigma_px)) + params.bilateral_diameter_px + 2
    box = grown_box(frame.garment_mask, pad)
    y0, x0 = box[0].start, box[1].start
    height = _filled(frame.height[box], frame.valid[box])
    if params.presmooth_sigma_px > 0:
        height = cv2.GaussianBlur(height, (0, 0), params.presmooth_sigma_px)
    smooth = cv2.bilateralFilter(height, params.bilateral_diameter_px, params.bilateral_sigma_height_m, params.bilateral_sigma_space_px)
    # Canny on the height gradient in 16-bit fixed point (0.01 mm per pixel per unit; a 3×3
    # Sobel reads 8× the gradient), so its thresholds are physical
    scale = 1e5 / 8.0
    dx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3) * scale
    dy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3) * scale
    lim = np.iinfo(np.int16).max
    edges = cv2.Canny(
        np.clip(dx, -lim, lim).astype(np.int16), np.clip(dy, -lim, lim).astype(np.int16),
        params.canny_low_m_per_px * 1e5, params.canny_high_m_per_px * 1e5, L2gradient=True,
    )
    grown = cv2.dilate(frame.garment_mask[box].astype(np.uint8), np.ones((2 * params.search_margin_px + 1,) * 2, np.uint8))
    edges[grown == 0] = 0

    max_dx = frame.max_dx
    labels = cluster_edge_pixels(edges, params.dbscan_eps_px, params.dbscan_min_samples)
    epsilon = max(params.dp_epsilon_min_px, params.dp_epsilon_frac * max_dx)
    segs, ids = _segments_from_clusters(labels, epsilon, params.min_cluster_px)
    segs = segs + np.array([x0, y0], dtype=np.float64)
    segs, ids = _drop_duplicates(segs, ids, tol=epsilon + 1.0)
    lengths = np.hypot(*(segs[:, 1] - segs[:, 0]).T) if len(segs) else np.zeros(0)
    keep = lengths >= max(params.min_length_px, params.min_length_frac * max_dx)
    segs, ids = segs[keep], ids[keep]

    # the side rectangles are sampled once; orienting a segment only swaps its two sides
    px_left, px_right = _side_pixels(segs, frame.height.shape, params.side_width_px, params.side_gap_px, 12)

    # every value is read at the sampled pixels only (the same numbers as on whole images)
    height, on_cloth, garment = frame.height.ravel(), (frame.garment_mask & frame.valid).ravel(), frame.garment_mask.ravel()

    def near_far(at, flip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        left, right = _row_means(at(px_left)), _row_means(at(px_right))
        return np.where(flip, right, left), np.where(flip, left, right)

    left, right = _row_means(height[px_left]), _row_means(height[px_right])
    flip = np.nan_to_num(left, nan=-np.inf) < np.nan_to_num(right, nan=-np.inf)
    segs[flip] = segs[flip][:, ::-1]
    near, far = np.where(flip, right, left), np.where(flip, left, right)
    near_m, far_m = near_far(lambda px: np.where(on_cloth[px], height[px], 0.0), flip)
    near, far = np.where(np.isfinite(near), near, near_m), np.where(np.isfinite(far), far, far_m)
    on_garment = near_far(lambda px: garment[px].astype(np.float64), flip)[1]
    outline = on_garment <= 1.0 - params.outline_table_fraction
    return Edges(
        segments=readonly(segs),
        near_height=readonly(near),
        far_height=readonly(far),
        near_height_masked=readonly(near_m),
        far_height_masked=readonly(far_m),
        outline=readonly(outline),
        cluster=readonly(ids),
        max_dx=max_dx,
        params=params,
    )
