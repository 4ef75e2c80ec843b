"""The package's shape: stages import only upstream stages, public names are exported."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import foldsense

PKG = Path(foldsense.__file__).resolve().parent

# the pipeline, upstream first; a stage may import only stages before it, plus types, errors,
# modelfile (the shared plain-array model format), raster (shared mask operations) and threads
# (the BLAS thread limit)
PIPELINE = ["depth", "edges", "junctions", "dictionary", "axis", "graph", "search", "layers", "analysis", "pipeline"]
BESIDE = {"synth", "evaluate", "plot", "cli", "demo", "truth", "training"}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            module = (node.module or "").split(".")[0]
            if module:
                names.add(module)
            else:
                names.update(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize("stage", [s for s in PIPELINE if (PKG / f"{s}.py").exists()])
def test_stage_imports_only_upstream(stage):
    allowed = {"types", "errors", "modelfile", "raster", "threads", *PIPELINE[: PIPELINE.index(stage)]}
    used = _imports(PKG / f"{stage}.py")
    assert used <= allowed, f"{stage} imports {sorted(used - allowed)}"
    assert not used & BESIDE


def test_only_graph_imports_gtsam():
    for path in PKG.rglob("*.py"):
        if path.stem != "graph":
            assert "gtsam" not in path.read_text(), path


def test_public_names_are_exported():
    for name in foldsense.__all__:
        assert hasattr(foldsense, name), name
    assert foldsense.Label.AXIS.value == 0 and str(foldsense.Label.NOISE) == "noise"
