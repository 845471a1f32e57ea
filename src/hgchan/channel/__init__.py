"""Channel models: a strain schedule in, the gels' trajectories out.

- :class:`~hgchan.channel.base.Channel`: base class and registry (how to add a model).
- :class:`~hgchan.channel.reduced.ReducedChannel`: the coupled-oscillator ODE model
  (docs/design.md §3), compiled with numba, stiff-safe, threshold switches as events.
- :class:`~hgchan.channel.network.NetworkChannel`: the same for N gels.
- :class:`~hgchan.channel.full.FullChannel`: resolved gels and water on py-pde.

:func:`channel_for` picks the cheapest model that represents a scene's effects; py-pde is
imported only by models that need a PDE.

A new model is one module in this package (found by importing it) with one
:class:`Channel` subclass. A model with stiff chemistry gets the one integrator core
compiled for its own right-hand side, Jacobian, linear solve, events and switches with
:func:`specialise` (the numba kernel module passed in: ``_reduced_kernel.py`` is the worked
example), and may wrap its first run in :func:`compiling_ahead` (a helper process compiles
part of the kernel on a second core meanwhile). Both are loaded on first use: importing
this package does not import numba.
"""

from typing import Any

from hgchan.channel.base import (
    Channel,
    ChannelTrace,
    EventLog,
    channel_for,
    registered_channels,
)

__all__ = ["Channel", "ChannelTrace", "EventLog", "channel_for", "compiling_ahead",
           "registered_channels", "specialise"]

_LAZY = {"specialise": "hgchan.channel._rodas", "compiling_ahead": "hgchan.channel._ahead"}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'hgchan.channel' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)
