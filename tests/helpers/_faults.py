"""Fault injections shared by the fault tests (on pytest's path)."""

#: source of a module ``faulty_cells``: a ``run_cell`` that fails on Q = 20 with a real
#: NumericalError (a spawned worker imports this module by name, as it imports hgchan's own
#: run_cell). Installing it where the executors look it up
#: (``hgchan.analysis.sweep.executors.run_cell``) is left to the test.
FAULTY_CELLS = '''\
"""run_cell that fails on Q = 20 with a real NumericalError."""
from hgchan.analysis import sweep
from hgchan.errors import NumericalError

real = sweep.run_cell


def run_cell(task):
    if task.params["Q"] == 20.0:
        raise NumericalError("paper-send-signal", 42.0, "Y1", "injected failure")
    return real(task)
'''
