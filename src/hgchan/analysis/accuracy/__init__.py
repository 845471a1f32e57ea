"""What accuracy costs in time, where the error comes from, and the hard cases
(``hgchan accuracy``, ``error-budget``, ``check-stability``).

One module per concept:

- :mod:`~hgchan.analysis.accuracy.models`: the reduced and full counterparts of a scene,
  the default solver options, a simulated steady period;
- :mod:`~hgchan.analysis.accuracy.rungs`: the rungs of the fidelity ladder;
- :mod:`~hgchan.analysis.accuracy.metrics`: errors between rungs, the Pareto front;
- :mod:`~hgchan.analysis.accuracy.cost`: peak memory and the machine a run measured on;
- :mod:`~hgchan.analysis.accuracy.ladder`: the fidelity ladder (``hgchan accuracy``);
- :mod:`~hgchan.analysis.accuracy.budget`: the error budget (``hgchan error-budget``);
- :mod:`~hgchan.analysis.accuracy.hard_cases`: the hard-case suite of the channel models
  (``hgchan check-stability``, ``tests/hard/``).

The figures are in :mod:`hgchan.plotting.accuracy`. The public names are re-exported here
(``from hgchan.analysis.accuracy import accuracy_ladder``).
"""

from __future__ import annotations

from hgchan.analysis.accuracy.budget import Budget, BudgetRow, error_budget, formula_weighting
from hgchan.analysis.accuracy.cost import machine_info, measure_peak
from hgchan.analysis.accuracy.ladder import (TARGET_ERROR, TARGET_SPEEDUP, Ladder, RungResult,
                                             accuracy_ladder, run_rung)
from hgchan.analysis.accuracy.metrics import (crossing_error, pareto_front, steady_error,
                                              window_error)
from hgchan.analysis.accuracy.models import (ATOL_FACTOR, DEFAULT_RTOL, FULL_EFFECTS,
                                             REDUCED_EFFECTS, effects_text, estimated_period,
                                             finite_list, full_counterpart, options_label,
                                             reduced_counterpart, simulated_period,
                                             solver_options)
from hgchan.analysis.accuracy.rungs import (FULL_RUNGS, FULL_RUNGS_QUICK, REDUCED_RTOLS,
                                            REDUCED_RTOLS_QUICK, RungSpec, availability,
                                            effect_changes, ladder_specs, neighbours)

#: the old name of :func:`simulated_period` (``hgchan.analysis.accuracy.steady_period``)
steady_period = simulated_period

__all__ = [
    "ATOL_FACTOR", "DEFAULT_RTOL", "FULL_EFFECTS", "FULL_RUNGS", "FULL_RUNGS_QUICK",
    "REDUCED_EFFECTS", "REDUCED_RTOLS", "REDUCED_RTOLS_QUICK", "TARGET_ERROR", "TARGET_SPEEDUP",
    "Budget", "BudgetRow", "Ladder", "RungResult", "RungSpec",
    "accuracy_ladder", "availability", "crossing_error", "effect_changes", "effects_text",
    "error_budget", "estimated_period", "finite_list", "formula_weighting",
    "full_counterpart", "ladder_specs", "machine_info", "measure_peak", "neighbours",
    "options_label", "pareto_front", "reduced_counterpart",
    "run_rung", "simulated_period", "solver_options", "steady_error", "steady_period",
    "window_error",
]
