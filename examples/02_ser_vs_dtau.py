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
# # Symbol error rate against the symbol time, for every receiver
#
# A shorter symbol window $\Delta\tau$ sends faster but leaves the receiver fewer periods
# to measure; with a noisy camera (`measurement_noise = 0.05`: 5 % of the swing) the
# error rate climbs as $\Delta\tau$ shrinks towards a few periods.
#
# `hgchan.sweep` follows the field's `sim_ber` convention: each cell sends messages until
# it has seen `target_errors` symbol errors or sent `max_symbols` symbols. It returns a
# pandas DataFrame, one row per cell, with `ser` and its 95 % interval
# (`ser_low`, `ser_high`). The symbol counts are kept small here so the example runs in
# seconds; raise `max_symbols` for tighter intervals.

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

import hgchan
from hgchan.receiver import receiver_names

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)

DTAU = [40, 60, 80, 100]
NOISE = 0.05

# %%
tables = []
for name in receiver_names():
    table = hgchan.sweep({"dtau": DTAU}, receiver=name, max_symbols=100, target_errors=40,
                         measurement_noise=NOISE)
    tables.append(table.assign(receiver=name))
ser = pd.concat(tables, ignore_index=True)
print(ser.pivot(index="dtau", columns="receiver", values="ser").to_string(
    float_format=lambda x: f"{x:.3f}"))
print("symbols per cell:", int(ser.symbols.min()), "to", int(ser.symbols.max()))

# %% [markdown]
# The figure: SER with its 95 % interval on a log axis. A cell without errors has SER 0,
# which a log axis cannot show: it is drawn as its interval's upper bound (a triangle).

# %%
fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
for k, (name, cells) in enumerate(ser.groupby("receiver", sort=True)):
    shift = 1.0 + 0.015 * (k - 2)  # side by side, so the intervals do not overlap
    seen = cells[cells.ser > 0]
    line = ax.errorbar(seen.dtau * shift, seen.ser,
                       yerr=[seen.ser - seen.ser_low, seen.ser_high - seen.ser],
                       marker="o", ms=4, capsize=2, label=name)
    bound = cells[cells.ser == 0]
    ax.plot(bound.dtau * shift, bound.ser_high, "v", ms=5, color=line[0].get_color())
ax.set_yscale("log")
ax.set_xlabel(r"symbol time $\Delta\tau$ (tau)")
ax.set_ylabel("symbol error rate")
ax.set_title(f"PRR's protocol at {NOISE:.0%} measurement noise "
             "(triangles: no errors, 95 % upper bound)", fontsize=9)
ax.legend(fontsize=8)
path = OUT / "02_ser_vs_dtau.png"
fig.savefig(path, dpi=120)
print(f"figure: {path}")
