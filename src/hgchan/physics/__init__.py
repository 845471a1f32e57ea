"""Physics shared by the channel models and the decoder.

- :mod:`~hgchan.physics.kinetics`: Brusselator rate laws, Jacobian, fixed point.
- :mod:`~hgchan.physics.compression`: interface polymer fraction of the compressed gel.
- :mod:`~hgchan.physics.periods`: period formulas (single oscillator, strong coupling).
- :mod:`~hgchan.physics.locking`: the supplement's asymptotics of two coupled Brusselators
  (fast period T2, locking ratio n), each with its validity conditions.
"""

from hgchan.physics.compression import compressed_polymer_fraction
from hgchan.physics.kinetics import brusselator_jacobian, brusselator_rates, fixed_point
from hgchan.physics.locking import (
    Condition,
    LockingPrediction,
    fast_period,
    locking_ratio,
    locking_threshold,
)
from hgchan.physics.periods import (
    invert_period,
    single_oscillator_period,
    strong_coupling_period,
    strong_coupling_rates,
)

__all__ = [
    "Condition",
    "LockingPrediction",
    "brusselator_jacobian",
    "brusselator_rates",
    "compressed_polymer_fraction",
    "fast_period",
    "fixed_point",
    "invert_period",
    "locking_ratio",
    "locking_threshold",
    "single_oscillator_period",
    "strong_coupling_period",
    "strong_coupling_rates",
]
