"""The public call: one depth image in, the garment's folds out.

``foldsense.analyze(depth, n_folds=None, method="graph")`` runs every stage — depth → edges →
junctions → dictionary → axis → graph (``method="graph"``) or search (``method="dfs"``) → layers —
and returns an :class:`Analysis`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .axis import Axes, AxisModel, axis_candidates, lengthen_axis, select_axes
from .depth import DEPTH_SCALE_MM, DepthParams, bin_depth, bin_mask, prepare_depth
from .dictionary import JunctionBeliefs, JunctionDictionary, classify_junctions
from .edges import EdgeParams, Edges, detect_edges
from .errors import DepthBinningError, MethodError
from .graph import GraphResult, infer_labels
from .junctions import JunctionParams, Junctions, find_junctions
from .layers import (chain_flap, double_layer_flap, edge_labels, edges_along, flap_table_parts, lower_layer, mask_polygon,
                     nearer_to_axis, reconcile_flap, snap_to_steps)
from .raster import unbinned, unbinned_points
from .search import SearchParams, layer_affinity, search_upper_layer
from .threads import with_single_threaded_blas
from .types import KINECT, DepthFrame, Intrinsics, Label, readonly

__all__ = ["LABEL_NAMES", "METHODS", "Analysis", "analyze", "working_bin_factor"]

LABEL_NAMES = tuple(str(label) for label in Label)
"""("axis", "upper", "lower", "noise"): the order of the labels and of the marginals' columns."""

METHODS = ("dfs", "graph")
"""Inference methods :func:`analyze` knows."""


@dataclass(frozen=True, slots=True, eq=False)
class Analysis:
    """What :func:`analyze` found. Pixels are (x, y) = (column, row).

    Attributes
    ----------
    axes : list of ((x1, y1), (x2, y2))
        The fold axes as pixel segments, most probable first: each chosen candidate's run,
        lengthened along its line where the fold runs on past its corners
        (:func:`~foldsense.axis.lengthen_axis`).
    axis_probability : list of float
        The axis SVM's probability for each axis.
    layers : list of (H, W) bool
        The flap folded over each axis, same order: its polygon rasterised, the boundary then
        moved onto the height step that bounds it (:func:`~foldsense.layers.snap_to_steps`); all
        False where neither its edges nor the height map gave one.
    upper_mask, lower_mask, garment_mask : (H, W) bool
        The flaps' union; the garment minus it; the garment.
    upper_prob : (H, W) float32
        Probability that a pixel lies on a flap: for "graph", the axis hypotheses' flaps weighted by
        their posterior; for "dfs", the upper mask as 0/1.
    polygons : list of (V, 2) float
        Each flap's polygon (pixels): the axis and its chain of edges, or the outline of the
        flap's mask where the height map shaped it ("height", "+height" and "+table" in
        ``flap_sources``);
        empty where there is none.
    edges : (N, 2, 2) float
        The oriented edge segments (higher side on the left of p → q).
    labels : tuple of str
        Each edge's label, from :data:`LABEL_NAMES`.
    marginals : (N, 4) float
        Per-edge label probabilities in :data:`LABEL_NAMES` order (one-hot for "dfs").
    junctions : Junctions
        The junction candidates (pairs, corners, triads, features).
    method : str
    n_folds : int or None
        The number of folds asked for (None = unknown).
    timings_ms : dict
        Milliseconds per stage ("depth", "edges", "junctions", "dictionary", "axis", then "search"
        for "dfs" or "graph", "layers") and "total".
    frame : DepthFrame
    edge_set : Edges
    beliefs : JunctionBeliefs
    axis_set : Axes
        Every axis candidate with its features and probability.
    graph_result : GraphResult or None
        For "graph": hypotheses, their posteriors, treewidth and the inference path.
    flap_sources : tuple of str
        How each flap's polygon was closed: "map" (the graph's MAP upper edges), "marginals"
        (its likely upper edges), "dfs" (the depth-first search), "height" (no chain of edges
        closed it: the double layer attached to the axis in the height map,
        :func:`foldsense.layers.double_layer_flap`; for "dfs" the edges along its rim are then
        labelled upper), or "none"; "+height" after a chain's source where the chain's flap
        disagreed with that double layer and was cut to it (:func:`foldsense.layers.reconcile_flap`);
        "+table" where single-layer parts were given to the flap as lying on the table past the
        lower layer (one axis only, :func:`foldsense.layers.flap_table_parts`; the edges' labels
        stay the search's or the graph's).
    bin_factor : int
        1, or the side of the blocks a frame wider than ``working_width_px`` was binned by before
        the stages (:func:`foldsense.depth.bin_depth`). Every field above ``junctions`` is on the
        input's grid; ``junctions`` and the stages' own outputs (``frame``, ``edge_set``,
        ``beliefs``, ``axis_set``, ``graph_result``) are on the binned grid, whose pixel (x, y) is
        ((x + 0.5)·bin_factor − 0.5, (y + 0.5)·bin_factor − 0.5) of the input.
    """

    axes: list
    axis_probability: list
    layers: list
    upper_mask: np.ndarray
    upper_prob: np.ndarray
    lower_mask: np.ndarray
    garment_mask: np.ndarray
    polygons: list
    edges: np.ndarray
    labels: tuple
    marginals: np.ndarray
    junctions: Junctions
    method: str
    n_folds: int | None
    timings_ms: dict = field(default_factory=dict)
    frame: DepthFrame | None = None
    edge_set: Edges | None = None
    beliefs: JunctionBeliefs | None = None
    axis_set: Axes | None = None
    graph_result: GraphResult | None = None
    flap_sources: tuple = ()
    bin_factor: int = 1

    def to_dict(self) -> dict:
        """A JSON-ready summary: axes, polygons, edges with labels and marginals, timings."""
        return {
            "method": self.method,
            "n_folds": self.n_folds,
            "axes": [[list(map(float, p)) for p in a] for a in self.axes],
            "axis_probability": [float(p) for p in self.axis_probability],
            "polygons": [np.asarray(p, float).round(2).tolist() for p in self.polygons],
            "flap_area_px": [int(m.sum()) for m in self.layers],
            "garment_area_px": int(self.garment_mask.sum()),
            "edges": np.asarray(self.edges, float).round(2).tolist(),
            "labels": list(self.labels),
            "marginals": np.asarray(self.marginals, float).round(4).tolist(),
            "timings_ms": {k: round(float(v), 2) for k, v in self.timings_ms.items()},
            "bin_factor": int(self.bin_factor),
        }

    def __repr__(self) -> str:
        binned = f", binned by {self.bin_factor}" if self.bin_factor > 1 else ""
        return (f"Analysis(method={self.method!r}, axes={len(self.axes)}, edges={len(self.edges)}, "
                f"upper={int(self.upper_mask.sum())} px, lower={int(self.lower_mask.sum())} px{binned}, "
                f"{self.timings_ms.get('total', 0):.0f} ms)")


