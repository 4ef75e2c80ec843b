"""Training the junction dictionary from synthetic scenes (beside the pipeline).

``foldsense train`` calls :func:`train_dictionary`: scenes from training seeds (never evaluation
seeds), their junctions labelled by :mod:`foldsense.truth`, and the paper's two forests — one for
all junctions, one for outline-corner junctions only — fitted with 160 trees of depth at most 20,
packed as :class:`~foldsense.dictionary.PackedForest` and saved with their training config.
"""

from __future__ import annotations

import platform
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import sklearn
from tqdm import tqdm

from . import __version__
from .dictionary import FOREST_FILES, PackedForest
from .evaluate import TRAIN_SEEDS
from .junctions import FEATURE_NAMES, PAPER_FEATURE_NAMES
from .synth import make_scene
from .truth import label_scene

__all__ = ["TrainingConfig", "Samples", "collect_samples", "train_dictionary"]


@dataclass(frozen=True, slots=True)
class TrainingConfig:
    """How the shipped forests are made; everything needed to reproduce them.

    Attributes
    ----------
    scenes : int
        Training scenes, seeds ``first_seed …``; folds alternate 1, 2.
    first_seed : int
        Must lie in :data:`~foldsense.evaluate.TRAIN_SEEDS` with all the others.
    n_estimators, max_depth : int
        The paper's 160 trees of depth 20.
    cap_per_target : int
        At most this many orderings per forest target (the paper used 200 examples per type).
    seed : int
        The forests' random state.
    features : {"extended", "paper"}
        All of :data:`~foldsense.junctions.FEATURE_NAMES`, or the paper's ten only (the ablation).
    """

    scenes: int = 300
    first_seed: int = 0
    n_estimators: int = 160
    max_depth: int = 20
    cap_per_target: int = 600
    seed: int = 0
    features: str = "extended"

    def __post_init__(self) -> None:
        if self.features not in ("extended", "paper"):
            raise ValueError(f"features must be 'extended' or 'paper', not {self.features!r}")
        last = self.first_seed + self.scenes - 1
        if self.first_seed not in TRAIN_SEEDS or last not in TRAIN_SEEDS:
            raise ValueError(f"training seeds {self.first_seed}..{last} leave the training range {TRAIN_SEEDS}")


@dataclass(frozen=True, slots=True)
class Samples:
    """Forest inputs: one row per triad ordering.

    Attributes
    ----------
    x : (S, F) float64
        :data:`~foldsense.junctions.FEATURE_NAMES`.
    y : (S,) int64
        Forest targets.
    outline : (S,) bool
        The triad is an outline corner with an interior edge.
    seed : (S,) int64
        Scene seed of each row.
    """

    x: np.ndarray
    y: np.ndarray
    outline: np.ndarray
    seed: np.ndarray


def collect_samples(seeds, *, progress: bool = True) -> Samples:
    """Label the junctions of one scene per seed (folds alternate 1, 2) and stack their orderings."""
    xs, ys, outs, ss = [], [], [], []
    for seed in tqdm(list(seeds), desc="scenes", unit="scene", disable=not progress):
        labelled = label_scene(make_scene(int(seed), n_folds=1 + int(seed) % 2))
        if labelled is None:
            continue
        j = labelled.junctions
        xs.append(j.features.reshape(-1, j.features.shape[-1]))
        ys.append(labelled.targets.reshape(-1))
        outs.append(np.repeat(j.triad_corner >= 0, 3))
        ss.append(np.full(labelled.targets.size, int(seed)))
    if not xs:
        return Samples(np.zeros((0, len(FEATURE_NAMES))), np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0, np.int64))
    return Samples(np.nan_to_num(np.concatenate(xs)), np.concatenate(ys), np.concatenate(outs), np.concatenate(ss))


def _fit(samples: Samples, select: np.ndarray, config: TrainingConfig, metadata: dict) -> PackedForest:
    from sklearn.ensemble import RandomForestClassifier

    rng = np.random.default_rng(config.seed)
    idx = []
    for target in np.unique(samples.y[select]):
        rows = np.flatnonzero(select & (samples.y == target))
        idx.append(rng.choice(rows, min(config.cap_per_target, len(rows)), replace=False))
    idx = np.sort(np.concatenate(idx))
    names = FEATURE_NAMES if config.features == "extended" else PAPER_FEATURE_NAMES
    forest = RandomForestClassifier(
        n_estimators=config.n_estimators, max_depth=config.max_depth, random_state=config.seed, n_jobs=1
    ).fit(samples.x[idx][:, : len(names)], samples.y[idx])
    counts = np.bincount(samples.y[idx], minlength=1).tolist()
    return PackedForest.from_sklearn(
        forest, {**metadata, "training_rows": int(len(idx)), "rows_per_target": counts}, feature_names=names
    )


def train_dictionary(config: TrainingConfig = TrainingConfig(), out_dir: str | Path | None = None, *, progress: bool = True) -> dict[str, PackedForest]:
    """Train the two forests from ``config`` and (if ``out_dir``) save them there.

    Returns ``{"all": PackedForest, "outline": PackedForest}``.
    """
    samples = collect_samples(range(config.first_seed, config.first_seed + config.scenes), progress=progress)
    if len(samples.y) == 0:
        raise ValueError("no junctions in the training scenes")
    metadata = {
        "training_config": asdict(config),
        "foldsense": __version__,
        "scikit_learn": sklearn.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }
    forests = {
        "all": _fit(samples, np.ones(len(samples.y), bool), config, {**metadata, "forest": "all junctions"}),
        "outline": _fit(samples, samples.outline, config, {**metadata, "forest": "outline junctions"}),
    }
    if out_dir is not None:
        for name, forest in forests.items():
            forest.save(Path(out_dir) / FOREST_FILES[name])
    return forests
