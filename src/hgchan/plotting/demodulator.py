r"""Pictures of the demodulator for one :class:`~hgchan.link.Transmission`
(``hgchan send --eye FILE --decisions FILE``; the frequency track is panel (c) of
``--plot``, :mod:`hgchan.plotting.transmission`).

- **Period eye diagram** (:func:`plot_eye`): every period between successive receiver
  events (upward crossings for ``zero-crossing``, whole-cycle passages of the phase for
  ``hilbert`` and ``pll``), :math:`T_i = c_{i+1} - c_i`, plotted at the time its end
  :math:`c_{i+1}` has within the symbol slot it falls in, :math:`c_{i+1} - t_k`, coloured
  by the symbol sent in that slot and overlaid over all slots. The horizontal lines are the
  decision thresholds in period (:func:`decision_thresholds`): an open eye is a band
  between them that every settled period of a symbol stays in.
- **Decision regions** (:func:`plot_decisions`): histograms of the strain estimate
  :math:`\hat E` per sent symbol, with the strain thresholds between the regions.

A sweep's stored cells hold counts (confusion matrix, mean and spread of
:math:`|\hat E - E|`); the same two pictures of a sweep's cell (``hgchan report
--plot-dir``: :func:`plot_sample_eye`, :func:`plot_sample_decisions`) are drawn from the
bounded per-window sample the sweep stores of it
(:class:`hgchan.analysis.sweep.CellSample`: its first messages).

Decision thresholds
-------------------
The formula decoders snap :math:`\hat E = T^{-1}(T)` to the nearest level: the strain
thresholds are the midpoints :math:`(E_d + E_{d+1})/2` of adjacent sorted levels and the
period thresholds the formula there, :math:`T((E_d + E_{d+1})/2)`. The ``calibrated``
decoder decides by the nearest learned period in :math:`\log T`: its period thresholds are
the geometric means :math:`\sqrt{T_d T_{d+1}}` of adjacent learned periods, its strain
thresholds those interpolated as it interpolates :math:`\hat E`. Decoders that decide from
templates or sequences (``template``, ``viterbi``) have no single threshold per window;
the same geometric means of their reference periods are drawn, dashed, as a guide.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.plotting.figure import pyplot, save_figure
from hgchan.receiver.eye import EyePoints, eye_points, transmission_eye_points  # noqa: F401

if TYPE_CHECKING:
    from hgchan.link import Transmission
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["EyePoints", "Thresholds", "decision_thresholds", "decisions_figure",
           "eye_figure", "eye_points", "plot_decisions", "plot_eye", "plot_sample_decisions",
           "plot_sample_eye", "symbol_colors", "thresholds_of", "transmission_eye_points"]


@dataclass(frozen=True)
class Thresholds:
    """Decision thresholds between adjacent levels (sorted by strain).

    Attributes:
        strain: :math:`K - 1` strain thresholds.
        period: the period at each of them.
        exact: whether the decoder decides by them (False: a guide, drawn dashed).
        rule: one line saying where they come from.
    """

    strain: np.ndarray
    period: np.ndarray
    exact: bool
    rule: str


def decision_thresholds(tx: Transmission) -> Thresholds:
    """The thresholds of ``tx``'s decoder (module docstring)."""
    return thresholds_of(tx.scene, tx.protocol, tx.decoder, tx.decoded.reference_periods)


