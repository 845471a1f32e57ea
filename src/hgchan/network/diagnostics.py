r"""Network diagnostics from a trace: periods, locking, phases, clusters, order parameter.

Every quantity comes from the located threshold crossings (the deswelling events), not from
samples of the trace:

- **period of gel i** over time: the differences of its successive deswelling times;
- **locking**: gel i is 1:1 locked to a reference gel when, over the last part of the run,
  both switch the same number of times and their mean periods agree within ``tol``; the
  ratio :math:`\bar T_i/\bar T_{ref}` is reported either way (a ratio near 2 is 2:1);
- **event phase** :math:`\theta_i(t) = 2\pi\,(k + (t - t_k)/(t_{k+1} - t_k))` between
  deswellings :math:`t_k \le t < t_{k+1}`; phase differences to the reference gel wrapped to
  :math:`(-\pi, \pi]`;
- **order parameter** (Kuramoto) :math:`R(t) = |\frac1N\sum_i e^{i\theta_i(t)}|`, 1 for
  gels in phase, near 0 for incoherent ones; its mean over the window;
- **clusters**: gels whose mean phase difference lies within 0.3 rad of each other's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from hgchan.channel import ChannelTrace
    from hgchan.network.scene import NetworkScene


def deswell_times(trace: ChannelTrace, gel: int) -> np.ndarray:
    """Times gel ``gel`` deswelled (its Y crossed Y* upwards), located as events."""
    return trace.events.select("deswell", gel)


def period_track(trace: ChannelTrace, gel: int) -> tuple[np.ndarray, np.ndarray]:
    """``(t, T)``: each period of the gel, at the time it ended."""
    t = deswell_times(trace, gel)
    return t[1:], np.diff(t)


def event_phase(trace: ChannelTrace, gel: int, times: np.ndarray) -> np.ndarray:
    """The event phase of one gel at ``times`` (nan outside its first and last event)."""
    t = deswell_times(trace, gel)
    out = np.full(np.shape(times), np.nan)
    if t.size < 2:
        return out
    k = np.searchsorted(t, times, side="right") - 1
    ok = (k >= 0) & (k < t.size - 1)
    kk = k[ok]
    out[ok] = 2 * np.pi * (kk + (times[ok] - t[kk]) / (t[kk + 1] - t[kk]))
    return out


def window(trace: ChannelTrace, fraction: float = 0.5) -> tuple[float, float]:
    """The last ``fraction`` of the run: where locking and phases are judged."""
    t_end = float(trace.t[-1])
    return t_end * (1.0 - fraction), t_end


def locking_table(net: NetworkScene, trace: ChannelTrace, *, reference: int | None = None,
                  fraction: float = 0.5, tol: float = 0.01) -> list[dict[str, Any]]:
    """One row per gel: cycles and mean period in the window, the ratio to the reference
    gel's (default: the first sender), locked or not (mean periods within ``tol``, cycle
    counts within one, and the phase difference bounded: ``phase_drift``, its range over
    the window, below pi), mean phase lag to the reference, and the cluster index."""
    ref = net.senders[0] if reference is None else reference
    lo, hi = window(trace, fraction)
    grid = np.linspace(lo, hi, 400)
    ref_phase = event_phase(trace, ref, grid)
    rows = []
    lags = []
    ref_t = deswell_times(trace, ref)
    ref_n = int(np.sum((ref_t >= lo) & (ref_t <= hi)))
    ref_T = _mean_period(ref_t, lo, hi)
    for i in range(net.n):
        t = deswell_times(trace, i)
        n_i = int(np.sum((t >= lo) & (t <= hi)))
        T = _mean_period(t, lo, hi)
        ratio = T / ref_T if np.isfinite(T) and np.isfinite(ref_T) and ref_T > 0 else np.nan
        raw = event_phase(trace, i, grid) - ref_phase
        raw = raw[np.isfinite(raw)]
        # 1:1 locking: the phase difference stays bounded (no slip of a cycle). The ratio
        # of mean periods alone is not enough: a gel that keeps its own period while the
        # sender's swings above and below it has nearly the same mean (a passive row)
        drift = float(raw.max() - raw.min()) if raw.size else np.nan
        locked = bool(np.isfinite(ratio) and abs(ratio - 1.0) <= tol and abs(n_i - ref_n) <= 1
                      and np.isfinite(drift) and drift < np.pi)
        d = np.angle(np.exp(1j * raw))
        lag = float(np.angle(np.mean(np.exp(1j * d)))) if d.size and locked else np.nan
        lags.append(lag)
        rows.append({"gel": net.names[i], "role": net.gels[i].role, "cycles": n_i,
                     "period": _num(T), "ratio": _num(ratio), "locked": locked,
                     "phase_lag": _num(lag), "phase_drift": _num(drift)})
    for row, c in zip(rows, clusters(lags)):
        row["cluster"] = c
    return rows


def clusters(lags: list[float], width: float = 0.3) -> list[int]:
    """Cluster index per gel from its mean phase lag (nan: a cluster of its own, -1)."""
    out = [-1] * len(lags)
    centres: list[float] = []
    for i, lag in enumerate(lags):
        if not np.isfinite(lag):
            continue
        for c, centre in enumerate(centres):
            if abs(np.angle(np.exp(1j * (lag - centre)))) <= width:
                out[i] = c
                break
        else:
            centres.append(lag)
            out[i] = len(centres) - 1
    return out


def order_parameter(net: NetworkScene, trace: ChannelTrace, *, fraction: float = 0.5,
                    n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """``(t, R(t))`` over the window, from the event phases of every gel that oscillates."""
    lo, hi = window(trace, fraction)
    grid = np.linspace(lo, hi, n)
    phases = np.array([event_phase(trace, i, grid) for i in range(net.n)])
    oscillating = np.any(np.isfinite(phases), axis=1)  # gels that switch in the window
    R = np.full(n, np.nan)
    if not oscillating.any():
        return grid, R
    ph = phases[oscillating]
    cols = np.all(np.isfinite(ph), axis=0)  # times where every one of them has a phase
    R[cols] = np.abs(np.mean(np.exp(1j * ph[:, cols]), axis=0))
    return grid, R


def _mean_period(t: np.ndarray, lo: float, hi: float) -> float:
    inside = t[(t >= lo) & (t <= hi)]
    if inside.size < 2:
        return float("nan")
    return float((inside[-1] - inside[0]) / (inside.size - 1))


def _num(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None
