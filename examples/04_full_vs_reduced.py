# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The full model against the reduced one
#
# hgchan has two channel models of the same chemistry:
#
# - **full** (py-pde grids, compiled): gels resolved in space, poroelastic swelling,
#   species diffusing through the water gap;
# - **reduced** (the paper's ODEs): well-mixed gels, instant swelling, quasi-static water.
#
# The reduction drops the species the water gap stores; lumping that storage back onto the
# gels (`water = "quasi-static-storage"`, `storage=True` below) restores agreement:
# docs/design.md §5.7 documents 2 % in period at Da = 1 and 1e-4 at Da = 0.01. Without it
# the reduced model oscillates about three times too fast here.
#
# `hgchan.analysis.compare.compare_models` (the library behind `hgchan compare`) runs both
# models at a constant strain and measures their steady periods. The scene is
# `short-gap-full` (ℓ = 4, Da = 0.1), on a coarse grid of 16 cells per subdomain.

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import hgchan
from hgchan.analysis.compare import compare_models
from hgchan.plotting.compare import plot_comparison

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)

scene = hgchan.load_scene("short-gap-full")
STRAINS = [0.0, 0.1, 0.2, 0.3, 0.4]

# %%
rows = []
for E in STRAINS:
    stored = compare_models(scene, duration=800, strain=E, storage=True, cells=16)
    plain = compare_models(scene, duration=800, strain=E, storage=False, cells=16)
    rows.append((E, stored, plain))
print(f"{'E':>4} {'full':>9} {'reduced+storage':>16} {'ratio':>7} {'reduced':>9} {'ratio':>7}")
for E, stored, plain in rows:
    print(f"{E:4.1f} {stored.full_period:9.3f} {stored.reduced_period:16.3f} "
          f"{stored.period_ratio:7.4f} {plain.reduced_period:9.3f} {plain.period_ratio:7.4f}")
worst = max(abs(s.period_ratio - 1) for _, s, _ in rows)
print(f"reduced model with storage within {worst:.2%} of the full model "
      f"(documented: 2 % at Da = 1); full model wall time "
      f"{sum(s.full.stats['wall_time'] for _, s, _ in rows):.1f} s, reduced "
      f"{sum(s.reduced.stats['wall_time'] for _, s, _ in rows):.2f} s")

# %% [markdown]
# The figure: the steady period against the strain for the three; and, from
# `hgchan.plotting.compare`, the traces of one comparison (E = 0.2): the full model's Y at
# x = ℓ against the reduced model's Y2, and both receiver widths.

# %%
fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
ax.plot(STRAINS, [s.full_period for _, s, _ in rows], "ko-", label="full (py-pde grid)")
ax.plot(STRAINS, [s.reduced_period for _, s, _ in rows], "s--", color="tab:red",
        label="reduced, gap storage lumped on the gels")
ax.plot(STRAINS, [p.reduced_period for _, _, p in rows], "^:", color="tab:blue",
        label="reduced (the paper's)")
ax.set_xlabel("sender strain E")
ax.set_ylabel("steady period (tau)")
ax.set_title(f"scene {scene.name}: Q = {scene.physical_coupling:g}, Da = {scene.Da:g}",
             fontsize=9)
ax.legend(fontsize=8)
path = OUT / "04_full_vs_reduced.png"
fig.savefig(path, dpi=120)
traces = plot_comparison(rows[2][1], OUT / "04_full_vs_reduced_traces.png")
print(f"figures: {path}, {traces}")
