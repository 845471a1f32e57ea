"""The paper's strong-coupling period written out by hand, independent of hgchan's code.

Used by tests whose expected values must not come from the code under test
(hgchan.physics.periods, the formula decoder, the thresholds built on them).
"""

from __future__ import annotations


def paper_period(E, *, A, B, Y_star, Phi_inf):
    """The paper's strong-coupling period (its eq. coupled_period), written out here:

        T = (1+B)^2 / (2 A^2 (Phi_inf + Phi2+))
            + (2 Y*/A) ((Phi_inf - 1) + (Phi2+ - Phi2-)) / ((1 + Phi2-)(Phi_inf + Phi2+)),

    with the stiff sender gel (m = inf) the paper restricts to: Phi2+ = Phi2- = (1+E)^3.

    By hand at the paper's send-signal parameters (A = 1, B = 15, Y* = 5, Phi_inf = 1.5),
    s = (1+E)^3: T = 128/(1.5 + s) + 5/((1 + s)(1.5 + s)); E = 0.1: s = 1.331,
    45.21371 + 0.75768 = 45.97139; E = 0.3: s = 2.197, 34.62267 + 0.42304 = 35.04570.
    """
    p2 = (1.0 + E) ** 3
    return ((1 + B) ** 2 / (2 * A ** 2 * (Phi_inf + p2))
            + (2 * Y_star / A) * ((Phi_inf - 1) + (p2 - p2)) / ((1 + p2) * (Phi_inf + p2)))


#: :func:`paper_period` at E = 0.1 and 0.3 by hand (its docstring), send-signal parameters
BY_HAND = {0.1: 45.97139, 0.3: 35.04570}
