"""Compatibility name: the module is :mod:`hgchan.analysis.oscillators.spectra`."""

from hgchan.analysis.oscillators.spectra import *  # noqa: F401,F403
from hgchan.analysis.oscillators.spectra import __all__  # noqa: F401
