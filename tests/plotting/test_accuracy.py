"""The accuracy ladder's figure (hgchan.plotting.accuracy.plot_ladder) draws the ladder it
is given: one series per physics (error against the reference over wall time), the
reference at its own convergence estimate, the Pareto front through its rungs, an error
of 0 at the log axis' floor. A ladder is built here by hand; the figure is caught before
the save. (plot_budget is drawn in tests/analysis/accuracy/test_budget.py.)"""

from types import SimpleNamespace

import pytest

from hgchan.plotting import accuracy


def rung(physics, kind, wall, err, *, reference=False, pareto=False, available=True):
    return SimpleNamespace(spec=SimpleNamespace(physics=physics, kind=kind, label=f"{wall}"),
                           wall=wall, vs_ref=err, reference=reference, pareto=pareto,
                           available=available)


@pytest.fixture
def ladder():
    rungs = [rung("reduced", "tolerance", 0.1, 1e-2, pareto=True),
             rung("reduced", "tolerance", 0.2, 1e-4, pareto=True),
             rung("reduced", "tolerance", 0.8, 0.0),                    # exact: the floor
             rung("reduced", "tolerance", 1.6, float("nan"), reference=True),
             rung("+ gap=exact", "effect", 0.3, 2e-2),
             rung("+ advection", "effect", 0.0, float("nan"), available=False)]
    return SimpleNamespace(rungs=rungs, reference=3, convergence={"error": 3e-7},
                           text="PRR", scene=SimpleNamespace(name="demo"))


def test_the_figure_draws_the_ladders_numbers(tmp_path, catch_figures, ladder):
    caught = catch_figures(accuracy)
    accuracy.plot_ladder(ladder, tmp_path / "l.png")
    (fig,) = caught
    (ax,) = fig.axes
    lines = {line.get_label(): line for line in ax.lines}
    reduced = lines["reduced"]
    assert list(reduced.get_xdata()) == [0.1, 0.2, 0.8]           # the reference left out
    assert list(reduced.get_ydata()) == [1e-2, 1e-4, 1e-16]        # 0 drawn at the floor
    assert reduced.get_linestyle() == "-"                          # a tolerance ladder
    effect = lines["+ gap=exact"]
    assert list(effect.get_ydata()) == [2e-2] and effect.get_linestyle() == "None"
    assert "+ advection" not in lines                              # not available
    ref = lines["reference (error = its convergence)"]
    assert list(ref.get_xdata()) == [1.6] and list(ref.get_ydata()) == [3e-7]
    front = lines["Pareto front"]
    assert list(front.get_xdata()) == [0.1, 0.2] and list(front.get_ydata()) == [1e-2, 1e-4]
    assert ax.get_xscale() == ax.get_yscale() == "log"
    assert "'PRR' on demo" in ax.get_title(loc="left")
