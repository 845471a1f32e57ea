"""The figure of a network run (hgchan.plotting.network) draws what the run holds: the
held gels' strain, every gel's width in graph order from the sender, and each gel's
periods (the differences of its deswelling times). The figure is caught before the save."""

from types import SimpleNamespace

import numpy as np

from hgchan.channel.base import EventLog
from hgchan.network import load_network
from hgchan.plotting import figure
from hgchan.plotting.network import plot_network


def run_of(net):
    """Gel i swells as 1 + 0.1 (i + 1) sin(t); it deswells every 40 + 5 i from 3 i."""
    t = np.linspace(0.0, 400.0, 801)
    width = np.column_stack([1 + 0.1 * (i + 1) * np.sin(t) for i in range(net.n)])
    strain = np.column_stack([np.where(t < 200, 0.0, 0.2) if g.held else np.zeros_like(t)
                              for g in net.gels])
    times, gels = [], []
    for i in range(net.n):
        d = np.arange(3.0 * i, 400.0, 40.0 + 5 * i)
        times += list(d)
        gels += [i] * d.size
    order = np.argsort(times)
    events = EventLog(np.array(times)[order], np.array(gels)[order],
                      np.array(["deswell"] * len(times)), np.zeros(len(times), bool))
    trace = SimpleNamespace(t=t, width=width, strain=strain, events=events)
    return SimpleNamespace(scene=net, trace=trace, texts=["PRR"])


def test_the_panels_hold_the_runs_numbers(tmp_path, catch_figures):
    caught = catch_figures(figure)
    net = load_network("chain-3")                    # tx (sender), g2, rx; a row
    tx = run_of(net)
    plot_network(tx, tmp_path / "n.png")
    (fig,) = caught
    ax_strain, ax_width, _, ax_period = fig.axes     # the third is the colour bar
    (step,) = ax_strain.lines                        # the sender only is held
    assert step.get_label() == "tx" and step.get_ydata()[-1] == 0.2
    image = ax_width.collections[0].get_array().reshape(net.n, -1)
    grid = np.linspace(0.0, 400.0, 1200)
    order = [0, 1, 2]                                # hops from tx: 0, 1, 2
    for row, i in zip(image, order):
        assert np.allclose(row, np.interp(grid, tx.trace.t, tx.trace.width[:, i]))
    for line, i in zip(ax_period.lines, order):
        assert np.allclose(line.get_ydata(), 40.0 + 5 * i)          # its own clock
        assert line.get_xdata()[0] == 3.0 * i + 40.0 + 5 * i        # at each period's end
    assert "'PRR'" in fig._suptitle.get_text()


def test_the_panels_share_one_time_axis(tmp_path, catch_figures):
    """The three panels span the same x extent in the figure, so a time on one lies above
    the same time on the others. Before, the colour bar was taken from the kymograph's
    panel and narrowed it (found by review on chain-3 and example 08; this test failed
    then: the kymograph ended short of the others by the bar's width)."""
    caught = catch_figures(figure)
    plot_network(run_of(load_network("chain-3")), tmp_path / "n.png")
    (fig,) = caught
    ax_strain, ax_width, bar, ax_period = fig.axes
    fig.canvas.draw()                                # the layout is final once drawn
    boxes = [ax.get_position() for ax in (ax_strain, ax_width, ax_period)]
    for box in boxes[1:]:
        assert np.isclose(box.x0, boxes[0].x0) and np.isclose(box.x1, boxes[0].x1)
    assert ax_width.get_xlim() == ax_strain.get_xlim() == ax_period.get_xlim()
    assert bar.get_position().x0 >= boxes[0].x1      # the bar stands beside, not over