def thresholds_of(scene: Scene, protocol: Protocol, decoder: str,
                  reference_periods: Any = None) -> Thresholds:
    """The thresholds of ``decoder`` on ``scene`` and ``protocol`` (module docstring);
    ``reference_periods`` (per level, the decoder's) serve a decoder without a formula
    (none given: all ``nan``, no lines)."""
    from hgchan.decoder import make_decoder

    levels = np.asarray(protocol.levels, dtype=float)
    order = np.argsort(levels, kind="stable")
    srt = levels[order]
    mids = 0.5 * (srt[1:] + srt[:-1])
    dec = make_decoder(decoder, scene, protocol)
    formula = getattr(dec, "period_of_strain", None)
    if formula is not None:
        period = np.array([_safe(formula, float(m)) for m in mids])
        return Thresholds(mids, period, True,
                          "formula period at the midpoints between adjacent levels")
    if reference_periods is None:
        reference_periods = np.full(levels.size, np.nan)
    ref = _floats(reference_periods)[order]
    period = np.sqrt(ref[1:] * ref[:-1])
    ok = np.isfinite(ref)
    strain = np.full(mids.shape, np.nan)
    if ok.sum() >= 2:
        by_t = np.argsort(ref[ok])
        strain = np.interp(period, ref[ok][by_t], srt[ok][by_t])
    exact = decoder == "calibrated"
    return Thresholds(strain, period, exact,
                      "geometric mean of adjacent " + ("learned" if exact else "reference")
                      + " periods" + ("" if exact else " (a guide: this decoder decides "
                                      "from templates)"))


def _floats(values: Any) -> np.ndarray:
    """Floats from a list of numbers that may hold ``None`` (stored JSON): ``nan`` there."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _safe(f: Any, x: float) -> float:
    from hgchan.errors import InputError

    try:
        return float(f(x))
    except InputError:
        return float("nan")


def symbol_colors(radix: int) -> list[Any]:
    """One colour per symbol (viridis, as the sweep figures)."""
    cmap = pyplot().get_cmap("viridis")
    return [cmap(d / max(radix - 1, 1) * 0.9) for d in range(radix)]


def _threshold_lines(ax: Any, values: np.ndarray, exact: bool, *, vertical: bool) -> None:
    label = "decision threshold" if exact else "threshold (guide)"
    for v in values:
        if np.isfinite(v):
            line = ax.axvline if vertical else ax.axhline
            line(v, color="tab:red", ls="-" if exact else "--", lw=1, label=label)
            label = None


def _legend_and_title(fig: Any, ax: Any, title: str) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=9, x=0.01, ha="left")


def eye_figure(points: EyePoints, thresholds: Thresholds, *, slot: float, radix: int,
               levels: Any = None, title: str = "") -> Any:
    """The eye diagram's figure (not saved): one line of markers per symbol, in order."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9.0, 4.8), constrained_layout=True)
    colors = symbol_colors(radix)
    for d in range(radix):
        sel = points.symbol == d
        name = f"{d}" if levels is None else f"{d} (E = {levels[d]:g})"
        ax.plot(points.phase[sel], points.period[sel], "o", ms=3, alpha=0.6,
                color=colors[d], label=f"sent {name}: {int(sel.sum())} periods")
    _threshold_lines(ax, thresholds.period, thresholds.exact, vertical=False)
    ax.set_xlim(0.0, slot)
    ax.set_xlabel("time within the symbol slot (tau)")
    ax.set_ylabel("period between successive crossings (tau)")
    _legend_and_title(fig, ax, title or "period eye diagram")
    return fig


def decisions_figure(strain: Any, sent: Any, thresholds: Thresholds, *, radix: int,
                     levels: Any, bins: int = 40, title: str = "") -> Any:
    """The decision-region figure (not saved): one histogram of :math:`\\hat E` per sent
    symbol over common bins (erasures, ``nan``, counted in the legend)."""
    plt = pyplot()
    strain = np.asarray(strain, dtype=float)
    sent = np.asarray(sent, dtype=int)
    levels = np.asarray(levels, dtype=float)
    fig, ax = plt.subplots(figsize=(9.0, 4.5), constrained_layout=True)
    finite = strain[np.isfinite(strain)]
    span = np.concatenate([finite, levels])
    pad = 0.05 * (span.max() - span.min() or 1.0)
    edges = np.linspace(span.min() - pad, span.max() + pad, bins + 1)
    colors = symbol_colors(radix)
    for d in range(radix):
        mine = strain[sent == d]
        ok = mine[np.isfinite(mine)]
        erased = mine.size - ok.size
        ax.hist(ok, bins=edges, color=colors[d], alpha=0.55,
                label=f"sent {d} (E = {levels[d]:g}): {ok.size}"
                      + (f", {erased} erased" if erased else ""))
        ax.axvline(levels[d], color=colors[d], ls=":", lw=1)
    _threshold_lines(ax, thresholds.strain, thresholds.exact, vertical=True)
    ax.set_xlabel("strain estimate Ê (dotted: the levels)")
    ax.set_ylabel("windows")
    _legend_and_title(fig, ax, title or "decision regions")
    return fig


