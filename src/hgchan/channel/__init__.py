"""Channel models: a strain schedule in, the two gels' trajectories out.

- :class:`~hgchan.channel.base.Channel`: base class and registry (how to add a model).
- :class:`~hgchan.channel.reduced.ReducedChannel`: the coupled-oscillator ODE model
  (docs/design.md §3), compiled with numba, stiff-safe, threshold switches as events.

:func:`channel_for` picks the cheapest model that represents a scene's effects; py-pde is
imported only by models that need a PDE.
"""

from hgchan.channel.base import (
    Channel,
    ChannelTrace,
    EventLog,
    channel_for,
    registered_channels,
)

__all__ = ["Channel", "ChannelTrace", "EventLog", "channel_for", "registered_channels"]
