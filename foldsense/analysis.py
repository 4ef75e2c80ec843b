"""The public call: one depth image in, the garment's folds out.

``foldsense.analyze(depth, n_folds=None, method="dfs")`` runs every stage — depth → edges →
junctions → dictionary → axis → search → layers — and returns an :class:`Analysis`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .axis import Axes, AxisModel, axis_candidates, select_axes
from .depth import DEPTH_SCALE_MM, prepare_depth
from .dictionary import JunctionBeliefs, JunctionDictionary, classify_junctions
from .edges import EdgeParams, Edges, detect_edges
from .errors import MethodError
from .junctions import JunctionParams, Junctions, find_junctions
from .layers import edge_labels, flap_polygon, lower_layer, polygon_mask
from .search import SearchParams, layer_affinity, search_upper_layer
from .types import KINECT, DepthFrame, Intrinsics, Label, readonly

__all__ = ["LABEL_NAMES", "METHODS", "Analysis", "analyze"]

LABEL_NAMES = tuple(str(label) for label in Label)
"""("axis", "upper", "lower", "noise"): the order of the labels and of the marginals' columns."""

METHODS = ("dfs",)
"""Inference methods :func:`analyze` knows."""


@dataclass(frozen=True, slots=True, eq=False)
class Analysis:
    """What :func:`analyze` found. Pixels are (x, y) = (column, row).

    Attributes
    ----------
    axes : list of ((x1, y1), (x2, y2))
        The fold axes as pixel segments, most probable first.
    axis_probability : list of float
        The axis SVM's probability for each axis.
    layers : list of (H, W) bool
        The flap folded over each axis, same order; all False where its search failed.
    upper_mask, lower_mask, garment_mask : (H, W) bool
        The flaps' union; the garment minus it; the garment.
    polygons : list of (V, 2) float
        Each flap's polygon (pixels); empty where its search failed.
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
        Milliseconds per stage ("depth", "edges", "junctions", "dictionary", "axis", "search",
        "layers") and "total".
    frame : DepthFrame
    edge_set : Edges
    beliefs : JunctionBeliefs
    axis_set : Axes
        Every axis candidate with its features and probability.
    """

    axes: list
    axis_probability: list
    layers: list
    upper_mask: np.ndarray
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
        }

    def __repr__(self) -> str:
        return (f"Analysis(method={self.method!r}, axes={len(self.axes)}, edges={len(self.edges)}, "
                f"upper={int(self.upper_mask.sum())} px, lower={int(self.lower_mask.sum())} px, "
                f"{self.timings_ms.get('total', 0):.0f} ms)")


def analyze(
    depth: np.ndarray,
    n_folds: int | None = None,
    method: str = "dfs",
    *,
    intrinsics: Intrinsics = KINECT,
    depth_scale: float = DEPTH_SCALE_MM,
    dictionary: JunctionDictionary | None = None,
    axis_model: AxisModel | None = None,
    edge_params: EdgeParams = EdgeParams(),
    junction_params: JunctionParams = JunctionParams(),
    search_params: SearchParams = SearchParams(),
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
        The inference: "dfs", the paper's depth-first search for the upper layer.
    intrinsics : Intrinsics
        The camera (pixels).
    depth_scale : float
        Integer units per metre.
    dictionary, axis_model
        The trained models; default: those shipped with the package.
    edge_params, junction_params, search_params
        Thresholds of the stages.

    Returns
    -------
    Analysis
        No fold found is a valid result: ``axes`` is empty and the whole garment is the lower layer.

    Raises
    ------
    InputError
        Bad depth input (shape, dtype, no valid depth) or no garment on the table; a subclass of
        ``ValueError``.
    MethodError
        An unknown ``method`` or a negative ``n_folds``.
    """
    if method not in METHODS:
        raise MethodError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    if n_folds is not None and (not isinstance(n_folds, (int, np.integer)) or n_folds < 0):
        raise MethodError(f"n_folds must be None or a non-negative int, not {n_folds!r}")
    times: dict[str, float] = {}
    t0 = last = time.perf_counter()

    def tick(name: str) -> None:
        nonlocal last
        now = time.perf_counter()
        times[name] = 1e3 * (now - last)
        last = now

    frame = prepare_depth(depth, intrinsics=intrinsics, depth_scale=depth_scale)
    tick("depth")
    edges = detect_edges(frame, edge_params)
    tick("edges")
    junctions = find_junctions(edges, junction_params)
    tick("junctions")
    beliefs = classify_junctions(junctions, dictionary)
    tick("dictionary")
    axes = select_axes(axis_candidates(edges, junctions, beliefs), None if n_folds is None else int(n_folds), axis_model)
    tick("axis")
    affinity = layer_affinity(junctions, beliefs)
    area = float(frame.garment_mask.sum())
    chains = [search_upper_layer(edges, junctions, beliefs, axes, k, search_params, affinity, area) for k in range(len(axes))]
    tick("search")
    polygons = [flap_polygon(c.axis_segment, c.chain, edges.segments) for c in chains]
    layers = [readonly(polygon_mask(p, frame.shape, frame.garment_mask)) for p in polygons]
    upper = np.zeros(frame.shape, bool)
    for layer in layers:
        upper |= layer
    lower = lower_layer(frame.garment_mask, layers)
    labels = edge_labels(len(edges), edges.outline, [c.axis_edges for c in chains], [c.chain for c in chains])
    marginals = np.zeros((len(edges), len(LABEL_NAMES)))
    marginals[np.arange(len(edges)), labels] = 1.0
    tick("layers")
    times["total"] = 1e3 * (last - t0)
    return Analysis(
        axes=[tuple(map(tuple, np.asarray(s, float))) for s in axes.segments],
        axis_probability=[float(axes.probability[i]) for i in axes.chosen],
        layers=layers,
        upper_mask=readonly(upper),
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
    )