@with_single_threaded_blas
def analyze(
    depth: np.ndarray,
    n_folds: int | None = None,
    method: str = "graph",
    *,
    graph: str | Path = "full",
    intrinsics: Intrinsics = KINECT,
    depth_scale: float = DEPTH_SCALE_MM,
    dictionary: JunctionDictionary | None = None,
    axis_model: AxisModel | None = None,
    depth_params: DepthParams = DepthParams(),
    edge_params: EdgeParams = EdgeParams(),
    junction_params: JunctionParams = JunctionParams(),
    search_params: SearchParams = SearchParams(),
    garment_mask: np.ndarray | None = None,
    working_width_px: int | None = 640,
) -> Analysis:
    """Find the fold axes and layers of a garment lying on a table, from one top-view depth image.

    Parameters
    ----------
    depth : (H, W) array
        Float metres (0 or NaN = no reading) or integer sensor units (``depth_scale`` per metre;
        uint16 millimetres by default).
    n_folds : int or None
        The number of folds when known (the most probable axes are kept), None when not (every
        candidate the axis SVM accepts).
    method : str
        The inference: "graph" (the default), one discrete factor graph labelling every edge
        jointly, with calibrated per-edge marginals (:mod:`foldsense.graph`); "dfs", the paper's
        depth-first search for the upper layer (one-hot marginals), the baseline.
    graph : str or Path
        For "graph": a model name in ``graphs/`` ("full", "no_triads", …) or a TOML spec's path.
    intrinsics : Intrinsics
        The camera (pixels).
    depth_scale : float
        Integer units per metre.
    dictionary, axis_model
        The trained models; default: those shipped with the package.
    depth_params, edge_params, junction_params, search_params
        Thresholds of the stages: e.g. ``DepthParams(band_orientation="horizontal")`` for a
        sensor whose bands run along the rows.
    garment_mask : (H, W) bool or integer array, optional
        The garment's pixels (non-zero = garment) if known from elsewhere — a segmentation of a
        registered colour image, or the ground truth for an ablation; it replaces the depth
        stage's segmentation (:func:`~foldsense.depth.prepare_depth`).
    working_width_px : int or None
        The stages' thresholds are in pixels, the paper's, for a 640×480 Kinect: a frame at least
        1.5 times this wide is binned by ``round(width / working_width_px)`` first
        (:func:`~foldsense.depth.bin_depth`, ``intrinsics`` and ``garment_mask`` alike), and the
        result's axes, edges, polygons and masks are mapped back onto the input's grid
        (``Analysis.bin_factor``). On 60 one-fold scenes rendered at 1280×960
        (``benchmarks/resolution_sweep.py``) axes / flaps read 50 / 29 unbinned, 54 / 36 binned.
        None: never bin.

    Returns
    -------
    Analysis
        No fold found is a valid result: ``axes`` is empty and the whole garment is the lower layer.

    Raises
    ------
    InputError
        Bad depth input (shape, dtype, no valid depth), an unusable ``garment_mask``
        (:class:`GarmentMaskError`) or no garment on the table; a subclass of ``ValueError``.
    MethodError
        An unknown ``method`` or a negative ``n_folds``.

    Notes
    -----
    BLAS runs single-threaded for the call (:mod:`foldsense.threads`: the pipeline's matrices are
    small, and OpenBLAS's threads slowed it down), process-wide, as BLAS offers no other way.
    """
    if method not in METHODS:
        raise MethodError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    if n_folds is not None and (not isinstance(n_folds, (int, np.integer)) or n_folds < 0):
        raise MethodError(f"n_folds must be None or a non-negative int, not {n_folds!r}")
    factor = working_bin_factor(np.shape(depth), working_width_px)
    if factor > 1:
        t_bin = time.perf_counter()
        small, camera = bin_depth(depth, factor, intrinsics=intrinsics, depth_scale=depth_scale)
        mask = None if garment_mask is None else bin_mask(garment_mask, factor, shape=np.shape(depth))
        ms = 1e3 * (time.perf_counter() - t_bin)
        res = analyze(small, n_folds, method, graph=graph, intrinsics=camera, dictionary=dictionary, axis_model=axis_model,
                      depth_params=depth_params, edge_params=edge_params, junction_params=junction_params,
                      search_params=search_params, garment_mask=mask, working_width_px=None)
        return _on_input_grid(res, factor, np.shape(depth), ms)
    times: dict[str, float] = {}
    t0 = last = time.perf_counter()

    def tick(name: str) -> None:
        nonlocal last
        now = time.perf_counter()
        times[name] = 1e3 * (now - last)
        last = now

    frame = prepare_depth(depth, params=depth_params, intrinsics=intrinsics, depth_scale=depth_scale,
                          garment_mask=garment_mask)
    tick("depth")
    edges = detect_edges(frame, edge_params)
    tick("edges")
    junctions = find_junctions(edges, junction_params)
    tick("junctions")
    beliefs = classify_junctions(junctions, dictionary)
    tick("dictionary")
    candidates = axis_candidates(edges, junctions, beliefs, height=frame.height, garment_mask=frame.garment_mask)
    axes = select_axes(candidates, None if n_folds is None else int(n_folds), axis_model)
    tick("axis")
    affinity = layer_affinity(junctions, beliefs)
    area = float(np.count_nonzero(frame.garment_mask))
    graph_result = None
    flap_sources: list[str] = []
    if method == "dfs":
        chains = [search_upper_layer(edges, junctions, beliefs, axes, k, search_params, affinity, area)
                  for k in range(len(axes))]
        flap_sources = ["dfs" if c.found else "none" for c in chains]
        labels = edge_labels(len(edges), edges.outline, [c.axis_edges for c in chains], [c.chain for c in chains])
        marginals = np.zeros((len(edges), len(LABEL_NAMES)))
        marginals[np.arange(len(edges)), labels] = 1.0
        tick("search")
    else:
        graph_result = infer_labels(edges, junctions, beliefs, Axes(np.zeros(0, np.int64), axes.probability, candidates),
                                    affinity, None if n_folds is None else int(n_folds), graph)
        tick("graph")
        axes = Axes(np.asarray(graph_result.chosen, np.int64), axes.probability, candidates)
        upper = {int(e) for e in np.flatnonzero(graph_result.labels == int(Label.UPPER))}
        likely = upper | {int(e) for e in np.flatnonzero(graph_result.marginals[:, int(Label.UPPER)] >= 0.2)}
        chains = []
        for k in range(len(axes)):
            # the MAP's upper edges close the flap; failing that, the edges the marginals call
            # likely upper; failing that, the depth-first search over all edges
            for source, allowed in (("map", upper), ("marginals", likely), ("dfs", None)):
                chain = search_upper_layer(edges, junctions, beliefs, axes, k, search_params, affinity, area, allowed=allowed)
                if chain.found:
                    break
            chains.append(chain)
            flap_sources.append(source if chain.found else "none")
        labels = graph_result.labels.astype(np.uint8)
        marginals = graph_result.marginals
    # the chosen axes, lengthened along the outline where the fold runs on past their corners
    axis_segments = [lengthen_axis(frame.height, frame.garment_mask, edges, s) for s in axes.segments]
    polygons, layers = [], []
    doubles: dict = {}
    for k, c in enumerate(chains):
        polygon, layer, checked = _flap(frame, edges, axis_segments, k, c.chain, doubles)
        if checked:
            flap_sources[k] += "+height"
        elif not c.found and layer.any():
            flap_sources[k] = "height"
            if method == "dfs":  # the graph's labels stay its MAP
                axis_now = set(c.axis_edges) | set(np.flatnonzero(labels == int(Label.AXIS)).tolist())
                along = sorted(set(edges_along(layer, edges.segments)) - axis_now)
                labels[along] = int(Label.UPPER)
                marginals[along] = np.eye(len(LABEL_NAMES))[int(Label.UPPER)]
        polygons.append(polygon)
        layers.append(readonly(layer))
    if len(layers) == 1 and layers[0].any():
        # the height map reads a flap's double layer; where one flap reaches past the lower layer
        # onto the table, the symmetry of the garment it unfolds into says so (with two, the other
        # flap's cloth would count as single layer)
        on_table = flap_table_parts(frame.garment_mask, layers[0], axis_segments[0], table=frame.table,
                                    intrinsics=frame.intrinsics)
        if on_table.any():
            layers[0] = readonly(layers[0] | on_table)
            polygons[0] = mask_polygon(layers[0])
            flap_sources[0] += "+table"
    upper_mask = np.zeros(frame.shape, bool)
    for layer in layers:
        upper_mask |= layer
    lower = lower_layer(frame.garment_mask, layers)
    upper_prob = upper_mask.astype(np.float32)
    if graph_result is not None and len(graph_result.hypotheses):
        upper_prob = _upper_probability(frame, edges, junctions, beliefs, candidates, graph_result, search_params, affinity,
                                        area, upper_mask, doubles)
    tick("layers")
    times["total"] = 1e3 * (last - t0)
    return Analysis(
        axes=[tuple(tuple(float(v) for v in end) for end in s) for s in axis_segments],
        axis_probability=[float(axes.probability[i]) for i in axes.chosen],
        layers=layers,
        upper_mask=readonly(upper_mask),
        upper_prob=readonly(upper_prob),
        lower_mask=readonly(lower),
        garment_mask=frame.garment_mask,
        polygons=polygons,
        edges=edges.segments,
        labels=tuple(LABEL_NAMES[int(v)] for v in labels),
        marginals=readonly(marginals),
        junctions=junctions,
        method=method,
        n_folds=None if n_folds is None else int(n_folds),
        timings_ms=times,
        frame=frame,
        edge_set=edges,
        beliefs=beliefs,
        axis_set=axes,
        graph_result=graph_result,
        flap_sources=tuple(flap_sources),
    )


