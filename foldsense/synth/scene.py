"""Synthetic scenes: a folded garment on a table, seen by a Kinect-type sensor, with ground truth.

:func:`make_scene` draws one scene from a seed: the camera (0.70–1.00 m above a table tilted
by up to ``tilt_max_deg``), a garment outline, its folds, thickness and decorations, wrinkles,
and the sensor's artefacts; it returns a :class:`Scene` holding the depth image and complete
ground truth. :func:`save_scene` / :func:`load_scene` keep a scene as one ``.npz`` file.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
from shapely import affinity
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

from ..types import KINECT, Intrinsics, Label, TablePlane, readonly
from .folding import FoldedGarment, Piece, flat, sample_fold
from .garments import GARMENT_TYPES, GarmentShape, make_garment
from .render import Camera, Decorations, rasterise_surface, render_depth
from .sensor import SensorModel

__all__ = ["SceneConfig", "Scene", "NoiseSource", "make_scene", "save_scene", "load_scene", "SceneError"]


class SceneError(RuntimeError):
    """The generator could not draw a scene satisfying its constraints from this seed."""


@dataclass(frozen=True, slots=True)
class SceneConfig:
    """What the generator draws. Lengths in metres, angles in degrees.

    Attributes
    ----------
    n_folds : int
        0 (unfolded, a negative), 1 or 2.
    sequential : bool
        With two folds, allow the second flap to fold over the first (overlapping layers);
        otherwise the flaps do not overlap and each is fully visible.
    garment_types : tuple of str
        Drawn uniformly.
    size_range : (float, float)
        Longest side of the unfolded garment (metres); shrunk if it cannot fit the view.
    distance_range : (float, float)
        Camera to table (metres).
    tilt_max_deg : float
        Largest angle between the optical axis and the table normal. The real frames have
        1.7° and 10.4°.
    thickness_range : (float, float)
        Cloth thickness per layer (metres), drawn log-uniformly.
    flap_fraction : (float, float)
        One fold: flap area as a fraction of the unfolded garment.
    flap_fraction_two : (float, float)
        Two folds: each flap's fraction.
    wrinkles : float
        Mean number of wrinkle ridges and bumps scale with this (0 = flat cloth, 1 = normal,
        3 = heavy).
    pocket_probability : float
        Chance of one or two pockets or patches.
    trims : bool
        Collars on shirts and waistbands on shorts, skirts and trousers.
    hems : bool
        Thicker bands along the garment's edges.
    fold_bulge : bool
        The flap arching above its flat height next to the fold.
    margin_px : float
        Smallest gap between the garment and the image border (or dead band), pixels.
    intrinsics : Intrinsics
    sensor : SensorModel
    """

    n_folds: int = 1
    sequential: bool = False
    garment_types: tuple[str, ...] = GARMENT_TYPES
    size_range: tuple[float, float] = (0.25, 0.8)
    distance_range: tuple[float, float] = (0.70, 1.00)
    tilt_max_deg: float = 12.0
    thickness_range: tuple[float, float] = (0.0015, 0.015)
    flap_fraction: tuple[float, float] = (0.2, 0.6)
    flap_fraction_two: tuple[float, float] = (0.12, 0.4)
    wrinkles: float = 1.0
    pocket_probability: float = 0.3
    trims: bool = True
    hems: bool = True
    fold_bulge: bool = True
    margin_px: float = 8.0
    intrinsics: Intrinsics = KINECT
    sensor: SensorModel = field(default_factory=SensorModel)

    def __post_init__(self) -> None:
        if self.n_folds not in (0, 1, 2):
            raise ValueError(f"n_folds must be 0, 1 or 2, got {self.n_folds}")
        unknown = set(self.garment_types) - set(GARMENT_TYPES)
        if unknown or not self.garment_types:
            raise ValueError(f"garment_types must be a non-empty subset of {GARMENT_TYPES}, got {self.garment_types}")

    def to_json(self) -> str:
        d = asdict(self)
        return json.dumps(d)

    @classmethod
    def from_json(cls, text: str) -> "SceneConfig":
        d = json.loads(text)
        d["intrinsics"] = Intrinsics(**d["intrinsics"])
        sensor = d["sensor"]
        sensor["band_count"] = tuple(sensor["band_count"])
        sensor["dead_band_px"] = tuple(sensor["dead_band_px"])
        d["sensor"] = SensorModel(**sensor)
        for key in ("garment_types", "size_range", "distance_range", "thickness_range", "flap_fraction", "flap_fraction_two"):
            d[key] = tuple(d[key])
        return cls(**d)


@dataclass(frozen=True, slots=True)
class NoiseSource:
    """Something on the garment that makes depth edges which are neither axis nor layer outline.

    Attributes
    ----------
    kind : str
        "wrinkle" (a ridge), "bump", "pocket" or "trim" (collar or waistband).
    points : (P, 2) float array
        Its polyline (ridges, trims), outline (pockets) or centre (bumps), pixels (x, y).
    """

    kind: str
    points: np.ndarray


@dataclass(frozen=True, slots=True)
class Scene:
    """One synthetic scene and its ground truth. Pixels are (x, y) = (column, row).

    Attributes
    ----------
    depth : (H, W) float32
        What the sensor reports, metres; NaN = no reading.
    depth_true : (H, W) float32
        Noise-free depth, metres.
    garment_mask : (H, W) bool
    layers : (K, H, W) bool
        Visible part of each flap (the cloth turned over by fold k), in fold order.
    lower_mask : (H, W) bool
        Visible part of the lower layer. ``layers`` and ``lower_mask`` are disjoint and cover
        ``garment_mask``.
    axes : (K, 2, 2) float
        Each fold axis as a pixel segment ((x1, y1), (x2, y2)), ends on the garment's outline.
    segments : (M, 2, 2) float
        The visible outline of every layer as pixel segments, oriented so that walking p → q
        the higher side (nearer the camera) is on the left as the image is displayed
        (``pq = (-u_y, u_x)`` for û pointing from the far to the near side).
    segment_labels : (M,) uint8
        :class:`~foldsense.types.Label` of each segment: AXIS, UPPER or LOWER.
    segment_layer : (M,) int8
        The flap a segment bounds (its fold index), or -1 for the lower layer.
    segment_outline : (M,) bool
        True where the segment's lower side is the table (an outline edge of the garment).
    noise_sources : tuple of NoiseSource
    flap_fractions : (K,) float
        Area each fold turned over, as a fraction of the unfolded garment.
    garment_type : str
    size_m : float
        Longest side of the unfolded garment (metres).
    thickness_m : float
        Cloth thickness of one layer (metres).
    table : TablePlane
        True table plane.
    tilt_deg : float
    intrinsics : Intrinsics
    seed : int or None
    config : SceneConfig
    """

    depth: np.ndarray
    depth_true: np.ndarray
    garment_mask: np.ndarray
    layers: np.ndarray
    lower_mask: np.ndarray
    axes: np.ndarray
    segments: np.ndarray
    segment_labels: np.ndarray
    segment_layer: np.ndarray
    segment_outline: np.ndarray
    noise_sources: tuple[NoiseSource, ...]
    flap_fractions: np.ndarray
    garment_type: str
    size_m: float
    thickness_m: float
    table: TablePlane
    tilt_deg: float
    intrinsics: Intrinsics
    seed: int | None
    config: SceneConfig

    @property
    def n_folds(self) -> int:
        return int(self.axes.shape[0])

    @property
    def upper_mask(self) -> np.ndarray:
        """Union of the visible flaps."""
        return self.layers.any(axis=0)

    def __repr__(self) -> str:
        return (
            f"Scene({self.garment_type}, folds={self.n_folds}, size={self.size_m:.2f} m, "
            f"thickness={self.thickness_m * 1e3:.1f} mm, tilt={self.tilt_deg:.1f}°, seed={self.seed})"
        )


def _rotation(angle: float, tx: float = 0.0, ty: float = 0.0, scale: float = 1.0) -> np.ndarray:
    c, s = np.cos(angle) * scale, np.sin(angle) * scale
    return np.array([[c, -s, tx], [s, c, ty], [0.0, 0.0, 1.0]])


def _decorations(garment: GarmentShape, cfg: SceneConfig, thickness: float, rng: np.random.Generator) -> tuple[Decorations, list]:
    size = float(np.ptp(np.asarray(garment.outline.exterior.coords), axis=0).max())
    hem_w = rng.uniform(0.008, 0.025) if cfg.hems else 0.0
    hem_x = rng.uniform(0.2, 0.8) * thickness if cfg.hems else 0.0
    trim = (None, 0.0, 0.0)
    sources = []
    if cfg.trims and garment.trim is not None:
        trim = (garment.trim, rng.uniform(0.015, 0.045), rng.uniform(0.5, 1.5) * thickness + 0.001)
        sources.append(("trim", np.asarray(garment.trim.coords)))
    pockets = []
    if rng.random() < cfg.pocket_probability:
        for _ in range(int(rng.integers(1, 3))):
            w, h = rng.uniform(0.12, 0.25, 2) * size
            inner = garment.outline.buffer(-0.03)
            if inner.is_empty:
                break
            for _ in range(20):
                minx, miny, maxx, maxy = inner.bounds
                c = rng.uniform([minx, miny], [maxx, maxy])
                rect = affinity.rotate(
                    Polygon([(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]),
                    rng.uniform(-15, 15), origin=(0, 0),
                )
                rect = affinity.translate(rect, *c)
                if inner.contains(rect):
                    pockets.append((rect, rng.uniform(0.3, 1.0) * thickness + 0.0005))
                    sources.append(("pocket", np.asarray(rect.exterior.coords)))
                    break
    return Decorations(thickness, hem_w, hem_x, trim, tuple(pockets)), sources


def _fold_garment(garment: GarmentShape, cfg: SceneConfig, rng: np.random.Generator) -> FoldedGarment:
    area = garment.outline.area
    for _ in range(30):
        folded = flat(garment.outline)
        rng_range = cfg.flap_fraction if cfg.n_folds == 1 else cfg.flap_fraction_two
        for _ in range(cfg.n_folds):
            folded = sample_fold(folded, area, rng_range, rng, allow_refold=cfg.sequential)
            if folded is None:
                break
        if folded is not None and all(np.isfinite(f.axis).all() for f in folded.folds):
            return folded
    raise SceneError(f"could not fold a {garment.kind} {cfg.n_folds} times within the flap constraints")


def _place(folded: FoldedGarment, view: Polygon, rng: np.random.Generator) -> tuple[FoldedGarment, float]:
    """Rotate and move the garment to a random pose inside ``view``; shrink it if it cannot fit."""
    foot = folded.footprint
    c = np.array(foot.centroid.coords[0])
    scale = 1.0
    room = view.buffer(0)
    minx, miny, maxx, maxy = room.bounds
    for _ in range(40):
        angle = rng.uniform(0.0, 2.0 * np.pi)
        base = _rotation(angle, scale=scale) @ np.array([[1, 0, -c[0]], [0, 1, -c[1]], [0, 0, 1.0]])
        shape = affinity.affine_transform(foot, [base[0, 0], base[0, 1], base[1, 0], base[1, 1], base[0, 2], base[1, 2]])
        sminx, sminy, smaxx, smaxy = shape.bounds
        for _ in range(30):
            t = rng.uniform([minx - sminx, miny - sminy], [maxx - smaxx, maxy - smaxy]) if (
                maxx - minx > smaxx - sminx and maxy - miny > smaxy - sminy
            ) else None
            if t is None:
                break
            if room.contains(affinity.translate(shape, *t)):
                m = np.array([[1, 0, t[0]], [0, 1, t[1]], [0, 0, 1.0]]) @ base
                return folded.transformed(m), scale
        scale *= 0.93
    raise SceneError("could not fit the garment inside the view")


def _wrinkles(foot, size: float, level: float, rng: np.random.Generator):
    ridges, bumps = [], []
    if level <= 0:
        return ridges, bumps
    minx, miny, maxx, maxy = foot.bounds
    for _ in range(int(rng.poisson(3.0 * level))):
        for _ in range(20):
            start = rng.uniform([minx, miny], [maxx, maxy])
            if foot.contains(Point(start)):
                break
        length = rng.uniform(0.08, 0.35) * size
        direction = rng.uniform(0, 2 * np.pi)
        bend = rng.normal(0.0, 0.25)
        t = np.linspace(0.0, 1.0, 12)[:, None]
        ang = direction + bend * t
        pts = start + np.cumsum(np.hstack([np.cos(ang), np.sin(ang)]) * length / 12, axis=0)
        ridges.append((pts, rng.uniform(0.003, 0.01), rng.uniform(0.001, 0.004) * min(level, 2.0) ** 0.5))
    for _ in range(int(rng.poisson(2.0 * level))):
        centre = rng.uniform([minx, miny], [maxx, maxy])
        bumps.append((centre, rng.uniform(0.015, 0.05), rng.uniform(0.001, 0.004)))
    return ridges, bumps


def _segments(folded: FoldedGarment, surface, camera: Camera, stack_height: float):
    """Labelled, oriented outline segments of every visible layer, in pixels.

    Each segment is projected at the foot of its step: the table for outline segments, one
    cloth layer (``stack_height``) for a flap's edge lying on the layer below.
    """
    covered = None
    regions: dict[int, list] = {}
    for piece in reversed(folded.pieces):  # top first
        vis = piece.shape if covered is None else piece.shape.difference(covered)
        covered = piece.shape if covered is None else covered.union(piece.shape)
        if not vis.is_empty:
            regions.setdefault(piece.moved_by, []).append(vis)
    moved_of_top = np.array([p.moved_by for p in folded.pieces], dtype=np.int16)

    def probe(points: np.ndarray) -> np.ndarray:
        cells = np.round(surface.to_cells(points)).astype(int)
        h, w = surface.top_piece.shape
        inside = (cells[:, 0] >= 0) & (cells[:, 0] < w) & (cells[:, 1] >= 0) & (cells[:, 1] < h)
        out = np.full(len(points), -1, dtype=np.int32)
        out[inside] = surface.top_piece[cells[inside, 1], cells[inside, 0]]
        return out

    segs, labels, layer, outline = [], [], [], []
    for region_id, geoms in regions.items():
        region = unary_union(geoms).simplify(0.0005)
        polys = [region] if region.geom_type == "Polygon" else [g for g in getattr(region, "geoms", []) if g.geom_type == "Polygon"]
        for poly in polys:
            for ring in [poly.exterior, *poly.interiors]:
                pts = np.asarray(ring.coords)
                a, b = pts[:-1], pts[1:]
                d = b - a
                length = np.hypot(d[:, 0], d[:, 1])
                keep = length > 0.003
                a, b, d, length = a[keep], b[keep], d[keep], length[keep]
                if not len(a):
                    continue
                mid = (a + b) / 2
                nrm = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None]
                side_p, side_m = probe(mid + 0.002 * nrm), probe(mid - 0.002 * nrm)
                for i in range(len(a)):
                    p_top, m_top = side_p[i], side_m[i]
                    # the segment belongs to the region on top: skip it if the other side is higher
                    own, other = (p_top, m_top) if p_top >= 0 and moved_of_top[p_top] == region_id else (m_top, p_top)
                    if own < 0 or moved_of_top[own] != region_id or (other >= 0 and other > own):
                        continue
                    if other >= 0 and moved_of_top[other] == region_id:
                        continue  # an internal split between pieces of the same layer
                    is_outline = other < 0
                    lab = Label.LOWER if region_id < 0 else Label.UPPER
                    if region_id >= 0 and is_outline:
                        f = folded.folds[region_id]
                        on_line = np.abs(np.array([a[i], b[i]]) @ f.normal - f.offset).max() < 0.002
                        if on_line:
                            lab = Label.AXIS
                    # orient: walking p→q in the image, the higher side (own) is on the left
                    own_dir = nrm[i] if own == p_top else -nrm[i]
                    # at the foot of the step, where the masks put the boundary too
                    foot = 0.0 if is_outline else stack_height
                    pa, pb = camera.to_pixels(np.array([a[i], b[i]]), foot)
                    po = camera.to_pixels(mid[i] + 0.004 * own_dir, foot)
                    u = po - (pa + pb) / 2
                    pq = pb - pa
                    if pq[0] * u[1] - pq[1] * u[0] > 0:
                        pa, pb = pb, pa
                    segs.append([pa, pb])
                    labels.append(int(lab))
                    layer.append(int(region_id))
                    outline.append(bool(is_outline))
    if not segs:
        return np.zeros((0, 2, 2)), np.zeros(0, np.uint8), np.zeros(0, np.int8), np.zeros(0, bool)
    return np.asarray(segs), np.asarray(labels, np.uint8), np.asarray(layer, np.int8), np.asarray(outline, bool)


def make_scene(rng: np.random.Generator | int | None = None, /, config: SceneConfig | None = None, **overrides) -> Scene:
    """Draw one synthetic scene.

    Parameters
    ----------
    rng : Generator, int or None
        The seed (an int is recorded in the scene) or a generator.
    config : SceneConfig, optional
        What to draw; defaults to ``SceneConfig()``.
    **overrides
        Fields of :class:`SceneConfig` to replace, e.g. ``n_folds=2``.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        When the constraints cannot be met from this seed (rare; try another seed).
    """
    cfg = replace(config or SceneConfig(), **overrides) if overrides else (config or SceneConfig())
    seed = int(rng) if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    k = cfg.intrinsics

    distance = rng.uniform(*cfg.distance_range)
    tilt = np.radians(cfg.tilt_max_deg) * np.sqrt(rng.random())
    camera = Camera.looking_down(k, distance, tilt, rng.uniform(0.0, 2.0 * np.pi))
    dead = cfg.sensor.dead_band_px if cfg.sensor.dead_bands else (0, 0, 0, 0)
    view = camera.view_polygon(cfg.margin_px + 2, dead)

    kind = str(rng.choice(cfg.garment_types))
    size = rng.uniform(*cfg.size_range)
    garment = make_garment(kind, size, rng)
    folded = _fold_garment(garment, cfg, rng)
    folded, scale = _place(folded, view, rng)
    size *= scale
    if scale != 1.0:  # the placement shrank the configuration: shrink the flat garment alike
        garment = GarmentShape(garment.kind, affinity.scale(garment.outline, scale, scale, origin=(0, 0)),
                               None if garment.trim is None else affinity.scale(garment.trim, scale, scale, origin=(0, 0)))
        unscale = np.diag([1 / scale, 1 / scale, 1.0])
        folded = FoldedGarment(tuple(Piece(p.shape, p.transform @ unscale, p.moved_by) for p in folded.pieces), folded.folds)

    thickness = float(np.exp(rng.uniform(*np.log(cfg.thickness_range))))
    deco, deco_sources = _decorations(garment, cfg, thickness, rng)
    # the cloth turns round at the fold: the double layer rounds off over one or two thicknesses
    bend = [rng.uniform(1.0, 2.0) * thickness for _ in folded.folds]
    bulge = [
        (rng.uniform(0.0, 1.2) * thickness if cfg.fold_bulge else 0.0, rng.uniform(0.01, 0.04))
        for _ in folded.folds
    ]
    foot = folded.footprint
    ridges, bumps = _wrinkles(foot, size, cfg.wrinkles, rng)
    surface = rasterise_surface(folded, garment.outline, deco, fold_bend=bend, fold_bulge=bulge, wrinkles=ridges, bumps=bumps)
    depth_true, top = render_depth(surface, camera)
    depth = cfg.sensor.apply(depth_true, rng)

    moved = np.array([p.moved_by for p in folded.pieces] + [-2], dtype=np.int16)[top]
    garment_mask = top >= 0
    layers = np.stack([moved == i for i in range(len(folded.folds))]) if folded.folds else np.zeros((0, *top.shape), bool)
    lower = moved == -1
    axes = np.array([camera.to_pixels(f.axis, 0.0) for f in folded.folds]).reshape(-1, 2, 2)
    segs, seg_labels, seg_layer, seg_outline = _segments(folded, surface, camera, thickness)

    sources = []
    for kind_s, pts in deco_sources:  # garment frame: carry along with every piece that shows them
        geom = LineString(pts)
        for p in folded.pieces:
            m = p.transform
            moved_geom = affinity.affine_transform(geom, [m[0, 0], m[0, 1], m[1, 0], m[1, 1], m[0, 2], m[1, 2]]).intersection(p.shape)
            for g in getattr(moved_geom, "geoms", [moved_geom]):
                if g.geom_type == "LineString" and not g.is_empty:
                    sources.append(NoiseSource(kind_s, readonly(camera.to_pixels(np.asarray(g.coords), thickness))))
    for pts, _, _ in ridges:  # a ridge shows only where there is cloth
        clipped = LineString(pts).intersection(foot)
        for g in getattr(clipped, "geoms", [clipped]):
            if g.geom_type == "LineString" and not g.is_empty:
                sources.append(NoiseSource("wrinkle", readonly(camera.to_pixels(np.asarray(g.coords), thickness))))
    for centre, _, _ in bumps:
        sources.append(NoiseSource("bump", readonly(camera.to_pixels(centre[None, :], thickness))))

    table = TablePlane.from_normal_distance(camera.normal, camera.distance, k)
    return Scene(
        depth=readonly(depth),
        depth_true=readonly(depth_true.astype(np.float32)),
        garment_mask=readonly(garment_mask),
        layers=readonly(layers),
        lower_mask=readonly(lower),
        axes=readonly(axes),
        segments=readonly(segs),
        segment_labels=readonly(seg_labels),
        segment_layer=readonly(seg_layer),
        segment_outline=readonly(seg_outline),
        noise_sources=tuple(sources),
        flap_fractions=readonly(np.array([f.flap_fraction for f in folded.folds])),
        garment_type=kind,
        size_m=float(size),
        thickness_m=thickness,
        table=table,
        tilt_deg=float(np.degrees(tilt)),
        intrinsics=k,
        seed=seed,
        config=cfg,
    )


_FORMAT_VERSION = 1


def save_scene(scene: Scene, path: str | Path) -> Path:
    """Write ``scene`` to one ``.npz`` file (no pickled objects), atomically.

    Keys: ``depth`` (float32 metres, NaN = missing), ``depth_true``, ``garment_mask``,
    ``layers`` (K×H×W bool), ``lower_mask``, ``axes`` (K×2×2 float pixels), ``n_folds``,
    ``segments``, ``segment_labels``, ``segment_layer``, ``segment_outline``,
    ``flap_fractions``, ``noise_kinds`` / ``noise_points`` / ``noise_offsets`` (the noise
    sources' polylines concatenated), ``intrinsics`` (fx, fy, cx, cy, width, height),
    ``table`` (inverse-depth a, b, c), ``table_normal``, ``table_distance``, ``tilt_deg``,
    ``garment_type``, ``size_m``, ``thickness_m``, ``seed`` (-1 if none), ``config`` (JSON),
    ``format_version``.
    """
    path = Path(path)
    k = scene.intrinsics
    normal, distance = scene.table.normal_distance(k)
    points = [s.points for s in scene.noise_sources]
    arrays = {
        "depth": scene.depth,
        "depth_true": scene.depth_true,
        "garment_mask": scene.garment_mask,
        "layers": scene.layers,
        "lower_mask": scene.lower_mask,
        "axes": scene.axes,
        "n_folds": np.int64(scene.n_folds),
        "segments": scene.segments,
        "segment_labels": scene.segment_labels,
        "segment_layer": scene.segment_layer,
        "segment_outline": scene.segment_outline,
        "flap_fractions": scene.flap_fractions,
        "noise_kinds": np.array([s.kind for s in scene.noise_sources], dtype="U16"),
        "noise_points": np.concatenate(points) if points else np.zeros((0, 2)),
        "noise_offsets": np.cumsum([0] + [len(p) for p in points]),
        "intrinsics": np.array([k.fx, k.fy, k.cx, k.cy, k.width, k.height], dtype=np.float64),
        "table": np.array([scene.table.a, scene.table.b, scene.table.c]),
        "table_normal": normal,
        "table_distance": np.float64(distance),
        "tilt_deg": np.float64(scene.tilt_deg),
        "garment_type": np.array(scene.garment_type),
        "size_m": np.float64(scene.size_m),
        "thickness_m": np.float64(scene.thickness_m),
        "seed": np.int64(-1 if scene.seed is None else scene.seed),
        "config": np.array(scene.config.to_json()),
        "format_version": np.int64(_FORMAT_VERSION),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "wb") as fh:
        np.savez_compressed(fh, **arrays)
    tmp.replace(path)  # never leave a half-written scene behind
    return path


def load_scene(path: str | Path) -> Scene:
    """Read a scene written by :func:`save_scene`."""
    with np.load(Path(path), allow_pickle=False) as z:
        fx, fy, cx, cy, w, h = z["intrinsics"]
        k = Intrinsics(float(fx), float(fy), float(cx), float(cy), int(w), int(h))
        offsets = z["noise_offsets"]
        pts = z["noise_points"]
        sources = tuple(
            NoiseSource(str(kind), readonly(pts[offsets[i] : offsets[i + 1]])) for i, kind in enumerate(z["noise_kinds"])
        )
        seed = int(z["seed"])
        return Scene(
            depth=readonly(z["depth"]),
            depth_true=readonly(z["depth_true"]),
            garment_mask=readonly(z["garment_mask"]),
            layers=readonly(z["layers"]),
            lower_mask=readonly(z["lower_mask"]),
            axes=readonly(z["axes"]),
            segments=readonly(z["segments"]),
            segment_labels=readonly(z["segment_labels"]),
            segment_layer=readonly(z["segment_layer"]),
            segment_outline=readonly(z["segment_outline"]),
            noise_sources=sources,
            flap_fractions=readonly(z["flap_fractions"]),
            garment_type=str(z["garment_type"]),
            size_m=float(z["size_m"]),
            thickness_m=float(z["thickness_m"]),
            table=TablePlane(*map(float, z["table"])),
            tilt_deg=float(z["tilt_deg"]),
            intrinsics=k,
            seed=None if seed < 0 else seed,
            config=SceneConfig.from_json(str(z["config"])),
        )
