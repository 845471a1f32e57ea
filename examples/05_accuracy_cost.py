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
# # What accuracy costs in time
#
# The reduced model is integrated by a compiled RODAS4 at a relative tolerance `rtol`
# (atol = rtol × 1e-3). A looser tolerance takes fewer steps; how much does it move what
# the receiver measures? Here "PRR" is sent at a ladder of tolerances and each rung's
# window periods are compared with a tight reference (rtol = 1e-10):
#
# $$ \varepsilon = \max_k \left| \hat T_k / \hat T_k^{\mathrm{ref}} - 1 \right| $$
#
# against the channel's wall time (median of three runs). `hgchan accuracy` runs the
# fuller ladder: effects switched one at a time, the full model at several grids
# (`hgchan.analysis.accuracy.accuracy_ladder`).

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hgchan
from hgchan.analysis.accuracy.metrics import window_error

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)

RTOLS = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
REPEATS = 3

# %%
hgchan.send("PRR")  # compile (or load the numba cache) before anything is timed
reference = hgchan.send("PRR", rtol=1e-10)
ref_time = reference.trace.stats["wall_time"]


def rung(rtol: float) -> dict:
    runs = [hgchan.send("PRR", rtol=rtol) for _ in range(REPEATS)]
    error, compared = window_error(runs[0].window_periods.periods,
                                   reference.window_periods.periods)
    return {"rtol": rtol, "error": error, "windows": compared,
            "time": float(np.median([tx.trace.stats["wall_time"] for tx in runs])),
            "steps": runs[0].trace.stats["steps"], "decoded": runs[0].decoded_text}


ladder = [rung(r) for r in RTOLS]
print(f"{'rtol':>7} {'period error':>12} {'time (s)':>9} {'steps':>7} {'decoded':>7}")
for r in ladder:
    print(f"{r['rtol']:7.0e} {r['error']:12.2e} {r['time']:9.4f} {r['steps']:7d} "
          f"{r['decoded']:>7}")
print(f"reference rtol 1e-10: {ref_time:.3f} s, {reference.trace.stats['steps']} steps")
default = next(r for r in ladder if r["rtol"] == 1e-5)
print(f"hgchan's default rtol 1e-5: window periods within {default['error']:.1e} of the "
      f"reference at {ref_time / default['time']:.0f}x less time")

# %% [markdown]
# The figure: error against time on log axes. Every rung decodes "PRR"; the decoder's
# margin between levels (tens of percent in period) is far wider than any rung's error.

# %%
fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
times = [r["time"] for r in ladder]
errors = [r["error"] for r in ladder]
ax.loglog(times, errors, "o-", color="tab:blue")
for r in ladder:
    ax.annotate(f"{r['rtol']:.0e}", (r["time"], r["error"]), textcoords="offset points",
                xytext=(5, 4), fontsize=8)
ax.axvline(ref_time, color="0.5", ls="--", lw=0.8)
ax.text(ref_time, max(errors), "reference\nrtol 1e-10 ", fontsize=8, ha="right",
        va="top", color="0.4")
ax.set_xlabel("channel wall time (s), median of 3")
ax.set_ylabel("max relative error of the window periods")
ax.set_title('reduced model, "PRR" on paper-send-signal: the rtol ladder', fontsize=9)
path = OUT / "05_accuracy_cost.png"
fig.savefig(path, dpi=120)
print(f"figure: {path}")
