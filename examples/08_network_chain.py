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
# # A row of gels, with and without relays
#
# Beyond two gels, hgchan simulates networks: gels coupled along the edges of a graph
# (`hgchan network list`). `relay-row` is a row of three strongly coupled pairs joined by
# weak links: the sender `tx` with `f0`, then `h1`–`f1`, then `h2`–`rx`. Across a weak
# link a pair hardly follows its neighbour's period: the message does not travel down the
# row by itself. The relays
# `h1` and `h2` decode what they hear and re-send it with their own strain
# (decode-and-forward). `passive-row` is the same gels and couplings with the relays
# passive.
#
# `hgchan.send_network(text, scene)` returns a `NetworkTransmission`: one verdict per
# receiving gel (`.links`), and the trace of every gel; `hgchan.plotting.network` draws
# the strains, the widths of all gels (a kymograph) and every gel's period.

# %%
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np

import hgchan
from hgchan.network.diagnostics import period_track
from hgchan.plotting.network import plot_network

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)

# %%
results = {name: hgchan.send_network("PRR", name) for name in ("relay-row", "passive-row")}
for name, net in results.items():
    roles = ", ".join(f"{g}={gel.role}" for g, gel in zip(net.scene.names, net.scene.gels))
    print(f"{name}: {roles}")
    for link in net.links:
        print(f"  {link.name} ({link.role}, {link.hops} hops from the sender): decoded "
              f"{link.decoded_text!r}, {link.symbol_errors} of {len(link.sent)} symbol "
              f"errors")
    spans = []
    for i, gel in enumerate(net.scene.names):
        _, T = period_track(net.trace, i)
        T = T[np.isfinite(T)]
        spans.append(f"{gel} {np.percentile(T, 5):.1f}-{np.percentile(T, 95):.1f}")
    print("  period range (5-95 %, tau) per gel: " + ", ".join(spans))

# %% [markdown]
# The figures: with relays, each relay's strain repeats the sender's message one symbol
# later and its pair's period follows it; without relays the far pairs stay near one
# period whatever the sender sends.

# %%
for name, net in results.items():
    path = OUT / f"08_network_{name}.png"
    plot_network(net, path)
    print(f"figure: {path}")
