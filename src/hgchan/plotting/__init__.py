"""Figures of hgchan: one module per figure family, one shared save.

- :mod:`~hgchan.plotting.figure`: the Agg backend, :func:`check_path`, :func:`save_figure`;
- :mod:`~hgchan.plotting.transmission`: the paper's send-signal figure, with the receiver
  gel's instantaneous frequency (``hgchan send --plot``);
- :mod:`~hgchan.plotting.demodulator`: the period eye diagram and the decision regions
  (``hgchan send --eye``, ``--decisions``);
- :mod:`~hgchan.plotting.steady`: steady oscillation at one strain (``hgchan simulate``);
- :mod:`~hgchan.plotting.compare`: full against reduced model (``hgchan compare``);
- :mod:`~hgchan.plotting.oscillators`: stability, locking, spectra (``hgchan analyze``);
- :mod:`~hgchan.plotting.accuracy`: the fidelity ladder and the error budget
  (``hgchan accuracy``, ``error-budget``);
- :mod:`~hgchan.plotting.sweep`: a sweep's bandwidth report (``hgchan report``).

Every figure saves a PNG (dpi 120 unless its module says otherwise) and raises
:class:`~hgchan.errors.InputError` naming ``plot`` if the file cannot be written.
matplotlib is imported only when a figure is drawn (never by importing this package).
"""

from __future__ import annotations

from hgchan.plotting.accuracy import plot_budget, plot_ladder
from hgchan.plotting.compare import plot_comparison
from hgchan.plotting.demodulator import plot_decisions, plot_eye
from hgchan.plotting.figure import DPI, GEL_COLORS, LEGEND_STYLE, check_path, pyplot, save_figure
from hgchan.plotting.oscillators import plot_locking, plot_spectrum, plot_stability
from hgchan.plotting.steady import plot_steady
from hgchan.plotting.sweep import write_plots
from hgchan.plotting.transmission import plot_transmission

__all__ = ["DPI", "GEL_COLORS", "LEGEND_STYLE", "check_path", "plot_budget", "plot_comparison",
           "plot_decisions", "plot_eye", "plot_ladder", "plot_locking", "plot_spectrum", "plot_stability", "plot_steady",
           "plot_transmission", "pyplot", "save_figure", "write_plots"]
