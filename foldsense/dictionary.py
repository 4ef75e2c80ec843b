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

import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ModelError
from .junctions import FEATURE_NAMES, PAPER_FEATURE_NAMES
from .modelfile import array_digest, check_digest, read_model, write_model

__all__ = [
    "JUNCTION_CLASSES",
    "N_LABELS",
    "MODEL_FORMAT_VERSION",
    "PackedForest",
    "FOREST_FILES",
    "JunctionDictionary",
    "JunctionBeliefs",
    "classify_junctions",
    "ordering_label",
    "decode_label",
    "same_layer_positions",
]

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


# --- the forest, as plain arrays ------------------------------------------------------------------

MODEL_FORMAT_VERSION = 1
"""Version of the model file layout; a file of another version is refused."""

_ARRAYS = ("feature", "threshold", "left", "right", "roots", "leaf_index", "leaf_value", "classes")


_TREE_BLOCK = 16
"""Trees walked together by :meth:`PackedForest.predict_proba` on many rows."""
_MANY_ROWS = 400
"""From this many rows :meth:`PackedForest.predict_proba` walks the trees a block at a time (the
shipped forest, best of five: 200 rows 9.5 ms all at once against 14.0 in blocks of 16, 500 rows
31.3 against 26.2, 1,750 rows 64.9 against 43.1)."""


def _tree_depth(left: np.ndarray, right: np.ndarray, roots: np.ndarray) -> int:
    """The most splits on any root-to-leaf path of the packed trees."""
    depth, level = 0, np.asarray(roots, np.int64)
    while True:
        level = level[left[level] >= 0]
        if level.size == 0:
            return depth
        level = np.concatenate([left[level], right[level]])
        depth += 1


