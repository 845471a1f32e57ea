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
# # Send "PRR" and look at the signal
#
# The sender gel holds a strain $E$ per symbol window (the paper's ternary code: each
# letter is three digits, levels 0, 0.2, 0.4, windows of $\Delta\tau = 250$). The strain
# changes the period both coupled gels oscillate at; the receiver gel's width is all the
# receiver sees. It measures one period per window and the decoder inverts the period
# formula $T(E)$ back into a symbol.
#
# `hgchan.send` runs the whole chain and returns a `Transmission`: the verdict
# (`ok`, `decoded_text`, `symbol_errors`), the trace (`trace.t`, `trace.width`), the
# receiver's per-window periods (`window_periods`) and the decisions (`decoded`).

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import hgchan
from hgchan.plotting.transmission import plot_transmission

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)

# %%
tx = hgchan.send("PRR")  # scene "paper-send-signal", protocol "paper-ternary"
print(f"sent {tx.text!r}, decoded {tx.decoded_text!r}: {tx.symbol_errors} symbol "
      f"errors of {len(tx.sent_symbols)}, ok = {tx.ok}")

# %% [markdown]
# One row per symbol window: the strain sent, the period the receiver measured (the median
# of the settled periods in the window), the receiver's status and the decided symbol.

# %%
print(f"{'window':>6} {'tau':>13} {'E sent':>7} {'T (tau)':>8} {'periods':>7} "
      f"{'status':>8} {'sent':>4} {'got':>4}")
for wp, E, sent, got in zip(tx.window_periods, tx.schedule.levels, tx.sent_symbols,
                            tx.decoded.symbols):
    print(f"{wp.index:>6} {wp.start:6.0f}-{wp.end:<6.0f} {E:7.2f} {wp.period:8.3f} "
          f"{wp.periods.size:>7} {wp.status:>8} {sent:>4} {got:>4}")
print("reference period of each level:",
      ", ".join(f"T(E={E:g}) = {T:.2f}" for E, T in
                zip(tx.protocol.levels, tx.decoded.reference_periods)))

# %% [markdown]
# The figure: (a) the strain sent and the strain recovered per window, (b) both gels'
# widths, (c) the receiver gel's instantaneous frequency, (d) the measured periods with the
# window estimates against each level's reference period.

# %%
path = plot_transmission(tx, OUT / "01_send_prr.png")
print(f"figure: {path}")