def working_bin_factor(shape: tuple, working_width_px: int | None) -> int:
    """The block side :func:`analyze` bins a frame of ``shape`` (H, W) by: ``round(W /
    working_width_px)`` when W is at least 1.5 × ``working_width_px``, else 1 (and 1 for None or
    a shape that is not 2-D, which the depth stage then refuses); lowered where it would leave a
    side under the depth stage's 16 px, so an odd strip of a frame is refused for what it is."""
    if working_width_px is None:
        return 1
    if isinstance(working_width_px, bool) or not isinstance(working_width_px, (int, np.integer)) or working_width_px < 16:
        raise DepthBinningError(f"working_width_px must be None or an int of at least 16 (pixels), got {working_width_px!r}")
    if len(shape) != 2 or shape[1] < 1.5 * working_width_px:
        return 1
    factor = max(1, int(np.floor(shape[1] / working_width_px + 0.5)))
    while factor > 1 and min(shape) // factor < 16:
        factor -= 1
    return factor


def _on_input_grid(res: Analysis, factor: int, shape: tuple, bin_ms: float) -> Analysis:
    """``res``, made on a frame binned by ``factor``, with its pixel outputs on the input's ``shape``."""

    def points(a) -> np.ndarray:
        return unbinned_points(a, factor)

    def mask(m: np.ndarray) -> np.ndarray:
        return readonly(unbinned(m, factor, shape))

    times = dict(res.timings_ms)
    times["depth"] = times.get("depth", 0.0) + bin_ms
    times["total"] = times.get("total", 0.0) + bin_ms
    return replace(
        res,
        axes=[tuple(tuple(float(v) for v in end) for end in points(s)) for s in res.axes],
        layers=[mask(m) for m in res.layers],
        upper_mask=mask(res.upper_mask),
        upper_prob=mask(res.upper_prob),
        lower_mask=mask(res.lower_mask),
        garment_mask=mask(res.garment_mask),
        polygons=[points(p).reshape(-1, 2) for p in res.polygons],
        edges=readonly(points(res.edges).reshape(-1, 2, 2)),
        timings_ms=times,
        bin_factor=int(factor),
    )