@dataclass(frozen=True, slots=True, eq=False)
class PackedForest:
    """A fitted random forest as flat arrays: safe to store, fast to evaluate on small batches.

    Every tree's nodes are concatenated; ``feature[i] < 0`` marks a leaf. Evaluating walks all
    trees for all samples at once, one level per step, so a batch of a few hundred orderings takes
    a fraction of a millisecond per tree level instead of scikit-learn's per-tree overhead.

    Attributes
    ----------
    feature : (M,) int16
        Split feature of each node, -1 at leaves.
    threshold : (M,) float64
        Split threshold: go left when ``x[feature] <= threshold``.
    left, right : (M,) int32
        Children (global node indices).
    roots : (n_trees,) int32
        Root node of each tree.
    leaf_index : (M,) int32
        Row of ``leaf_value`` for leaves, -1 elsewhere.
    leaf_value : (L, n_labels) float32
        Class distribution at each leaf (rows sum to 1), over all :data:`N_LABELS` targets.
    classes : (n_labels,) int64
        The targets, ``0 … N_LABELS - 1``.
    metadata : dict
        Training configuration, library versions and figures; stored as JSON.
    feature_names : tuple of str
        The input columns: :data:`~foldsense.junctions.FEATURE_NAMES` or its first ten (the paper's).
    """

    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    roots: np.ndarray
    leaf_index: np.ndarray
    leaf_value: np.ndarray
    classes: np.ndarray
    metadata: dict = field(default_factory=dict)
    feature_names: tuple = FEATURE_NAMES
    _child: np.ndarray = field(init=False, repr=False, compare=False)
    _split_feature: np.ndarray = field(init=False, repr=False, compare=False)
    _split_threshold: np.ndarray = field(init=False, repr=False, compare=False)
    _depth: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if tuple(self.feature_names) not in (FEATURE_NAMES, PAPER_FEATURE_NAMES):
            raise ModelError(f"a forest over features {list(self.feature_names)} is not one this foldsense computes")
        object.__setattr__(self, "feature_names", tuple(self.feature_names))
        # for the traversal: children interleaved (left, right), a leaf its own child on both
        # sides (and never split: feature 0 against +inf), so that a row that has reached its
        # leaf stays there and every step is the same few gathers for all rows and trees
        leaf = self.feature < 0
        own = np.arange(len(self.feature))
        child = np.stack([np.where(leaf, own, self.left), np.where(leaf, own, self.right)], axis=1)
        object.__setattr__(self, "_child", child.ravel().astype(np.intp))
        object.__setattr__(self, "_split_feature", np.maximum(self.feature, 0).astype(np.intp))
        object.__setattr__(self, "_split_threshold", np.where(leaf, np.inf, self.threshold).astype(np.float64))
        object.__setattr__(self, "_depth", _tree_depth(self.left, self.right, self.roots))

    @classmethod
    def from_sklearn(
        cls, forest, metadata: dict | None = None, n_labels: int = N_LABELS, feature_names: tuple = FEATURE_NAMES
    ) -> "PackedForest":
        """Pack a fitted ``sklearn.ensemble.RandomForestClassifier`` whose classes are targets 0…n_labels-1."""
        known = np.asarray(forest.classes_, dtype=np.int64)
        if known.min() < 0 or known.max() >= n_labels:
            raise ModelError(f"the forest's classes {known.tolist()} are not dictionary targets 0..{n_labels - 1}")
        feats, thrs, lefts, rights, roots, leaf_idx, leaf_vals = [], [], [], [], [], [], []
        offset = 0
        n_leaves = 0
        for est in forest.estimators_:
            tree = est.tree_
            n = tree.node_count
            is_leaf = tree.children_left < 0
            feats.append(np.where(is_leaf, -1, tree.feature).astype(np.int16))
            thrs.append(tree.threshold.astype(np.float64))
            lefts.append(np.where(is_leaf, -1, tree.children_left + offset).astype(np.int32))
            rights.append(np.where(is_leaf, -1, tree.children_right + offset).astype(np.int32))
            roots.append(offset)
            li = np.full(n, -1, np.int32)
            li[is_leaf] = n_leaves + np.arange(is_leaf.sum())
            leaf_idx.append(li)
            val = tree.value[is_leaf, 0, :]
            val = val / np.maximum(val.sum(axis=1, keepdims=True), 1e-12)
            full = np.zeros((len(val), n_labels), np.float32)
            full[:, known] = val
            leaf_vals.append(full)
            offset += n
            n_leaves += int(is_leaf.sum())
        return cls(
            feature=np.concatenate(feats), threshold=np.concatenate(thrs), left=np.concatenate(lefts),
            right=np.concatenate(rights), roots=np.asarray(roots, np.int32), leaf_index=np.concatenate(leaf_idx),
            leaf_value=np.concatenate(leaf_vals), classes=np.arange(n_labels, dtype=np.int64), metadata=dict(metadata or {}),
            feature_names=tuple(feature_names),
        )

    @property
    def n_trees(self) -> int:
        return int(len(self.roots))

    def predict_proba(self, x: np.ndarray) -> np.ndarray:
        """Class distributions (n, n_labels) for feature rows ``x`` (n, len(feature_names)), averaged over the trees."""
        x = np.asarray(x, dtype=np.float32).astype(np.float64)  # the split test scikit-learn makes
        n = len(x)
        if n == 0:
            return np.zeros((0, len(self.classes)))
        row_start = (np.arange(n) * x.shape[1])[:, None]
        flat = x.ravel()
        # Every tree at once, a few gathers per level whatever their number; from _MANY_ROWS rows (a
        # noisy real frame's thousands of junction candidates) a block of trees at a time, whose
        # nodes stay in the cache, and the leaves summed tree by tree without the (rows, trees,
        # labels) array: the same leaves and, in the same order, the same sums as the mean (bit for
        # bit on the real frames' rows; 21.0 → 11.0 ms for the sums of 1,752 rows).
        many = n >= _MANY_ROWS
        block = _TREE_BLOCK if many else len(self.roots)
        node = np.empty((n, len(self.roots)), np.intp)
        for b in range(0, len(self.roots), block):
            part = np.tile(self.roots[b : b + block].astype(np.intp), (n, 1))
            for _ in range(self._depth):
                go_right = flat[row_start + self._split_feature[part]] > self._split_threshold[part]
                part = self._child[2 * part + go_right]
            node[:, b : b + block] = part
        leaf = self.leaf_index[node]
        if not many:
            return self.leaf_value[leaf].mean(axis=1)
        total = self.leaf_value[leaf[:, 0]].copy()
        for t in range(1, leaf.shape[1]):
            total += self.leaf_value[leaf[:, t]]
        return total / np.float32(leaf.shape[1])

    # --- files ---

    def _digest(self) -> str:
        return array_digest({name: getattr(self, name) for name in _ARRAYS})

    def save(self, path: str | Path) -> Path:
        """Write the forest to a compressed ``.npz`` of plain arrays (no pickles), atomically."""
        header = {
            "format": "foldsense.PackedForest",
            "format_version": MODEL_FORMAT_VERSION,
            "feature_names": list(self.feature_names),
            "n_labels": int(len(self.classes)),
            "sha256": self._digest(),
            "metadata": self.metadata,
        }
        return write_model(path, header, {k: getattr(self, k) for k in _ARRAYS})

    @classmethod
    def load(cls, path: str | Path) -> "PackedForest":
        """Read a forest written by :meth:`save`; anything else, or a changed file, is a :class:`ModelError`."""
        path = Path(path)
        header, arrays = read_model(path, "foldsense.PackedForest", MODEL_FORMAT_VERSION, _ARRAYS, "forest")
        names = tuple(header.get("feature_names") or ())
        if names not in (FEATURE_NAMES, PAPER_FEATURE_NAMES) or header.get("n_labels") != N_LABELS:
            raise ModelError(f"{path.name} was trained on other features or classes than this foldsense uses")
        forest = cls(**arrays, metadata=header.get("metadata", {}), feature_names=names)
        check_digest(path, forest._digest(), header)
        n = len(forest.feature)
        if (forest.left.max(initial=-1) >= n) or (forest.right.max(initial=-1) >= n) or (forest.feature.max(initial=-1) >= len(names)):
            raise ModelError(f"{path.name} has node indices out of range")
        return forest


