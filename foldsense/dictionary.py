"""Stage 4: the junction "dictionary" — what a triad of edges says about the layers.

Junction types (paper, Sect. 3.1 and Figs. 4, 11): an **arrow** is a fold, a **T** an overlap, an
**I** an edge, an **L** a corner (or a fold whose folded part is hidden). Their depth sub-types
and the "L or I plus a noise edge" elements are the classes a random forest learns over the
features of :mod:`foldsense.junctions`, each in three orderings. The classes, defined by the
layers of their edges (what the scene generator's ground truth can tell automatically):

====================  =====================================================  ==========================
class                 edges, clockwise as displayed from the canonical first  same layer
====================  =====================================================  ==========================
``arrow-1``           axis → upper (the flap's edge) → lower                  axis + upper
``arrow-2``           axis → lower → upper (the mirror image: the other end)  axis + upper
``T-1``               lower (stem) → upper over the table → upper over lower  the two uppers
``T-2``               lower (stem) → upper over lower → upper over the table  the two uppers
``L+noise``           noise → two edges of one layer meeting at a corner      the two layer edges
``I+noise``           noise → two edges of one layer continuing straight      the two layer edges
``none``              anything else (no junction of the layers)               —
====================  =====================================================  ==========================

*Axis* is the fold line (the flap's edge over the table at the fold), *upper* an outline edge of
a flap (over the table or over the lower layer), *lower* an outline edge of the lower layer,
*noise* any other depth edge (wrinkles, pockets, collars). An arrow sits at each end of a fold
axis where both layers' outlines are visible: the flap's edge and the lower layer's edge leave the
axis end on either side. A T is where a flap's edge crosses the lower layer's outline: the flap's
edge continues straight (the bar; over the lower layer on one side, over the table on the other)
and the lower layer's outline ends under it (the stem). The sub-types ``-1`` / ``-2`` are the two
chiralities, which the orientation of the edges (higher side left) makes visible in the depth
features. An ordering of a triad is labelled with its class and the *rotation* r ∈ {0, 1, 2}: the
position, clockwise from the canonical first edge, of the ordering's initial edge. Two-edge
junctions (L, I, and L-2 at an axis end whose flap edge lies on the lower layer's edge) need no
forest: they are told apart by their angle.
"""

from __future__ import annotations

import numpy as np

__all__ = ["JUNCTION_CLASSES", "N_LABELS", "ordering_label", "decode_label", "same_layer_positions"]

JUNCTION_CLASSES = ("none", "arrow-1", "arrow-2", "T-1", "T-2", "L+noise", "I+noise")
"""The triad classes; index 0 is "none"."""

N_LABELS = 1 + 3 * (len(JUNCTION_CLASSES) - 1)
"""Forest targets: "none", then every other class in its three rotations."""

# positions (in canonical clockwise order) of the two edges that share a layer, per class
_SAME_LAYER = {
    "arrow-1": (0, 1),  # axis, upper
    "arrow-2": (0, 2),  # axis, upper (lower comes first clockwise)
    "T-1": (1, 2),
    "T-2": (1, 2),
    "L+noise": (1, 2),
    "I+noise": (1, 2),
}


def ordering_label(class_id: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Forest target of an ordering: 0 for "none", else ``1 + 3·(class - 1) + rotation``."""
    class_id = np.asarray(class_id)
    return np.where(class_id == 0, 0, 1 + 3 * (class_id - 1) + np.asarray(rotation) % 3)


def decode_label(label: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`ordering_label`: (class id, rotation); rotation 0 for "none"."""
    label = np.asarray(label)
    class_id = np.where(label == 0, 0, 1 + (label - 1) // 3)
    rotation = np.where(label == 0, 0, (label - 1) % 3)
    return class_id, rotation


def same_layer_positions(label: np.ndarray) -> np.ndarray:
    """For forest targets of orderings, the two positions *in the ordering* that share a layer.

    Returns (n, 2) int positions in 0..2, or (-1, -1) for "none". Position 0 is the ordering's
    initial edge, then clockwise.
    """
    class_id, rotation = decode_label(label)
    out = np.full((len(np.atleast_1d(label)), 2), -1, dtype=np.int64)
    for cid, name in enumerate(JUNCTION_CLASSES):
        if name == "none":
            continue
        sel = np.atleast_1d(class_id) == cid
        canon = np.array(_SAME_LAYER[name])
        # the ordering's initial edge sits at canonical position r; canonical p is ordering (p - r)
        out[sel] = (canon[None, :] - np.atleast_1d(rotation)[sel, None]) % 3
    return np.sort(out, axis=1)