def _flap(frame, edges, axis_segments: list, k: int, chain: tuple, doubles: dict, read: bool = True) -> tuple:
    """The flap of axis ``k`` of a set: (polygon, mask, whether the double layer cut the chain's flap).

    The double layer attached to the axis (:func:`double_layer_flap`, snapped to its steps), less
    what the set's other axes' double layers hold nearer to them (:func:`nearer_to_axis`), is the flap where
    no chain of edges closes one and the check of the chain's flap where one does
    (:func:`reconcile_flap`). ``doubles`` caches the double layers per axis for the frame; with
    ``read`` False only those already cached are used (an axis without one: no flap from the
    heights, the chain's flap unchecked, no claim on the others).
    """
    empty = np.zeros(frame.shape, bool)
    claims = []
    for segment in axis_segments:
        key = tuple(np.round(np.asarray(segment, float), 3).ravel())
        if key not in doubles and read:
            doubles[key] = snap_to_steps(double_layer_flap(frame.height, frame.garment_mask, segment), frame.height,
                                         frame.garment_mask)
        claims.append(doubles.get(key, empty))
    double = nearer_to_axis(claims[k], axis_segments, k, claims)
    axis_segment = axis_segments[k]
    if not chain:
        return mask_polygon(double), double, False
    polygon, layer = chain_flap(axis_segment, chain, edges.segments, frame.height, frame.garment_mask)
    checked = reconcile_flap(layer, double)
    if np.array_equal(checked, layer):
        return polygon, layer, False
    return mask_polygon(checked), checked, True


