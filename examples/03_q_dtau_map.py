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
# # A map of the symbol error rate over coupling Q and symbol time Δτ
#
# The two gels talk through the water between them; the coupling $Q$ says how strongly.
# Strongly coupled gels lock onto one shared period, and the sender's strain sets it.
# Weakly coupled ones oscillate at their own periods, and the receiver gel stops listening.
# Too short a window ($\Delta\tau$) holds too few periods to measure.
#
# `hgchan.sweep` over a grid of two axes gives one row per cell; `table.pivot(...)` turns
# it into the map.

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hgchan

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)

# %%
table = hgchan.sweep({"Q": [0.001, 0.01, 0.03, 0.1, 1, 40], "dtau": [60, 100, 150]},
                     max_symbols=60, target_errors=20, measurement_noise=0.02)
ser = table.pivot(index="Q", columns="dtau", values="ser")
print(ser.to_string(float_format=lambda x: f"{x:.3f}"))
print(f"{len(table)} cells, {int(table.symbols.sum())} symbols, "
      f"{table.wall_time.sum():.1f} s of channel time")

# %% [markdown]
# The map: each cell's SER as a colour and a number (the count of symbols behind it is
# small here; raise `max_symbols` for a finer estimate).

# %%
fig, ax = plt.subplots(figsize=(6, 5), constrained_layout=True)
image = ax.imshow(ser.to_numpy(), origin="lower", aspect="auto", cmap="magma_r",
                  vmin=0.0, vmax=1.0)
ax.set_xticks(range(ser.shape[1]), [f"{v:g}" for v in ser.columns])
ax.set_yticks(range(ser.shape[0]), [f"{v:g}" for v in ser.index])
for (i, j), value in np.ndenumerate(ser.to_numpy()):
    ax.text(j, i, f"{value:.2f}", ha="center", va="center", fontsize=8,
            color="white" if value > 0.5 else "black")
ax.set_xlabel(r"symbol time $\Delta\tau$ (tau)")
ax.set_ylabel("coupling Q")
ax.set_title("symbol error rate, paper-ternary at 2 % camera noise", fontsize=9)
fig.colorbar(image, ax=ax, label="SER")
path = OUT / "03_q_dtau_map.png"
fig.savefig(path, dpi=120)
print(f"figure: {path}")
