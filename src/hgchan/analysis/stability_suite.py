"""Compatibility name: the hard-case suite is :mod:`hgchan.analysis.accuracy.hard_cases`."""

from hgchan.analysis.accuracy.hard_cases import *  # noqa: F401,F403
from hgchan.analysis.accuracy.hard_cases import __all__  # noqa: F401
from hgchan.analysis.accuracy.hard_cases import check_switching as _check_switching  # noqa: F401
