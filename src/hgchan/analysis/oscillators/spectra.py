r"""Power spectra and phase planes of coupled Brusselators (``hgchan analyze spectrum``;
supplement figure ``chaos_plot``).

The reduced channel's samples are not uniform in time (adaptive steps, repeated times at
switches), so a signal is first resampled on a uniform grid (:func:`resample_uniform`:
linear interpolation, which is how the receiver reads a trace too) and then passed to
:func:`scipy.signal.welch` (Hann window, segments overlapping by half, mean removed per
segment). :func:`welch_psd` returns the one-sided PSD against frequency and period;
:meth:`Spectrum.dominant_periods` lists the strongest local maxima, each refined by a
parabola through the log-PSD at the peak and its two neighbours (sub-bin accuracy).

A limit cycle shows a sharp fundamental and its harmonics; a quasi-periodic orbit two
incommensurate families; chaos a broad continuum (supplement, figure ``chaos_plot``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from hgchan.errors import InputError, checked
from hgchan.numeric import MAX_DURATION
from hgchan.numeric import finite_or_none

__all__ = ["Spectrum", "SpectrumRun", "resample_uniform", "spectrum_runs", "welch_psd"]


def resample_uniform(t: Any, y: Any, *, dt: float | None = None,
                     n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``y(t)`` linearly interpolated on a uniform grid over ``[t[0], t[-1]]``.

    At a repeated time (a jump) the value after the jump is used from that time on. Give
    the spacing ``dt`` or the number of samples ``n`` (default: the number of distinct
    input times, at least 1024).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 2:
        raise InputError("t", t.shape, "t and y must be 1-D of the same length >= 2")
    if np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)) or not np.all(np.isfinite(y)):
        raise InputError("t", "...", "t must be finite and non-decreasing, y finite")
    span = t[-1] - t[0]
    if not span > 0:
        raise InputError("t", float(t[0]), "needs a positive time span")
    if dt is not None:
        if not dt > 0:
            raise InputError("dt", dt, "must be positive")
        n = int(math.floor(span / dt * (1 + 1e-12))) + 1
    elif n is None:
        n = max(1024, int(np.count_nonzero(np.diff(t) > 0)) + 1)
    if n < 2:
        raise InputError("n", n, "need at least two samples")
    tu = t[0] + np.arange(n) * (span / (n - 1) if dt is None else dt)
    tu = np.minimum(tu, t[-1])
    # the last sample at or before each time (after a jump), then linear to the next one
    i = np.clip(np.searchsorted(t, tu, side="right") - 1, 0, t.size - 2)
    j = i + 1
    gap = t[j] - t[i]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(gap > 0, (tu - t[i]) / gap, 1.0)
    return tu, y[i] + np.clip(w, 0.0, 1.0) * (y[j] - y[i])


@dataclass(frozen=True)
class Spectrum:
    """A one-sided Welch PSD.

    Attributes:
        frequency: frequencies (1/tau), starting at 0.
        psd: power spectral density at each frequency.
        dt: sample spacing of the resampled signal; ``nperseg`` the segment length.
    """

    frequency: np.ndarray
    psd: np.ndarray
    dt: float
    nperseg: int

    @property
    def period(self) -> np.ndarray:
        """``1/frequency`` (inf at zero frequency)."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.frequency

    @property
    def resolution(self) -> float:
        """Frequency bin width ``1/(nperseg dt)``."""
        return 1.0 / (self.nperseg * self.dt)

    def broadband_fraction(self, peaks: int = 20, width: int = 3) -> float:
        """Share of the power (zero frequency left out) more than ``width`` bins away from
        the ``peaks`` strongest local maxima: ~0 for a periodic or quasi-periodic signal
        (all power in lines), large for a continuous (chaotic or noisy) spectrum."""
        from scipy.signal import find_peaks

        p = self.psd[1:]
        total = float(np.sum(p))
        if not total > 0:
            return math.nan
        idx, _ = find_peaks(np.concatenate([[0.0], p, [0.0]]))
        idx = idx - 1
        idx = idx[np.argsort(p[idx])[::-1]][:peaks]
        mask = np.zeros(p.size, dtype=bool)
        for i in idx:
            mask[max(0, i - width):i + width + 1] = True
        return float(np.sum(p[~mask]) / total)

    def dominant_periods(self, count: int = 3, *, min_relative: float = 1e-3
                         ) -> list[tuple[float, float]]:
        """Up to ``count`` ``(period, relative power)`` of the strongest PSD maxima.

        Local maxima above ``min_relative`` times the largest (the zero-frequency bin left
        out), strongest first; the period is refined by a parabola through the log-PSD.
        """
        from scipy.signal import find_peaks

        p = self.psd
        if p.size < 3 or not np.any(p[1:] > 0):
            return []
        top = float(np.max(p[1:]))
        padded = np.concatenate([[0.0], p[1:], [0.0]])  # peaks at the ends count too
        idx, _ = find_peaks(padded, height=min_relative * top)
        # padded[i] == p[i] for 1 <= i < p.size: the indices point into p
        idx = idx[np.argsort(p[idx])[::-1]][:count]
        out = []
        df = self.frequency[1] - self.frequency[0]
        for i in idx:
            f = self.frequency[i]
            if 1 <= i - 1 and i + 1 < p.size and np.all(p[i - 1:i + 2] > 0):
                la, lb, lc = np.log(p[i - 1:i + 2])
                denom = la - 2 * lb + lc
                if denom < 0:
                    f = f + 0.5 * (la - lc) / denom * df
            out.append((float(1.0 / f) if f > 0 else math.inf, float(p[i] / top)))
        return out


