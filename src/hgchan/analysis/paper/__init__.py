"""The paper and its supplement, reproduced: every figure's claims against hgchan's numbers.

``hgchan paper`` runs one *runner* per figure of Webber & Montenegro-Johnson (the main
text's figure 2 "full_plots", "compare_full_model", "vary_q", "send_signal"; the
supplement's "chaos_plot", "t1_t2_plot" and "full_plot"), each from the built-in presets.
A runner returns a :class:`FigureResult`: the arrays its figure is drawn from
(:mod:`hgchan.plotting.paper`) and a list of :class:`Claim` rows, each the paper's claim
(quoted briefly, with its figure or equation label), hgchan's measured number and a verdict:

- ``reproduced``: the measurement agrees within the stated tolerance;
- ``differs``: it does not, and the detail says by how much;
- ``cannot follow``: the claim does not follow from the paper's stated equations or groups
  (the detail says why);
- ``not reproduced yet``: hgchan does not compute it (no number is invented).

:func:`run_paper` runs them all or some (``only``; ``quick``: coarse grids and short runs) and
:func:`write_report` writes ``report.md`` and ``report.json``.
"""

from __future__ import annotations

from hgchan.analysis.paper.claims import (VERDICTS, Claim, FigureResult, PaperReport,
                                          Settings, relative_verdict, write_report)
from hgchan.analysis.paper.runners import RUNNERS, run_paper, runner_names

__all__ = ["RUNNERS", "VERDICTS", "Claim", "FigureResult", "PaperReport", "Settings",
           "relative_verdict", "run_paper", "runner_names", "write_report"]
