"""What every figure shares (hgchan.plotting.figure): the early check of a figure's path
(before a simulation is spent), the save (a real PNG, the figure closed), and the
refusals naming ``plot``."""

import pytest

from hgchan.errors import InputError
from hgchan.plotting.figure import check_path, pyplot, save_figure

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", ["a.png", "b.svg", "c.PDF"])
def test_a_writable_path_with_a_known_suffix_passes(tmp_path, name):
    assert check_path(tmp_path / name) == tmp_path / name


@pytest.mark.parametrize("make,why", [
    (lambda d: d / "no" / "a.png", "no such directory"),
    (lambda d: d, "is a directory"),
    (lambda d: d / "a.txt", "needs a file name ending in one of"),
    (lambda d: d / "plot", "needs a file name ending in one of"),
])
def test_bad_paths_are_refused_naming_plot(tmp_path, make, why):
    with pytest.raises(InputError) as info:
        check_path(make(tmp_path))
    assert info.value.field == "plot" and why in info.value.message


def test_save_writes_the_format_of_the_suffix_and_closes_the_figure(tmp_path):
    plt = pyplot()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    out = save_figure(fig, tmp_path / "f.png")
    assert out.read_bytes()[:8] == PNG_MAGIC
    assert fig.number not in plt.get_fignums()
    fig2, _ = plt.subplots()
    assert save_figure(fig2, tmp_path / "f.svg").read_text().lstrip().startswith("<?xml")


def test_a_save_that_fails_names_plot_and_still_closes(tmp_path):
    plt = pyplot()
    fig, _ = plt.subplots()
    with pytest.raises(InputError) as info:
        save_figure(fig, tmp_path / "missing" / "f.png")
    assert info.value.field == "plot" and "cannot be written" in info.value.message
    assert fig.number not in plt.get_fignums()
    fig, _ = plt.subplots()
    with pytest.raises(InputError) as info:
        save_figure(fig, tmp_path / "f.xyz")
    assert info.value.field == "plot" and "cannot be saved" in info.value.message