# --- the stage -------------------------------------------------------------------------------------

FOREST_FILES = {"all": "dictionary_all.npz", "outline": "dictionary_outline.npz"}
"""File names of the two forests inside a model folder (and the package's ``data/``)."""


@dataclass(frozen=True, slots=True, eq=False)
class JunctionDictionary:
    """The paper's two forests: one for all junctions, one for outline-corner junctions."""

    all_junctions: PackedForest
    outline_junctions: PackedForest

    @classmethod
    def load(cls, folder: str | Path) -> "JunctionDictionary":
        """Read ``dictionary_all.npz`` and ``dictionary_outline.npz`` from ``folder``."""
        folder = Path(folder)
        return cls(PackedForest.load(folder / FOREST_FILES["all"]), PackedForest.load(folder / FOREST_FILES["outline"]))

    @classmethod
    def default(cls) -> "JunctionDictionary":
        """The forests shipped inside the package (``foldsense train`` reproduces them), read once."""
        return _default_dictionary()


@functools.lru_cache(maxsize=1)
def _default_dictionary() -> JunctionDictionary:
    from importlib.resources import as_file, files

    with as_file(files("foldsense") / "data") as folder:
        if not (Path(folder) / FOREST_FILES["all"]).is_file():
            raise ModelError("no trained junction dictionary ships with this installation; run `foldsense train`")
        return JunctionDictionary.load(folder)


@dataclass(frozen=True, slots=True)
class JunctionBeliefs:
    """The dictionary's reading of every triad.

    Attributes
    ----------
    proba : (T, N_LABELS) float64
        Distribution over the forest targets *as read from the triad's first edge* (ordering 0),
        averaged over the three orderings: each ordering's answer is turned to that frame first.
    label : (T,) int64
        The most probable target (decode with :func:`decode_label`; :func:`same_layer_positions`
        then gives positions in the triad's own clockwise order).
    """

    proba: np.ndarray
    label: np.ndarray

    @property
    def class_id(self) -> np.ndarray:
        return decode_label(self.label)[0]


def classify_junctions(junctions, /, dictionary: JunctionDictionary | None = None) -> JunctionBeliefs:
    """Classify every triad with the junction dictionary (outline forest for corner triads).

    Parameters
    ----------
    junctions : Junctions
        The output of :func:`foldsense.find_junctions`.
    dictionary : JunctionDictionary, optional
        Defaults to the forests shipped with the package.
    """
    dictionary = dictionary or JunctionDictionary.default()
    t = len(junctions.triads)
    proba = np.zeros((t, N_LABELS))
    if t == 0:
        return JunctionBeliefs(proba, np.zeros(0, np.int64))
    corner = junctions.triad_corner >= 0
    per_ordering = np.zeros((t, 3, N_LABELS))
    for forest, sel in ((dictionary.all_junctions, ~corner), (dictionary.outline_junctions, corner)):
        if sel.any():
            f = junctions.features[sel][..., : len(forest.feature_names)]
            x = np.nan_to_num(f).reshape(-1, f.shape[-1])
            per_ordering[sel] = forest.predict_proba(x).reshape(int(sel.sum()), 3, N_LABELS)
    # ordering k's target (c, r) is target (c, (r - k) mod 3) read from the first edge
    labels = np.arange(N_LABELS)
    cls_id, rot = decode_label(labels)
    for k in range(3):
        moved = ordering_label(cls_id, (rot - k) % 3)
        np.add.at(proba, (slice(None), moved), per_ordering[:, k, :] / 3.0)
    return JunctionBeliefs(proba, np.argmax(proba, axis=1).astype(np.int64))
