"""foldsense: how is a garment lying on a table folded? From one top-view depth image.

The pipeline runs ``depth → edges → junctions → dictionary → axis → graph / search → layers``;
each stage is a plain function over numpy arrays and small frozen dataclasses.
"""

from __future__ import annotations

from . import errors
from .depth import (DepthParams, as_depth_metres, bin_depth, bin_mask, fit_table_plane, load_depth, load_mask,
                    prepare_depth)
from .edges import EdgeParams, Edges, detect_edges
from .junctions import FEATURE_NAMES, JunctionParams, Junctions, find_junctions
from .dictionary import JUNCTION_CLASSES, JunctionBeliefs, JunctionDictionary, classify_junctions
from .axis import AxisModel, axis_candidates, select_axes
from .search import search_upper_layer
from .analysis import LABEL_NAMES, Analysis, analyze
from .errors import *  # noqa: F403
from .types import KINECT, DepthFrame, Intrinsics, Label, TablePlane

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "Label",
    "Intrinsics",
    "KINECT",
    "TablePlane",
    "DepthFrame",
    "DepthParams",
    "as_depth_metres",
    "bin_depth",
    "bin_mask",
    "load_depth",
    "load_mask",
    "fit_table_plane",
    "prepare_depth",
    "EdgeParams",
    "Edges",
    "detect_edges",
    "FEATURE_NAMES",
    "JunctionParams",
    "Junctions",
    "find_junctions",
    "JUNCTION_CLASSES",
    "JunctionBeliefs",
    "JunctionDictionary",
    "classify_junctions",
    "AxisModel",
    "axis_candidates",
    "select_axes",
    "search_upper_layer",
    "LABEL_NAMES",
    "Analysis",
    "analyze",
    *errors.__all__,
]
