r"""Decoder: one measured period per window -> estimated strain :math:`\hat E` -> symbol.

Two decoders, one verb (``decode``):

- :class:`FormulaDecoder` inverts the strong-coupling period :math:`T(E)` of
  :mod:`hgchan.physics.periods` (``weighting="paper"``: the paper's :math:`(\Phi_1+\Phi_2)/2`
  rate; ``"volume"``: the volume-weighted rate; ``"storage"``: the container-wide rate of a
  gap that stores species, for the full model and the reduced model with lumped storage)
  and snaps :math:`\hat E` to the nearest protocol level.
- :class:`CalibratedDecoder` learns each level's period from the preamble windows (known
  symbols) and picks the level whose learned period is nearest in :math:`\log T`;
  :math:`\hat E` is interpolated between the learned points. It removes the formula's bias
  (4-8 % at Q = 40, DESIGN.md §5.5).

A window without a period (status ``"no-oscillation"``) decodes to symbol ``-1`` (an
erasure) rather than raising.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from hgchan.errors import InputError
from hgchan.physics.periods import invert_period, strong_coupling_period, tabulate_period

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.receiver import WindowPeriods
    from hgchan.scenes import Scene

ERASURE = -1


@dataclass(frozen=True)
class DecodedSymbols:
    """What the decoder recovered, per message window (preamble excluded).

    Attributes:
        symbols: decoded symbol per window, ``-1`` where no period was measured.
        strain: the strain estimate :math:`\\hat E` per window (nan if none).
        periods: the measured period the decision used.
        reference_periods: the period each level is expected to give (formula or learned).
    """

    symbols: np.ndarray
    strain: np.ndarray
    periods: np.ndarray
    reference_periods: np.ndarray


class Decoder:
    """Base class: ``decode(window_periods, n_preamble)`` -> :class:`DecodedSymbols`."""

    name = ""

    def __init__(self, scene: Scene, protocol: Protocol):
        self.scene = scene
        self.protocol = protocol
        self.levels = np.asarray(protocol.levels, dtype=float)

    def decode(self, periods: WindowPeriods, n_preamble: int = 0) -> DecodedSymbols:
        raise NotImplementedError

    def _snap(self, strain: np.ndarray) -> np.ndarray:
        out = np.full(strain.shape, ERASURE, dtype=int)
        ok = np.isfinite(strain)
        out[ok] = np.argmin(np.abs(strain[ok, None] - self.levels[None, :]), axis=1)
        return out


class FormulaDecoder(Decoder):
    """Invert the strong-coupling formula (module docstring)."""

    name = "formula"

    def __init__(self, scene: Scene, protocol: Protocol,
                 weighting: Literal["paper", "volume", "storage"] = "paper"):
        super().__init__(scene, protocol)
        if weighting not in ("paper", "volume", "storage"):
            raise InputError("weighting", weighting, "must be 'paper', 'volume' or 'storage'")
        self.weighting = weighting

    def period_of_strain(self, E: float) -> float:
        s = self.scene
        return strong_coupling_period(
            E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf, m=s.m,
            weighting=self.weighting, kappa1=s.kappa1, kappa2=s.kappa2, rate_law=s.rate_law,
            ell=s.ell)

    def decode(self, periods: WindowPeriods, n_preamble: int = 0) -> DecodedSymbols:
        measured = np.asarray(periods.periods, dtype=float)[n_preamble:]
        if getattr(self, "_table", None) is None:
            self._table = tabulate_period(self.period_of_strain)
        strain = np.array([invert_period(T, self.period_of_strain, table=self._table)
                           for T in measured])
        ref = np.array([self.period_of_strain(float(e)) for e in self.levels])
        return DecodedSymbols(self._snap(strain), strain, measured, ref)


class CalibratedDecoder(Decoder):
    """Learn each level's period from the preamble, then decide by nearest log-period."""

    name = "calibrated"

    def decode(self, periods: WindowPeriods, n_preamble: int = 0) -> DecodedSymbols:
        measured = np.asarray(periods.periods, dtype=float)
        pre = np.asarray(self.protocol.preamble_symbols, dtype=int)
        if n_preamble != len(pre) or n_preamble == 0:
            raise InputError("decoder", "calibrated",
                             f"needs the protocol's preamble of {len(pre)} symbols in front "
                             f"of the message (got {n_preamble} preamble windows)")
        learned = np.full(len(self.levels), np.nan)
        for level in range(len(self.levels)):
            values = measured[:n_preamble][pre == level]
            values = values[np.isfinite(values)]
            if values.size:
                learned[level] = float(np.median(values))
        known = np.flatnonzero(np.isfinite(learned))
        message = measured[n_preamble:]
        if known.size < 2:
            # nothing to calibrate on (no oscillation in the preamble): all erasures
            blank = np.full(message.shape, np.nan)
            return DecodedSymbols(np.full(message.shape, ERASURE, dtype=int), blank,
                                  message, learned)
        symbols = np.full(message.shape, ERASURE, dtype=int)
        ok = np.isfinite(message)
        dist = np.abs(np.log(message[ok, None]) - np.log(learned[None, known]))
        symbols[ok] = known[np.argmin(dist, axis=1)]
        # strain estimate: interpolate E against the learned periods (monotone in E)
        order = np.argsort(learned[known])
        strain = np.full(message.shape, np.nan)
        strain[ok] = np.interp(message[ok], learned[known][order], self.levels[known][order])
        return DecodedSymbols(symbols, strain, message, learned)


DECODERS = {"formula": FormulaDecoder, "formula-volume": FormulaDecoder,
            "formula-storage": FormulaDecoder, "calibrated": CalibratedDecoder}


def make_decoder(name: str, scene: Scene, protocol: Protocol) -> Decoder:
    """Decoder by name: ``formula`` (paper weighting), ``formula-volume``, ``calibrated``."""
    if name == "formula":
        return FormulaDecoder(scene, protocol, "paper")
    if name == "formula-volume":
        return FormulaDecoder(scene, protocol, "volume")
    if name == "formula-storage":
        return FormulaDecoder(scene, protocol, "storage")
    if name == "calibrated":
        return CalibratedDecoder(scene, protocol)
    raise InputError("decoder", name, f"unknown decoder; known: {', '.join(DECODERS)}")
