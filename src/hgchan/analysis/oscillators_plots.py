"""Compatibility name: the figures are in :mod:`hgchan.plotting.oscillators`."""

from hgchan.plotting.oscillators import *  # noqa: F401,F403
from hgchan.plotting.oscillators import __all__  # noqa: F401
