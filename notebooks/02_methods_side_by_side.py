# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # DFS and the factor graph, side by side
#
# The same held-out scenes through `foldsense.analyze` with `method="dfs"` (the paper's
# depth-first search) and `method="graph"` (the joint labelling), scored the way
# `foldsense evaluate pipeline` scores them, plus the factor-graph ablations in `graphs/`.
# The default size is small so CI can run it; raise `N_SCENES` for figures worth quoting. `SCENE`
# draws the scenes otherwise (any `SceneConfig` field, as `foldsense evaluate pipeline --scene`
# does): `{"flap_fraction": (0.47, 0.53)}` for half folds, `{"thickness_range": (0.004, 0.01)}`
# for the real frames' thicker cloth.

# %% tags=["parameters"]
from pathlib import Path

N_SCENES = 2
FOLDS = 1
MODELS = ("full", "no_closure")
SCENE: dict = {}
OUT = Path("notebook_out")

# %%
import numpy as np

import foldsense as fs
from foldsense import plot
from foldsense.evaluate import EVAL_SEEDS, score_scene
from foldsense.synth import make_scene

OUT.mkdir(exist_ok=True)
rows = []
for seed in range(EVAL_SEEDS.start, EVAL_SEEDS.start + N_SCENES):
    scene = make_scene(seed, n_folds=FOLDS, **SCENE)
    try:
        runs = {"dfs": fs.analyze(scene.depth, n_folds=FOLDS, method="dfs")}
    except fs.FoldsenseError as exc:
        print(seed, "refused:", exc)
        continue
    for model in MODELS:
        runs[f"graph/{model}"] = fs.analyze(scene.depth, n_folds=FOLDS, method="graph", graph=model)
    for name, res in runs.items():
        o = score_scene(scene, res)
        rows.append((seed, name, o.axes_matched, o.flaps_correct, res.timings_ms["total"]))
    panels = [plot.draw_analysis(plot.height_colours(res.frame.height, 0.02), res) for res in runs.values()]
    plot.write_png(OUT / f"methods_{seed}.png", plot.side_by_side(*panels, captions=tuple(runs)))

# %% [markdown]
# Per method: axes matched and flaps right (IoU ≥ 0.8) over the scenes, and the median time.

# %%
for name in dict.fromkeys(r[1] for r in rows):
    sel = [r for r in rows if r[1] == name]
    print(f"{name:<18} axes {sum(r[2] for r in sel)}/{len(sel) * FOLDS}  flaps {sum(r[3] for r in sel)}/{len(sel) * FOLDS}  "
          f"median {np.median([r[4] for r in sel]):.0f} ms")

# %% [markdown]
# Each model against DFS on the same scenes: is the difference in flaps (all right) more than
# chance? The paired-bootstrap interval and the exact McNemar test over the scenes only one of
# the two got right (`foldsense.evaluate.paired_difference`; with two scenes, nothing can be).

# %%
from foldsense.evaluate import paired_difference

seeds = sorted({r[0] for r in rows})
flaps = {name: np.array([r[3] >= FOLDS for s in seeds for r in rows if r[0] == s and r[1] == name])
         for name in dict.fromkeys(r[1] for r in rows)}
for name in list(flaps)[1:]:
    d = paired_difference(flaps["dfs"], flaps[name])
    print(f"{name:<18} flaps {d.method_rate:.0%} vs dfs {d.baseline_rate:.0%}: {d.difference:+.0%} "
          f"[{d.low:+.0%}, {d.high:+.0%}], alone {d.method_only} / {d.baseline_only}, McNemar p {d.p_value:.2f}")
