"""The errors a user sees (hgchan.errors): each is one line naming what was wrong, keeps
its fields through pickling (a worker process sends it back), and has its exit code; and
``checked``, the interval check every numeric option goes through."""

import math
import pickle

import pytest
from hypothesis import given, strategies as st

from hgchan.errors import (HgchanError, InputError, Interrupted, InvalidFields,
                           NumericalError, checked)


def test_input_error_names_field_value_and_why():
    e = InputError("protocol.levels", [0.2, 0.1], "must increase")
    assert str(e) == "protocol.levels: must increase (got [0.2, 0.1])"
    assert (e.field, e.value, e.message) == ("protocol.levels", [0.2, 0.1], "must increase")
    assert isinstance(e, ValueError) and isinstance(e, HgchanError) and e.exit_code == 2


def test_numerical_error_names_scene_time_and_variable():
    e = NumericalError("paper-send-signal", 123.456789, "Y2", "step size underflow")
    assert str(e) == "scene 'paper-send-signal': step size underflow in Y2 at tau = 123.457"
    assert isinstance(e, RuntimeError) and e.exit_code == 3
    assert HgchanError.exit_code == 1


def test_interrupted_is_a_keyboard_interrupt_with_the_shells_code():
    e = Interrupted()
    assert isinstance(e, KeyboardInterrupt) and e.exit_code == 130 and str(e) == "interrupted"


@pytest.mark.parametrize("kw,value,ok", [
    (dict(low=0, high=1), 0, True), (dict(low=0, high=1), 1, True),
    (dict(low=0, high=1, low_open=True), 0, False), (dict(low=0, high=1, high_open=True), 1,
                                                     False),
    (dict(low=1, integer=True), 1, True), (dict(low=1, integer=True), 1.0, False),
    (dict(), True, False), (dict(), "3", False), (dict(), math.inf, False),
    (dict(integer=True), 10**40, True),
])
def test_checked_at_the_ends_of_its_interval(kw, value, ok):
    if ok:
        assert checked("--x", value, **kw) == value
    else:
        with pytest.raises(InputError) as info:
            checked("--x", value, **kw)
        assert info.value.field == "--x" and info.value.value is value


@pytest.mark.parametrize("kw,value,text", [
    (dict(low=0, high=0.5, low_open=True), 0, "must be a finite number in (0, 0.5]"),
    (dict(low=2), -100, "must be a finite number >= 2"),
    (dict(high=3, high_open=True), 3, "must be a finite number < 3"),
    (dict(low=1, integer=True, why="a count"), 0, "must be an integer >= 1: a count"),
])
def test_checked_says_the_interval(kw, value, text):
    with pytest.raises(InputError) as info:
        checked("--x", value, **kw)
    assert info.value.message == text


@given(st.floats(allow_nan=True, allow_infinity=True), st.floats(-10, 10), st.floats(0, 10))
def test_checked_accepts_exactly_the_finite_numbers_inside(x, low, width):
    high = low + width
    inside = math.isfinite(x) and low <= x <= high
    try:
        assert checked("f", x, low=low, high=high) == x
        assert inside
    except InputError:
        assert not inside


@pytest.mark.parametrize("error", [
    InputError("protocol.levels", [0.0, 0.5], "must be increasing"),
    NumericalError("paper-send-signal", 1234.5, "Y1", "non-finite value"),
    Interrupted("interrupted (SIGTERM) after 3 cells", 143),
    InvalidFields("scene.Q", -1, "must be >= 0", ["scene.Q: must be >= 0 (got -1)"]),
])
def test_errors_survive_pickling_with_their_fields(error):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error)
    assert vars(back) == vars(error)


def test_a_huge_refused_value_is_quoted_in_one_short_line():
    """A review gave ``--set gels[h1].levels=[...20000 values]`` and got one 100 KB stderr
    line. The message keeps the field, the reason and the value's start and length."""
    levels = [0.1] * 20000
    err = InputError("gels[1].levels", levels, "must be strictly increasing")
    text = str(err)
    assert len(text) < 300 and "\n" not in text
    assert text.startswith("gels[1].levels: must be strictly increasing (got [0.1, 0.1")
    assert f"({len(repr(levels))} characters)" in text
    assert err.value is levels                  # the value itself is kept whole
    short = InputError("Q", -1.0, "must be >= 0")
    assert str(short) == "Q: must be >= 0 (got -1.0)"
