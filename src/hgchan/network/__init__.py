"""Networks of gels: N hydrogels in one container (docs/networks.md).

- :mod:`hgchan.network.scene`: the network scene (gels, roles, topology), validated;
- :class:`hgchan.channel.network.NetworkChannel`: the N-gel reduced model;
- :mod:`hgchan.network.link`: text through a network, per receiver; relays; several senders;
- :mod:`hgchan.network.diagnostics`: locking, phases, clusters, order parameter;
- :mod:`hgchan.network.formula`: the strong-coupling period of N gels.
"""

from hgchan.network.scene import MAX_GELS, NetworkScene, load_network, network_from_dict

__all__ = ["MAX_GELS", "NetworkScene", "load_network", "network_from_dict"]