def _upper_probability(frame, edges, junctions, beliefs, candidates, graph_result, search_params, affinity, area,
                       map_flaps, doubles: dict) -> np.ndarray:
    """P(pixel is on a flap): each hypothesis's flaps weighted by its posterior.

    The MAP hypothesis's flaps are the result's own (``map_flaps``, the union of its layers); every
    other hypothesis's are closed by its MAP upper edges, on its lengthened axes, and snapped to
    their height steps the same way; they are checked against the double layers of the MAP's axes
    only (``doubles``, read there: one more double layer per other axis would cost ~10 ms each,
    for a map no score reads). An other hypothesis's axis whose chain closes nothing adds its double
    layer if it is one of the MAP's axes (the rule of the result's own flaps), else nothing.
    """
    prob = np.zeros(frame.shape, np.float32)
    best = tuple(graph_result.chosen)
    for combo, labels, w in zip(graph_result.hypotheses, graph_result.hypothesis_labels,
                                graph_result.hypothesis_probability, strict=True):
        if not combo or w < 1e-3:
            continue
        if tuple(combo) == best:
            prob += np.float32(w) * map_flaps
            continue
        axes = Axes(np.asarray(combo, np.int64), np.zeros(len(candidates)), candidates)
        upper = {int(e) for e in np.flatnonzero(labels == int(Label.UPPER))}
        covered = np.zeros(frame.shape, bool)
        chains = [search_upper_layer(edges, junctions, beliefs, axes, k, search_params, affinity, area, allowed=upper)
                  for k in range(len(combo))]
        segments = [lengthen_axis(frame.height, frame.garment_mask, edges, chain.axis_segment) for chain in chains]
        for k, chain in enumerate(chains):
            covered |= _flap(frame, edges, segments, k, chain.chain, doubles, read=False)[1]
        prob += np.float32(w) * covered
    return np.clip(prob, 0.0, 1.0)
