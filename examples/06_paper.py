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
# # The paper in one call
#
# `hgchan paper` regenerates the figures of Webber & Montenegro-Johnson's paper and its
# supplement from the built-in presets. Each figure comes with its claims: the paper's
# sentence, hgchan's measured number and a verdict, one of
#
# - **reproduced**: within the stated tolerance;
# - **differs**: it does not, and the row says by how much;
# - **cannot follow**: the claim does not follow from the paper's stated equations;
# - **not reproduced yet**: hgchan does not compute it (no number is invented).
#
# From Python it is one call, `hgchan.paper(out, quick=True)`: `quick=True` uses coarse
# grids and short runs (the CLI's `hgchan paper --quick`, about a minute on 2 cores). It
# draws the paper's figures into `out` and writes `report.md` and `report.json` there.

# %%
import json
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import hgchan
from hgchan.analysis.paper import VERDICTS

OUT = Path(os.environ.get("HGCHAN_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="hgchan-ex-"))
OUT.mkdir(parents=True, exist_ok=True)
FIGURES = OUT / "06_paper"
FIGURES.mkdir(exist_ok=True)

# %%
report = hgchan.paper(FIGURES, quick=True, on_runner=lambda name, figures, wall, cpu: print(
    f"  runner {name}: {wall:.1f} s"))
md, js = report.files
print(report.summary_lines()[0])
for claim in report.paper_claims():
    print(f"  {claim.verdict:>18}  {claim.label}: {claim.measured}")
print(f"paper figures: {sum(1 for f in report.figures if f.image)} in {FIGURES}; "
      f"report: {md.name}, {js.name}")

# %% [markdown]
# A summary figure: the verdicts of the paper's claims, figure by figure (each claim
# counted once, where it first appears).

# %%
colours = {"reproduced": "tab:green", "differs": "gold", "cannot follow": "tab:red",
           "not reproduced yet": "0.7"}
counted = {id(c) for c in report.paper_claims()}
rows = {f.name: {v: sum(1 for c in f.claims if id(c) in counted and c.verdict == v)
                 for v in VERDICTS} for f in report.figures}
rows = {name: row for name, row in rows.items() if sum(row.values())}
fig, ax = plt.subplots(figsize=(7, 0.35 * len(rows) + 1.6), constrained_layout=True)
left = [0] * len(rows)
for verdict in VERDICTS:
    counts = [row[verdict] for row in rows.values()]
    ax.barh(list(rows), counts, left=left, color=colours[verdict], label=verdict)
    left = [a + b for a, b in zip(left, counts)]
ax.invert_yaxis()
ax.xaxis.get_major_locator().set_params(integer=True)
ax.set_xlabel("claims of the paper")
ax.legend(fontsize=8, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.12),
          frameon=False)
n = report.counts()
ax.set_title(f"hgchan paper --quick: {len(counted)} claims, {n['reproduced']} reproduced, "
             f"{n['differs']} differ, {n['cannot follow']} cannot follow", fontsize=9)
path = OUT / "06_paper.png"
fig.savefig(path, dpi=120)
print(f"figure: {path}")
stored = json.loads(js.read_text())
print(f"report.json: quick = {stored['quick']}, verdicts {stored['verdicts']}")
