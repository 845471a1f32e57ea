"""Compatibility name: the module is :mod:`hgchan.analysis.oscillators.locking`."""

from hgchan.analysis.oscillators.locking import *  # noqa: F401,F403
from hgchan.analysis.oscillators.locking import __all__  # noqa: F401
