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
# # Writing your own receiver
#
# A receiver turns the observed width $w(t)$ of the receiver gel and the symbol windows
# $[t_s, t_e)$ into one period estimate per window (`hgchan.receiver.base`). A new one is
# a subclass of `Receiver` with a `name` and a `measure(t, w, windows)` method; defining the
# class registers it, and `hgchan.send(..., receiver=NAME)` accepts the name at once. In
# the package it would be one new file in `src/hgchan/receiver/`; here it lives in the
# script.
#
# This one is the simplest possible: the times $w$ rises through the middle of its range,
# $(\min w + \max w)/2$, linearly interpolated, with no hysteresis. The base module's
# `periods_from_events` turns one event per cycle into the per-window periods, the
# settled-period rule (`settle_periods`) and each window's status.

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hgchan
from hgchan.receiver import receiver_names
from hgchan.receiver.base import Receiver, WindowPeriods, periods_from_events

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)


# %%
class MidLevelReceiver(Receiver):
    """Periods between upward crossings of the record's mid-range (no hysteresis)."""

    name = "mid-level"

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        if t.size < 2:
            return periods_from_events(np.empty(0), windows, settle_periods=0,
                                       tolerance=self.tolerance)
        level = 0.5 * (w.min() + w.max())
        up = np.flatnonzero((w[:-1] < level) & (w[1:] >= level))
        w0, w1 = w[up], w[up + 1]
        times = t[up] + (t[up + 1] - t[up]) * (level - w0) / (w1 - w0)
        return periods_from_events(times, windows, settle_periods=self.settle_periods,
                                   tolerance=self.tolerance)


print("registered receivers:", ", ".join(receiver_names()))

# %% [markdown]
# Send "PRR" through it, by name, and set its periods beside the built-in `zero-crossing`
# receiver's (the Schmitt-triggered crossings of a running mean).

# %%
mine = hgchan.send("PRR", receiver="mid-level")
builtin = hgchan.send("PRR", receiver="zero-crossing")
print(f"mid-level: decoded {mine.decoded_text!r}, {mine.symbol_errors} symbol errors")
gap = np.max(np.abs(mine.window_periods.periods / builtin.window_periods.periods - 1))
print(f"window periods of mid-level and zero-crossing differ by at most {gap:.1e}")

# %% [markdown]
# How does it hold up under camera noise? A threshold without hysteresis counts the noise
# near the threshold as extra crossings, and the noisy extremes move the threshold itself.
# Both receivers read the same noisy frames (same seeds) at a few noise levels (the
# noise-free record has 3 to 7 periods a window). Here both hold to 10 % noise and both
# fail from 15 % on; at 20 % the mid-level threshold counts twice the spurious crossings
# of the Schmitt trigger.

# %%
NOISE = [0.0, 0.05, 0.1, 0.15, 0.2]
SEEDS = range(2)
ser: dict[str, list[float]] = {}
periods: dict[str, list[float]] = {}
for name in ("mid-level", "zero-crossing"):
    ser[name], periods[name] = [], []
    for noise in NOISE:
        runs = [hgchan.send("PRR", receiver=name, measurement_noise=noise, seed=s)
                for s in SEEDS]
        ser[name].append(sum(tx.symbol_errors for tx in runs) / (9 * len(runs)))
        periods[name].append(float(np.median([wp.periods.size for tx in runs
                                               for wp in tx.window_periods])))
print(f"{'noise':>5} {'SER mid-level':>13} {'zero-crossing':>13}   periods a window "
      "(median): mid-level, zero-crossing")
for k, noise in enumerate(NOISE):
    print(f"{noise:5.2f} {ser['mid-level'][k]:13.3f} {ser['zero-crossing'][k]:13.3f}   "
          f"{periods['mid-level'][k]:.0f}, {periods['zero-crossing'][k]:.0f}")

# %%
fig, (ax_t, ax_s, ax_n) = plt.subplots(1, 3, figsize=(14, 4), constrained_layout=True)
for tx, style in ((builtin, "o"), (mine, "x")):
    for wp in tx.window_periods:
        ax_t.plot(wp.crossings[:-1], wp.periods, style, ms=4,
                  color="tab:blue" if tx is builtin else "tab:red")
ax_t.plot([], [], "o", color="tab:blue", label="zero-crossing")
ax_t.plot([], [], "x", color="tab:red", label="mid-level (this script)")
ax_t.set_xlabel("tau")
ax_t.set_ylabel("period (tau)")
ax_t.set_title('periods measured in each window, "PRR", no noise', fontsize=9)
ax_t.legend(fontsize=8)
for name, marker in (("zero-crossing", "o-"), ("mid-level", "x-")):
    ax_s.plot(NOISE, ser[name], marker, label=name)
ax_s.set_xlabel("measurement noise (fraction of the swing)")
ax_s.set_ylabel(f"symbol error rate ({9 * len(SEEDS)} symbols)")
ax_s.set_ylim(-0.03, 1.03)
ax_s.set_title("the same frames through both receivers", fontsize=9)
ax_s.legend(fontsize=8)
for name, marker in (("zero-crossing", "o-"), ("mid-level", "x-")):
    ax_n.semilogy(NOISE, periods[name], marker, label=name)
ax_n.set_xlabel("measurement noise (fraction of the swing)")
ax_n.set_ylabel("periods counted a window (median)")
ax_n.set_title("spurious crossings", fontsize=9)
ax_n.legend(fontsize=8)
path = OUT / "07_own_receiver.png"
fig.savefig(path, dpi=120)
print(f"figure: {path}")
