"""Transmitter: symbols -> a piecewise-constant strain schedule E(tau).

Symbol :math:`d_k` holds the sender gel at strain :math:`E_{d_k}` for one slot of length
:math:`\\Delta\\tau + \\tau_g` (``dtau`` plus the guard time). The receiver measures in the
last ``dtau`` of each slot; the guard lets the shared oscillation settle after a switch.

A calibration preamble (symbols known to the receiver) may precede the message; its slots
are marked ``"preamble"`` so the decoder can learn from them and leave them out of the text.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from hgchan.errors import InputError


@dataclass(frozen=True)
class StrainSchedule:
    """Piecewise-constant strain on the sender gel.

    Attributes:
        switch_times: slot boundaries, length ``n + 1``, starting at 0 and increasing.
        levels: strain held in each slot, length ``n``, each in [0, 1).
        symbols: the symbol each slot carries, length ``n``.
        preamble: how many leading slots are calibration preamble, not message.
        guard: time at the start of each slot that the receiver ignores.
    """

    switch_times: np.ndarray
    levels: np.ndarray
    symbols: np.ndarray
    preamble: int = 0
    guard: float = 0.0

    def __post_init__(self) -> None:
        n = len(self.levels)
        if len(self.switch_times) != n + 1 or len(self.symbols) != n:
            msg = "switch_times must have one entry more than levels and symbols"
            raise InputError("schedule", (len(self.switch_times), n, len(self.symbols)), msg)
        if n and np.any(np.diff(self.switch_times) <= 0):
            raise InputError("schedule.switch_times", self.switch_times.tolist(),
                             "must be strictly increasing")
        if np.any((self.levels < 0) | (self.levels >= 1)):
            raise InputError("schedule.levels", self.levels.tolist(), "must lie in [0, 1)")

    @property
    def n_slots(self) -> int:
        return len(self.levels)

    @property
    def duration(self) -> float:
        return float(self.switch_times[-1])

    def strain_at(self, t: float | np.ndarray) -> np.ndarray:
        """E(t); right-continuous at the switch times, last level held after the end."""
        idx = np.searchsorted(self.switch_times, t, side="right") - 1
        idx = np.clip(idx, 0, self.n_slots - 1)
        return self.levels[idx]

    def windows(self) -> np.ndarray:
        """Measurement windows ``(start, end)`` per slot: the slot less its guard time."""
        starts = self.switch_times[:-1] + self.guard
        return np.column_stack([starts, self.switch_times[1:]])

    @property
    def message_symbols(self) -> np.ndarray:
        return self.symbols[self.preamble:]

    @classmethod
    def constant(cls, strain: float, duration: float) -> StrainSchedule:
        """One slot at a fixed strain: the schedule of ``hgchan simulate``."""
        if not duration > 0:
            raise InputError("duration", duration, "must be positive")
        return cls(np.array([0.0, float(duration)]), np.array([float(strain)]),
                   np.array([0]))


def transmit(
    symbols: Sequence[int] | np.ndarray,
    levels: Sequence[float],
    dtau: float,
    *,
    guard: float = 0.0,
    preamble: Sequence[int] = (),
) -> StrainSchedule:
    """Map symbols to the strain schedule that sends them.

    Args:
        symbols: message symbols, integers in ``[0, len(levels))``.
        levels: strain level :math:`E_d` of each symbol value.
        dtau: measured duration of one symbol.
        guard: extra settling time at the start of each slot.
        preamble: known symbols sent before the message (for calibration).
    """
    levels = np.asarray(levels, dtype=float)
    pre = np.asarray(preamble, dtype=int).reshape(-1)
    msg = np.asarray(symbols, dtype=int).reshape(-1)
    allsym = np.concatenate([pre, msg])
    if allsym.size == 0:
        raise InputError("symbols", [], "nothing to send")
    bad = np.flatnonzero((allsym < 0) | (allsym >= len(levels)))
    if bad.size:
        k = int(bad[0])
        raise InputError(f"symbols[{k}]", int(allsym[k]),
                         f"must lie in [0, {len(levels)}) for {len(levels)} strain levels")
    if not dtau > 0:
        raise InputError("dtau", dtau, "must be positive")
    if not guard >= 0:
        raise InputError("guard", guard, "must be non-negative")
    slot = dtau + guard
    times = slot * np.arange(allsym.size + 1, dtype=float)
    return StrainSchedule(times, levels[allsym], allsym, preamble=int(pre.size),
                          guard=float(guard))
