r"""The ``formula`` decoder: invert the strong-coupling period :math:`T(E)`.

:mod:`hgchan.physics.periods` gives the period of the coupled pair at sender strain
:math:`E` in the strong-coupling limit. The decoder inverts it for each measured period,

.. math::

    \hat E_k = T^{-1}(T_k),

and snaps :math:`\hat E_k` to the nearest protocol level; the confidence is the geometric
margin of :math:`\hat E_k` (:func:`~hgchan.decoder.base.nearest_margin`), and 0 where the
measured period lies outside the levels' formula periods by more than the widest gap
between two adjacent ones in :math:`\log T` (:meth:`FormulaDecoder.beyond`): there
:math:`T^{-1}` is clipped to the end of its table, and the margin of a clipped
:math:`\hat E` says nothing (``Phi_inf = 10``: periods 64 % above the formula's longest,
every window "ok" at confidence 1 and wrong, found by review). The rate
weighting of the formula is a class attribute: ``"paper"`` here (the paper's
:math:`(\Phi_1+\Phi_2)/2` rate); the
``formula-volume`` and ``formula-storage`` decoders are the same class with another
weighting. The formula runs 4-8 % below the simulated periods at Q = 40 (docs: the
calibrated decoder removes that bias).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from hgchan.decoder.base import DecodedSymbols, Decoder, nearest_margin
from hgchan.errors import InputError
from hgchan.physics.periods import invert_period, strong_coupling_period, tabulate_period

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.receiver import WindowPeriods
    from hgchan.scenes import Scene

WEIGHTINGS = ("paper", "volume", "storage")


class FormulaDecoder(Decoder):
    """Invert the strong-coupling formula (module docstring).

    Args:
        scene, protocol: see :class:`~hgchan.decoder.base.Decoder`.
        weighting: ``"paper"``, ``"volume"`` or ``"storage"``; default: the class's.
    """

    name = "formula"
    weighting: ClassVar[str] = "paper"

    def __init__(self, scene: Scene, protocol: Protocol, weighting: str | None = None):
        super().__init__(scene, protocol)
        weighting = type(self).weighting if weighting is None else weighting
        if weighting not in WEIGHTINGS:
            raise InputError("weighting", weighting, "must be 'paper', 'volume' or 'storage'")
        self.weighting = weighting  # type: ignore[misc]
        self._table: np.ndarray | None = None

    def period_of_strain(self, E: float) -> float:
        """Strong-coupling period at sender strain ``E`` with this decoder's weighting."""
        s = self.scene
        return strong_coupling_period(
            E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf, m=s.m,
            weighting=self.weighting, kappa1=s.kappa1, kappa2=s.kappa2, rate_law=s.rate_law,
            ell=s.ell)

    def decode(self, periods: WindowPeriods, n_preamble: int = 0) -> DecodedSymbols:
        measured = np.asarray(periods.periods, dtype=float)[n_preamble:]
        if self._table is None:
            self._table = tabulate_period(self.period_of_strain)
        strain = np.array([invert_period(T, self.period_of_strain, table=self._table)
                           for T in measured])
        ref = np.array([self.period_of_strain(float(e)) for e in self.levels])
        confidence = np.where(self.beyond(measured, ref), 0.0,
                              nearest_margin(strain, self.levels))
        return DecodedSymbols(self.snap(strain), strain, measured, ref, confidence)

    @staticmethod
    def beyond(measured: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """Where a measured period lies outside the reference periods ``ref`` by more than
        the widest gap between two adjacent ones in log T (module docstring); False for
        a missing period and for a single level.

        >>> FormulaDecoder.beyond(np.array([30.0, 60.0, 80.0, 20.0, np.nan]),
        ...                       np.array([32.5, 42.0, 56.6]))
        array([False, False,  True,  True, False])
        """
        logs = np.sort(np.log(ref[np.isfinite(ref)]))
        if logs.size < 2:
            return np.zeros(measured.shape, dtype=bool)
        gap = float(np.max(np.diff(logs)))
        with np.errstate(invalid="ignore", divide="ignore"):
            log_t = np.log(measured)
        return np.isfinite(log_t) & ((log_t > logs[-1] + gap) | (log_t < logs[0] - gap))
