# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Synthetic scenes and the depth stage
#
# What the generator draws, how its sensor model compares with the two real Kinect-type frames
# in `../shared/real`, and what the depth stage (table plane, height map, garment mask) makes of
# both. Kept as a jupytext source; CI runs it as a script (pictures go to `notebook_out/`).

# %% tags=["parameters"]
from pathlib import Path

N_SCENES = 3
OUT = Path("notebook_out")
REAL = Path("../shared/real") if Path("../shared/real").is_dir() else Path(__file__).resolve().parents[2] / "shared" / "real"

# %%
import numpy as np

import foldsense as fs
from foldsense import plot
from foldsense.synth import make_scene, sensor_statistics

scenes = [make_scene(seed, n_folds=seed % 3) for seed in range(N_SCENES)]
for scene in scenes:
    print(scene, "flap fractions", np.round(scene.flap_fractions, 2))
plot.write_png(OUT / "scenes.png", np.vstack([plot.scene_preview(s) for s in scenes]))

# %% [markdown]
# ## The sensor model against the real frames

# %%
rows = {}
for path in sorted(REAL.glob("cloD*.png")):
    rows[path.name] = sensor_statistics(fs.prepare_depth(fs.load_depth(path)))
for scene in scenes:
    try:
        rows[f"synthetic seed {scene.seed}"] = sensor_statistics(fs.prepare_depth(scene.depth))
    except fs.FoldsenseError as exc:
        print(scene, "->", exc)
keys = ["same_neighbour_fraction", "neighbour_diff_mm", "table_sigma_mm", "column_range_mm", "step_inverse_m"]
print("frame".ljust(24), *(k[:14].rjust(15) for k in keys))
for name, st in rows.items():
    print(name.ljust(24), *(f"{st[k]:15.4g}" for k in keys))

# %% [markdown]
# ## The depth stage on a real frame and a synthetic one, side by side

# %%
real_depth = fs.load_depth(REAL / "cloD00023.png")
real = fs.prepare_depth(real_depth)
# a synthetic frame at the real frame's distance (the noise grows with depth squared)
twin = make_scene(1_000_003, n_folds=1, distance_range=(1.1, 1.2))
synthetic = fs.prepare_depth(twin.depth)
plot.write_png(
    OUT / "real_vs_synthetic.png",
    np.vstack([
        plot.side_by_side(plot.depth_colours(real_depth), plot.depth_colours(twin.depth),
                          captions=("real cloD00023: depth", f"synthetic {twin.garment_type}: depth")),
        plot.side_by_side(plot.height_colours(real.height, 0.015), plot.height_colours(synthetic.height, 0.015),
                          captions=("real: height above table, 0-15 mm", "synthetic: height above table, 0-15 mm")),
    ]),
)
print(real)
print(synthetic)
