"""Exact test signals shared by the receiver and plotting tests (on pytest's path)."""

from __future__ import annotations

import numpy as np


def square_width(period, duty, t_end, lo=2 / 3, hi=1.0, phase=3.1):
    """Jump pairs: up at phase + k*period, down duty*period later (the reduced model's
    record of an instantly swelling gel)."""
    t, w = [0.0], [lo]
    k = 0
    while phase + (k + 1) * period < t_end:
        up = phase + k * period
        down = up + duty * period
        t += [up, up, down, down]
        w += [lo, hi, hi, lo]
        k += 1
    t.append(t_end)
    w.append(lo)
    return np.array(t), np.array(w)