def welch_psd(t: Any, y: Any, *, dt: float | None = None, segments: int = 8,
              nperseg: int | None = None, detrend: str = "constant") -> Spectrum:
    """Welch PSD of a (non-uniformly sampled) signal (module docstring).

    Args:
        t, y: samples.
        dt: resampling step; default the record span over ``max(2**14, samples)``.
        segments: number of non-overlapping segment lengths in the record (the resolution
            is ``segments / span``); ignored when ``nperseg`` is given.
        nperseg: segment length in samples.
        detrend: passed to :func:`scipy.signal.welch`.
    """
    from scipy.signal import welch

    t = np.asarray(t, dtype=float)
    if dt is None:
        n = max(2 ** 14, int(np.count_nonzero(np.diff(t) > 0)) + 1)
        tu, yu = resample_uniform(t, y, n=n)
        dt = float(tu[1] - tu[0])
    else:
        tu, yu = resample_uniform(t, y, dt=dt)
    if nperseg is None:
        if not segments >= 1:
            raise InputError("segments", segments, "must be at least 1")
        nperseg = max(16, tu.size // int(segments))
    nperseg = int(min(nperseg, tu.size))
    f, p = welch(yu, fs=1.0 / dt, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
                 detrend=detrend, scaling="density")
    return Spectrum(frequency=f, psd=p, dt=dt, nperseg=nperseg)


@dataclass
class SpectrumRun:
    """One simulated coupling: trace after the settling time, spectra, dominant periods.

    Attributes:
        system: ``"coupled_system"`` or the scene's name.
        Q: coupling.
        t, X, Y: the settled trace (``X``, ``Y`` of shape ``(n, 2)``), decimated for plots.
        spectra: Welch PSD of Y1 and Y2.
        dominant: dominant ``(period, relative power)`` of Y1 and of Y2.
        broadband: :meth:`Spectrum.broadband_fraction` of Y1 and Y2 (nan when resting).
        oscillating: the late amplitude is not negligible.
    """

    system: str
    Q: float
    t: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    spectra: tuple[Spectrum, Spectrum] | None
    dominant: tuple[list[tuple[float, float]], list[tuple[float, float]]]
    oscillating: bool
    broadband: tuple[float, float] = (math.nan, math.nan)
    stats: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        def peaks(lst):
            return [{"period": finite_or_none(p), "relative_power": w}
                    for p, w in lst]

        return {"system": self.system, "Q": self.Q, "oscillating": self.oscillating,
                "dominant_Y1": peaks(self.dominant[0]), "dominant_Y2": peaks(self.dominant[1]),
                "broadband_Y1": finite_or_none(self.broadband[0]),
                "broadband_Y2": finite_or_none(self.broadband[1]),
                "amplitude_Y1": float(np.ptp(self.Y[:, 0])) if self.Y.size else None,
                "amplitude_Y2": float(np.ptp(self.Y[:, 1])) if self.Y.size else None}


def _decimate(t: np.ndarray, *arrays: np.ndarray, limit: int = 20000):
    step = max(1, t.size // limit)
    return (t[::step],) + tuple(a[::step] for a in arrays)


def spectrum_runs(scene, qs: Sequence[float], *, system: str, duration: float,
                  settle: float, rtol: float = 1e-7, count: int = 3,
                  segments: int = 8) -> list[SpectrumRun]:
    """Simulate ``scene`` at each Q from rest; spectra of the settled Y1, Y2."""
    from hgchan.analysis.oscillators.hysteresis import simulate_state

    duration = checked("duration", duration, low=0, high=MAX_DURATION, low_open=True)
    if not 0 <= settle < duration:
        raise InputError("settle", settle, f"must lie in [0, duration = {duration:g})")
    out = []
    for q in qs:
        trace = simulate_state(scene.replace(Q=float(q)), duration, rtol=rtol)
        late = trace.t >= settle
        t, X, Y = trace.t[late], trace.X[late], trace.Y[late]
        size = 1.0 + float(np.max(np.abs(Y))) if Y.size else 1.0
        osc = bool(Y.size and np.max(np.ptp(Y, axis=0)) > 1e-4 * size)
        spectra, dom, broad = None, ([], []), (math.nan, math.nan)
        if osc and t.size > 8:
            s1 = welch_psd(t, Y[:, 0], segments=segments)
            s2 = welch_psd(t, Y[:, 1], segments=segments)
            spectra = (s1, s2)
            dom = (s1.dominant_periods(count), s2.dominant_periods(count))
            broad = (s1.broadband_fraction(), s2.broadband_fraction())
        td, Xd, Yd = _decimate(t, X, Y)
        out.append(SpectrumRun(system, float(q), td, Xd, Yd, spectra, dom, osc, broad,
                               dict(trace.stats)))
    return out