def _title(tx: Transmission, what: str) -> str:
    return (f"{what}: {tx.receiver} receiver, {tx.decoder} decoder, scene {tx.scene.name}, "
            f"dtau = {tx.protocol.dtau:g}\n{tx.symbol_errors} of {len(tx.sent_symbols)} "
            "symbol errors")


def plot_eye(tx: Transmission, path: str | Path) -> Path:
    """The period eye diagram of ``tx`` (module docstring) as a PNG."""
    points = transmission_eye_points(tx)
    th = decision_thresholds(tx)
    fig = eye_figure(points, th, slot=tx.protocol.dtau + tx.protocol.guard,
                     radix=tx.protocol.radix, levels=tx.protocol.levels,
                     title=_title(tx, "period eye") + f"\nlines: {th.rule}")
    return save_figure(fig, path)


def plot_decisions(tx: Transmission, path: str | Path) -> Path:
    """The decision-region histograms of ``tx`` (module docstring) as a PNG."""
    th = decision_thresholds(tx)
    fig = decisions_figure(tx.decoded.strain, tx.sent_symbols, th, radix=tx.protocol.radix,
                           levels=tx.protocol.levels,
                           title=_title(tx, "decision regions") + f"\nlines: {th.rule}")
    return save_figure(fig, path)


def _sample_title(what: str, sample: dict[str, Any], decoder: str, receiver: str,
                  heading: str) -> str:
    sent = np.asarray(sample["sent"], dtype=int)
    errors = int(np.sum(np.asarray(sample["decided"], dtype=int) != sent))
    return (f"{what}: {receiver} receiver, {decoder} decoder, {heading}\n"
            f"sample: the first {sample['messages']} messages of the cell, "
            f"{sent.size} windows, {errors} symbol errors")


def plot_sample_eye(sample: dict[str, Any], scene: Scene, protocol: Protocol, decoder: str,
                    path: str | Path, *, receiver: str = "zero-crossing",
                    heading: str = "") -> Path:
    """The period eye diagram of a sweep cell's stored sample
    (:class:`hgchan.analysis.sweep.CellSample`) as a PNG."""
    th = thresholds_of(scene, protocol, decoder, sample.get("reference_periods"))
    points = EyePoints(_floats(sample["eye_phase"]), _floats(sample["eye_period"]),
                       np.asarray(sample["eye_symbol"], dtype=int))
    fig = eye_figure(points, th, slot=protocol.dtau + protocol.guard, radix=protocol.radix,
                     levels=protocol.levels,
                     title=_sample_title("period eye", sample, decoder, receiver, heading)
                     + f"\nlines: {th.rule}")
    return save_figure(fig, path)


def plot_sample_decisions(sample: dict[str, Any], scene: Scene, protocol: Protocol,
                          decoder: str, path: str | Path, *, receiver: str = "zero-crossing",
                          heading: str = "") -> Path:
    """The decision-region histograms of a sweep cell's stored sample as a PNG."""
    th = thresholds_of(scene, protocol, decoder, sample.get("reference_periods"))
    fig = decisions_figure(_floats(sample["strain"]), sample["sent"], th, radix=protocol.radix,
                           levels=protocol.levels,
                           title=_sample_title("decision regions", sample, decoder, receiver,
                                               heading) + f"\nlines: {th.rule}")
    return save_figure(fig, path)
