"""The theory beside Monte Carlo (``hgchan compare-receivers --theory --theory-plot FILE``).

Two panels, drawn from the numbers the command reports (``--json``: ``theory`` and
``rows``), nothing recomputed:

- left, per level: the Gaussian decision model's error probability :math:`P_j` with the
  core (MAD) width and with the full spread (standard deviation), and the erasure share
  :math:`\\varepsilon_j` of the steady-state windows (:mod:`hgchan.analysis.theory`);
- right, the SER: the measured SER of every receiver/decoder pair with its 95 % Wilson
  interval (a pair with zero errors is drawn as an upper bound at the interval's upper end,
  an open downward triangle, as in :mod:`hgchan.plotting.sweep`), and the two predictions
  (core, full spread) as horizontal lines, to be read against the zero-crossing/formula
  pair they predict.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hgchan.plotting.figure import LEGEND_STYLE, pyplot, save_figure

__all__ = ["TheoryPoints", "plot_theory", "theory_figure", "theory_points"]

PREDICTED_PAIR = ("zero-crossing", "formula")


@dataclass(frozen=True)
class TheoryPoints:
    """What the figure draws (module docstring)."""

    levels: np.ndarray
    p_error: np.ndarray
    p_error_std: np.ndarray
    erasures: np.ndarray
    pairs: list[str]
    ser: np.ndarray
    ser_low: np.ndarray
    ser_high: np.ndarray
    bound: np.ndarray  # zero errors: drawn as an upper bound
    predicted: float
    predicted_std: float


def theory_points(prediction: dict[str, Any], rows: list[dict[str, Any]]) -> TheoryPoints:
    """The numbers of the figure from the command's ``theory`` and ``rows``.

    >>> p = theory_points({"ser": 0.1, "ser_std": 0.2, "levels": [
    ...     {"level": 0.0, "p_error": 0.1, "p_error_std": 0.2, "erasures": 0.0}]},
    ...     [{"receiver": "zero-crossing", "decoder": "formula", "errors": 0,
    ...       "ser": 0.0, "ser_low": 0.0, "ser_high": 0.06}])
    >>> p.pairs, p.bound.tolist(), p.predicted
    (['zero-crossing / formula'], [True], 0.1)
    """
    lv = prediction["levels"]

    def col(rs: list[dict[str, Any]], k: str) -> np.ndarray:
        return np.array([np.nan if r[k] is None else r[k] for r in rs], dtype=float)

    return TheoryPoints(col(lv, "level"), col(lv, "p_error"), col(lv, "p_error_std"),
                        col(lv, "erasures"),
                        [f"{r['receiver']} / {r['decoder']}" for r in rows],
                        col(rows, "ser"), col(rows, "ser_low"), col(rows, "ser_high"),
                        np.array([r["errors"] == 0 for r in rows], dtype=bool),
                        float(prediction["ser"]), float(prediction["ser_std"]))


def theory_figure(points: TheoryPoints, *, title: str = "") -> Any:
    """The two panels (module docstring)."""
    plt = pyplot()
    fig, (ax_l, ax_r) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True,
                                     gridspec_kw={"width_ratios": [1, 1.6]})
    x = np.arange(points.levels.size)
    ax_l.plot(x, points.p_error, "o", color="k", label="P(error), core width")
    ax_l.plot(x, points.p_error_std, "s", color="tab:red", mfc="none",
              label="P(error), full spread")
    ax_l.plot(x, points.erasures, "x", color="0.4", label="erasures")
    ax_l.set_xticks(x, [f"E = {v:g}" for v in points.levels])
    ax_l.set_ylabel("per level")
    ax_l.set_ylim(-0.05, 1.05)
    ax_l.legend(**{**LEGEND_STYLE, "ncol": 1})
    ax_l.set_title("Gaussian decision model", loc="left", fontsize=9)

    xr = np.arange(len(points.pairs))
    meas = ~points.bound
    err = np.vstack([points.ser - points.ser_low, points.ser_high - points.ser])
    if meas.any():
        ax_r.errorbar(xr[meas], points.ser[meas], yerr=err[:, meas], fmt="o", color="k",
                      capsize=3, label="measured, 95 % interval")
    if points.bound.any():
        ax_r.plot(xr[points.bound], points.ser_high[points.bound], "v", color="k",
                  mfc="none", ms=8, ls="none", label="0 errors: upper bound")
    ax_r.set_xlim(-0.5, len(points.pairs) - 0.5)
    ax_r.axhline(points.predicted, color="tab:blue", lw=1.2,
                 label=f"theory, core {points.predicted:.3g}")
    ax_r.axhline(points.predicted_std, color="tab:red", lw=1.2, ls="--",
                 label=f"theory, full spread {points.predicted_std:.3g}")
    ax_r.set_xticks(xr, points.pairs, rotation=20, ha="right", fontsize=8)
    ax_r.set_ylabel("SER")
    ax_r.set_ylim(bottom=0)
    ax_r.legend(**{**LEGEND_STYLE, "ncol": 2})
    ax_r.set_title(f"predicts {' / '.join(PREDICTED_PAIR)}", loc="left", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def plot_theory(prediction: dict[str, Any], rows: list[dict[str, Any]], path: str | Path,
                *, title: str = "") -> Path:
    """Draw :func:`theory_figure` of the command's numbers to ``path``."""
    return save_figure(theory_figure(theory_points(prediction, rows), title=title), path)
