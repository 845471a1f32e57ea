r"""Network scenes: N gels in one container, their roles and how the water couples them.

A network scene is a TOML file with the shared physical groups of a two-gel
:class:`~hgchan.scenes.Scene` at the top level (``A``, ``B``, ``Y_star``, ``Phi_inf``, ``m``,
``Q``, ``ell``, the sensor fields, ...), one ``[[gels]]`` table per gel and a topology:

- ``topology = "row"``: the gels in a line, each ``position`` its left edge in units of the
  swollen width :math:`a_0`; only neighbours couple, through the gap
  :math:`\ell_{i,i+1} = x_{i+1} - x_i - a_0`;
- ``topology = "edges"``: an explicit ``[[edges]]`` list (``a``, ``b`` gel names and a
  ``gap``, or a coupling ``Q`` of its own);
- ``topology = "pool"``: every gel exchanges with one well-mixed water pool through a
  conductance ``G`` (``[pool]``: ``G`` for all or per gel in ``[[gels]]``, and the pool's
  ``volume``; ``volume = 0`` is the quasi-static pool, whose concentration is the
  G-weighted mean of the gels': the gels then couple pairwise with
  :math:`Q_{ij} = G_i G_j / \sum_k G_k`).

The coupling of a gap :math:`\ell_{ij}` is :math:`Q_{ij} = Q\,\ell_{ref}/\ell_{ij}` with the
scene's ``Q`` at the reference gap ``reference_gap`` (default the scene's ``ell``): two gels
``ell`` apart couple with ``Q``, exactly today's two-gel model.

Changes (``--set`` on the command line, ``overrides`` of :func:`load_network`): any
physics field; ``topology`` and ``reference_gap``; a whole table as a TOML literal
(``gels``, ``edges``, ``pool``); one field of one table, named as a refusal names it
(``gels[1].position``, a gel also by name: ``gels[rx].kappa``; ``edges[0].Q``;
``pool.G``). A change of topology drops the old layout (a row's positions, the edges, the
pool and its gels' ``G``) unless the same call gives it, and the new one must then be
given with it (:func:`with_changes`).

Roles: ``sender`` (held in an actuator, plays a message; ``levels`` of its own, or the
protocol's), ``relay`` (held; decodes what its ``upstream`` gel shows and re-sends it one
slot later, at its own ``levels``),
``receiver`` (free; decoded), ``passive`` (free; not decoded, but every diagnostic shows it).

>>> net = network_from_dict({"Q": 40.0, "topology": "row", "gels": [
...     {"name": "tx", "role": "sender", "position": 0.0},
...     {"name": "rx", "role": "receiver", "position": 26.0}]})
>>> net.coupling_matrix().tolist()
[[0.0, 40.0], [40.0, 0.0]]
>>> network_from_dict({"topology": "row", "gels": [{"name": "a", "role": "sender",
...     "position": 0.0}, {"name": "a", "role": "receiver", "position": 3.0}]})
Traceback (most recent call last):
...
hgchan.errors.InputError: gels[1].name: gels[0] has this name too (got 'a')
"""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from hgchan.errors import InputError
from hgchan.scenes import SENDER_FIELDS, Scene, no_bool_for_a_number

#: the largest network a scene may hold (the banded solve stays cheap; a star of 64 is a
#: dense 130 x 130 stage matrix)
MAX_GELS = 64
#: the largest coupling of any gap, edge or pool conductance: the two-gel scene's bound on
#: ``Q`` (:class:`hgchan.scenes.Scene`), so that a network refuses what a scene refuses
#: (an edge of Q = 1e300 ran into a step size underflow, exit 3, found by review)
MAX_COUPLING = next(m.le for m in Scene.model_fields["Q"].metadata if hasattr(m, "le"))
ROLES = ("sender", "relay", "receiver", "passive")
TOPOLOGIES = ("row", "edges", "pool")
_NETWORK_KEYS = ("topology", "reference_gap", "gels", "edges", "pool")


class _Table(BaseModel):
    """A table of a network scene (a gel, an edge, the pool): no unknown key, frozen, and
    no boolean where a number belongs (:func:`hgchan.scenes.no_bool_for_a_number`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_for_a_number(cls, value: Any, info: Any) -> Any:
        return no_bool_for_a_number(cls, info.field_name, value)


class Gel(_Table):
    """One gel of a network."""

    name: str = Field(min_length=1, max_length=40)
    role: Literal["sender", "relay", "receiver", "passive"] = "passive"
    position: float | None = Field(None, allow_inf_nan=False)
    kappa: float = Field(1.0, gt=0, le=1e3)
    G: float | None = Field(None, ge=0, le=1e6, allow_inf_nan=False)
    upstream: str | None = None
    levels: list[float] | None = None
    # the held gel's own timing and strain errors (unset: the scene's field of that name)
    start_offset: float | None = Field(None, ge=0, le=1e6, allow_inf_nan=False)
    clock_error: float | None = Field(None, gt=-0.1, lt=0.1, allow_inf_nan=False)
    clock_drift: float | None = Field(None, gt=-0.1, lt=0.1, allow_inf_nan=False)
    strain_jitter: float | None = Field(None, ge=0, le=0.1, allow_inf_nan=False)

    @property
    def held(self) -> bool:
        """Held in an actuator (its strain is set): senders and relays."""
        return self.role in ("sender", "relay")


class Edge(_Table):
    """A water path between two gels: its gap length, or a coupling of its own."""

    a: str
    b: str
    gap: float | None = Field(None, allow_inf_nan=False)
    Q: float | None = Field(None, allow_inf_nan=False)


class Pool(_Table):
    """The shared well-mixed water of ``topology = "pool"``."""

    G: float = Field(40.0, allow_inf_nan=False)
    volume: float = Field(0.0, allow_inf_nan=False)


class NetworkScene(BaseModel):
    """A validated network: the shared physics (a two-gel :class:`Scene` of the same
    groups), the gels and the topology. Build it with :func:`network_from_dict` or
    :func:`load_network` (they check what pydantic cannot: names, gaps, connectivity)."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)

    physics: Scene
    topology: Literal["row", "edges", "pool"] = "row"
    reference_gap: float | None = None
    gels: tuple[Gel, ...]
    edges: tuple[Edge, ...] = ()
    pool: Pool | None = None

    is_network: bool = True

    # ------------------------------------------------------------------ derived
    @property
    def name(self) -> str:
        return self.physics.name

    @property
    def n(self) -> int:
        return len(self.gels)

    @property
    def names(self) -> list[str]:
        return [g.name for g in self.gels]

    def index(self, name: str) -> int:
        return self.names.index(name)

    def with_role(self, *roles: str) -> list[int]:
        """Indices of the gels with one of ``roles``, in scene order."""
        return [i for i, g in enumerate(self.gels) if g.role in roles]

    @property
    def senders(self) -> list[int]:
        return self.with_role("sender")

    @property
    def relays(self) -> list[int]:
        return self.with_role("relay")

    @property
    def receivers(self) -> list[int]:
        return self.with_role("receiver")

    def timing(self, gel: int) -> dict[str, float]:
        """A held gel's imperfections (:data:`SENDER_FIELDS`): its own; else, for a
        sender, the scene's (the sender's timing, as in a two-gel scene); else 0 (a
        relay's start offset is its wait beyond the one-slot latency, its clock its own)."""
        g = self.gels[gel]

        def value(k: str) -> float:
            if getattr(g, k) is not None:
                return float(getattr(g, k))
            return float(getattr(self.physics, k)) if g.role == "sender" else 0.0

        return {k: value(k) for k in SENDER_FIELDS}

    def timing_field(self, gel: int, field: str) -> str:
        """Where a held gel's ``field`` comes from: ``gels[k].field`` or the scene's."""
        return f"gels[{gel}].{field}" if getattr(self.gels[gel], field) is not None else field

    @property
    def clocks_imperfect(self) -> bool:
        """Whether a held gel starts late or plays on a wrong clock (then the receiving
        gels have to find the frame from the preamble)."""
        return any(self.timing(i)[k] != 0 for i, g in enumerate(self.gels) if g.held
                   for k in TIMING_FIELDS)

    @property
    def ref_gap(self) -> float:
        return float(self.physics.ell if self.reference_gap is None else self.reference_gap)

    def gel_edges(self) -> list[tuple[int, int, float]]:
        """``(i, j, Q_ij)`` of the gel-gel couplings (row and edges topologies)."""
        Q = self.physics.coupling
        out = []
        if self.topology == "row":
            order = sorted(range(self.n), key=lambda i: self.gels[i].position)
            for i, j in zip(order, order[1:]):
                gap = self.gels[j].position - self.gels[i].position - 1.0
                out.append((i, j, Q * self.ref_gap / gap))
        elif self.topology == "edges":
            for e in self.edges:
                q = e.Q if e.Q is not None else Q * self.ref_gap / e.gap
                out.append((self.index(e.a), self.index(e.b), float(q)))
        return out

    def conductances(self) -> np.ndarray:
        """Each gel's conductance ``G_i`` to the pool (pool topology)."""
        default = self.pool.G if self.pool is not None else self.physics.coupling
        return np.array([g.G if g.G is not None else default for g in self.gels], dtype=float)

    def coupling_matrix(self) -> np.ndarray:
        """The symmetric gel-gel coupling :math:`Q_{ij}` (a quasi-static pool as its
        complete graph; a pool with storage has no direct gel-gel terms: zero)."""
        M = np.zeros((self.n, self.n))
        if self.topology == "pool":
            if self.pool is not None and self.pool.volume > 0:
                return M
            G = self.conductances()
            M = np.outer(G, G) / G.sum()
            np.fill_diagonal(M, 0.0)
            return M
        for i, j, q in self.gel_edges():
            M[i, j] += q
            M[j, i] += q
        return M

    def weakest_coupling(self) -> float:
        """The smallest positive coupling between two gels (a stored pool's smallest
        positive G): how far the network is from locked (:func:`hgchan.budget.rows_per_tau`
        takes it for the rows a run records)."""
        if self.topology == "pool" and self.pool is not None and self.pool.volume > 0:
            values = self.conductances()
        else:
            values = self.coupling_matrix().ravel()
        positive = values[values > 0]
        return float(positive.min()) if positive.size else 0.0

    def graph(self) -> Any:
        """The topology as a networkx graph (gels by index; a pool as node ``"pool"``)."""
        import networkx as nx

        g = nx.Graph()
        g.add_nodes_from(range(self.n))
        if self.topology == "pool":
            for i, G in enumerate(self.conductances()):
                if G > 0:
                    g.add_edge(i, "pool", weight=float(G))
        else:
            for i, j, q in self.gel_edges():
                if q > 0:
                    g.add_edge(i, j, weight=q)
        return g

    def hops(self, source: int) -> dict[int, int]:
        """Graph distance (edges) of every gel from ``source`` (a pool counts as one hop)."""
        import networkx as nx

        dist = nx.single_source_shortest_path_length(self.graph(), source)
        return {i: (d if self.topology != "pool" else d // 2) for i, d in dist.items()
                if isinstance(i, int)}

    def replace(self, **changes: Any) -> NetworkScene:
        """A validated copy with physics fields, or any key ``--set`` takes
        (:func:`is_change_key`: ``topology``, ``gels[1].position``, ``pool.G``, ...),
        changed."""
        return changed_network(self.to_dict(), changes)

    def to_dict(self) -> dict[str, Any]:
        data = {k: v for k, v in self.physics.model_dump().items()}
        data.update({"topology": self.topology, "gels": [g.model_dump(exclude_none=True)
                                                        for g in self.gels]})
        if self.reference_gap is not None:
            data["reference_gap"] = self.reference_gap
        if self.edges:
            data["edges"] = [e.model_dump(exclude_none=True) for e in self.edges]
        if self.pool is not None:
            data["pool"] = self.pool.model_dump()
        return data


def is_network_data(data: dict[str, Any]) -> bool:
    """Whether a scene file's table describes a network (it has ``gels``)."""
    return "gels" in data


def network_from_dict(data: dict[str, Any], given: Any = None) -> NetworkScene:
    """Validate a network scene table (module docstring). Every refusal is one
    :class:`InputError` naming the field and the value (``given``, the changes asked for,
    stands for the value of a refusal of the whole physics table)."""
    data = dict(data)
    net_part = {k: data.pop(k) for k in _NETWORK_KEYS if k in data}
    data.pop("is_network", None)
    try:
        physics = Scene.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, "", given) from None
    gels_raw = net_part.get("gels")
    if not isinstance(gels_raw, list) or not gels_raw:
        raise InputError("gels", gels_raw, "a network needs a list of [[gels]] tables")
    if len(gels_raw) > MAX_GELS:
        raise InputError("gels", len(gels_raw), f"at most {MAX_GELS} gels in one network")
    if len(gels_raw) < 2:
        raise InputError("gels", len(gels_raw), "a network needs at least two gels")
    gels = []
    for k, raw in enumerate(gels_raw):
        try:
            gels.append(Gel.model_validate(raw))
        except ValidationError as exc:
            raise _first_error(exc, f"gels[{k}].") from None
    edges = []
    if not isinstance(net_part.get("edges", []), list):
        raise InputError("edges", net_part["edges"], "must be a list of [[edges]] tables")
    for k, raw in enumerate(net_part.get("edges") or []):
        try:
            edges.append(Edge.model_validate(raw))
        except ValidationError as exc:
            raise _first_error(exc, f"edges[{k}].") from None
    pool = None
    if "pool" in net_part:
        try:
            pool = Pool.model_validate(net_part["pool"])
        except ValidationError as exc:
            raise _first_error(exc, "pool.") from None
    topology = net_part.get("topology", "row")
    if topology not in TOPOLOGIES:
        raise InputError("topology", topology, f"must be one of {', '.join(TOPOLOGIES)}")
    ref = net_part.get("reference_gap")
    if ref is not None and not (isinstance(ref, (int, float)) and not isinstance(ref, bool)
                                and math.isfinite(ref) and ref > 0):
        raise InputError("reference_gap", ref, "must be a positive length (units of a0)")
    net = NetworkScene(physics=physics, topology=topology, reference_gap=ref,
                       gels=tuple(gels), edges=tuple(edges), pool=pool)
    _check(net)
    return net


#: pydantic's error types of a number's bounds (and of allow_inf_nan=False)
_BOUND_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal",
                 "finite_number")


def _first_error(exc: ValidationError, prefix: str, given: Any = None) -> InputError:
    """The first refusal of a pydantic model as one :class:`InputError`: its field (with
    ``prefix``), its value and pydantic's words, or ``given`` (the changes asked for) as
    the value of a model-wide refusal, whose input is the whole table."""
    err = exc.errors()[0]
    loc = (prefix + ".".join(str(x) for x in err["loc"])).removesuffix(".")
    msg = err["msg"]
    if msg.startswith("Value error, "):  # a validator's own words
        msg = msg[len("Value error, "):]
    value = err.get("input")
    if not err["loc"] and given:
        value = given
    if (isinstance(value, float) and not math.isfinite(value)
            and err["type"] in _BOUND_ERRORS):
        # pydantic checks nan against a bound first ("should be <= 1e6", said of nan); a
        # string or switch field keeps its own words ("should be a valid string" of nan)
        msg = "must be a finite number"
    return InputError(loc or "scene", value, msg[:1].lower() + msg[1:])


# SENDER_FIELDS (hgchan.scenes): in a network each held gel (sender, relay) has them, its
# own in its ``[[gels]]`` table or the scene's
#: those of them that move the frame: with any of these, receivers sync on the preamble
TIMING_FIELDS = ("start_offset", "clock_error", "clock_drift")


def row_refusal(scene: Any) -> tuple[str, Any, str] | None:
    """Why a network scene cannot run on the full row model, as ``(field, value, why)``,
    or None."""
    from hgchan.effects import refusal

    if scene.topology != "row" and refusal(scene.physics, "full-row") is None:
        return ("topology", scene.topology, "the full N-gel model is a 1-D row of gels "
                "(gel | water | ... | gel); use topology = 'row' or the reduced network model")
    return refusal(scene.physics, "full-row")


def _check(net: NetworkScene) -> None:
    """What pydantic cannot see: names, roles, gaps, couplings, connectivity."""
    seen: dict[str, int] = {}
    for k, g in enumerate(net.gels):
        if g.name in seen:
            raise InputError(f"gels[{k}].name", g.name,
                             f"gels[{seen[g.name]}] has this name too")
        seen[g.name] = k
    if not net.senders:
        raise InputError("gels", [g.role for g in net.gels],
                         "no gel has role = 'sender': nothing would be sent")
    if not net.receivers:
        raise InputError("gels", [g.role for g in net.gels],
                         "no gel has role = 'receiver': nothing would be decoded")
    from hgchan.effects import refusal

    found = refusal(net.physics, "network")
    if found is not None and refusal(net.physics, "full") is None:
        # the full model's fields: the full row model runs it (a row)
        found = row_refusal(net)
    if found is not None:
        raise InputError(*found)
    own_kappa = "each gel's rate multiplier is its own kappa: set gels[k].kappa"
    for field, why in (("kappa1", own_kappa), ("kappa2", own_kappa),
                       ("E", "the held gels play their strain levels (the protocol's, or "
                             "gels[k].levels); E is the two-gel constant strain of simulate "
                             "and analysis")):
        if getattr(net.physics, field) != Scene.model_fields[field].default:
            raise InputError(field, getattr(net.physics, field),
                             f"a network does not use it: {why}")
    for k, g in enumerate(net.gels):
        if g.role == "relay":
            if g.upstream is None:
                raise InputError(f"gels[{k}].upstream", None,
                                 f"relay {g.name!r} needs the name of the gel it listens to")
            if g.upstream not in seen or g.upstream == g.name:
                raise InputError(f"gels[{k}].upstream", g.upstream,
                                 "must name another gel of this network")
        elif g.upstream is not None:
            raise InputError(f"gels[{k}].upstream", g.upstream, "only a relay has an upstream")
        for field in SENDER_FIELDS:
            if getattr(g, field) is not None and not g.held:
                raise InputError(f"gels[{k}].{field}", getattr(g, field),
                                 "only a held gel (sender, relay) plays a schedule")
        if g.held:
            clock = net.timing(k)
            if not -0.1 < clock["clock_error"] + clock["clock_drift"] < 0.1:
                raise InputError(net.timing_field(k, "clock_drift"), clock["clock_drift"],
                                 f"clock_error + clock_drift = {clock['clock_error'] + clock['clock_drift']:g}"
                                 " (the clock error at the end) must lie in (-0.1, 0.1)")
        if g.levels is not None:
            if not g.held:
                raise InputError(f"gels[{k}].levels", g.levels,
                                 "only a held gel (sender, relay) has strain levels")
            if any(not (isinstance(e, (int, float)) and 0 <= e < 1) for e in g.levels):
                raise InputError(f"gels[{k}].levels", g.levels, "strains must lie in [0, 1)")
            if len(g.levels) < 2 or any(not b > a for a, b in zip(g.levels, g.levels[1:])):
                raise InputError(f"gels[{k}].levels", g.levels, "must be at least two "
                                 "strictly increasing strains, as a protocol's levels (two "
                                 "equal levels send two symbols the same way)")
    if len(net.senders) > 1:  # one controller plays every sender: one start, one clock
        first = net.senders[0]
        for k in net.with_role("sender", "relay"):
            for field in TIMING_FIELDS:
                value = net.timing(k)[field]
                if net.gels[k].role == "relay" and value != 0:
                    raise InputError(net.timing_field(k, field), value,
                                     "a relay's own start or clock with several senders is "
                                     "not modelled (strain_jitter is allowed)")
                if net.gels[k].role == "sender" and value != net.timing(first)[field]:
                    raise InputError(net.timing_field(k, field), value,
                                     f"several senders share one frame on one clock: "
                                     f"{net.names[k]}'s {field} must equal "
                                     f"{net.names[first]}'s ({net.timing(first)[field]:g}); "
                                     "senders on clocks of their own are not modelled "
                                     "(strain_jitter may differ)")
    if net.topology == "row":
        for k, g in enumerate(net.gels):
            if g.position is None:
                raise InputError(f"gels[{k}].position", None,
                                 "a row needs every gel's position (its left edge, in a0)")
        order = sorted(range(net.n), key=lambda i: net.gels[i].position)
        for i, j in zip(order, order[1:]):
            gap = net.gels[j].position - net.gels[i].position - 1.0
            if not gap > 0:
                raise InputError(f"gels[{j}].position", net.gels[j].position,
                                 f"gels {net.gels[i].name!r} and {net.gels[j].name!r} overlap "
                                 f"or touch (gap {gap:g} a0; each gel is 1 a0 wide)")
            q = net.physics.coupling * net.ref_gap / gap
            if q > MAX_COUPLING:
                raise InputError(f"gels[{j}].position", net.gels[j].position,
                                 f"the gap of {gap:.3g} a0 between {net.gels[i].name!r} and "
                                 f"{net.gels[j].name!r} couples them with Q = {q:.3g}, above "
                                 f"the bound on any coupling ({MAX_COUPLING:g}); at this Q the "
                                 f"gap must be at least "
                                 f"{net.physics.coupling * net.ref_gap / MAX_COUPLING:.3g} a0")
    elif net.topology == "edges":
        if not net.edges:
            raise InputError("edges", [], "topology = 'edges' needs a list of [[edges]]")
        pairs = set()
        for k, e in enumerate(net.edges):
            for end in ("a", "b"):
                if getattr(e, end) not in seen:
                    raise InputError(f"edges[{k}].{end}", getattr(e, end),
                                     "names no gel of this network")
            if e.a == e.b:
                raise InputError(f"edges[{k}].b", e.b, "an edge joins two different gels")
            key = frozenset((e.a, e.b))
            if key in pairs:
                raise InputError(f"edges[{k}]", f"{e.a}-{e.b}", "this pair is joined twice")
            pairs.add(key)
            if (e.gap is None) == (e.Q is None):
                raise InputError(f"edges[{k}]", e.model_dump(exclude_none=True),
                                 "give the edge a gap or a Q, one of the two")
            if e.gap is not None and not e.gap > 0:
                raise InputError(f"edges[{k}].gap", e.gap, "a gap must be positive")
            if e.Q is not None and not 0 < e.Q <= MAX_COUPLING:
                raise InputError(f"edges[{k}].Q", e.Q, f"a coupling must lie in (0, "
                                 f"{MAX_COUPLING:g}], as the scene's Q")
            if e.gap is not None and net.physics.coupling * net.ref_gap / e.gap > MAX_COUPLING:
                raise InputError(f"edges[{k}].gap", e.gap, f"couples {e.a!r} and {e.b!r} "
                                 f"with Q = {net.physics.coupling * net.ref_gap / e.gap:.3g}, "
                                 f"above the bound on any coupling ({MAX_COUPLING:g})")
    else:
        if net.pool is not None:
            if not 0 <= net.pool.G <= MAX_COUPLING:
                raise InputError("pool.G", net.pool.G, f"a conductance must lie in [0, "
                                 f"{MAX_COUPLING:g}], as the scene's Q")
            if not net.pool.volume >= 0:
                raise InputError("pool.volume", net.pool.volume, "must be non-negative")
        for k, g in enumerate(net.gels):
            if g.G is not None and g.G < 0:
                raise InputError(f"gels[{k}].G", g.G, "a conductance must be non-negative")
    if net.topology != "row" and any(g.position is not None for g in net.gels):
        k = next(k for k, g in enumerate(net.gels) if g.position is not None)
        raise InputError(f"gels[{k}].position", net.gels[k].position,
                         f"position places a gel in a row; topology = {net.topology!r} "
                         "would ignore it")
    if net.topology != "edges" and net.edges:
        raise InputError("edges", [e.model_dump(exclude_none=True) for e in net.edges][:2],
                         f"[[edges]] belong to topology = 'edges'; topology = "
                         f"{net.topology!r} would ignore them")
    if net.topology != "pool" and net.pool is not None:
        raise InputError("pool", net.pool.model_dump(), f"a [pool] table belongs to "
                         f"topology = 'pool'; topology = {net.topology!r} would ignore it")
    if net.reference_gap is not None and (net.topology == "pool" or (
            net.topology == "edges" and all(e.gap is None for e in net.edges))):
        raise InputError("reference_gap", net.reference_gap,
                         "scales the coupling of a gap, and no coupling of this network "
                         "comes from one (" + ("a pool couples through G" if
                                               net.topology == "pool" else
                                               "every edge has a Q of its own") + ")")
    if net.topology != "pool" and any(g.G is not None for g in net.gels):
        k = next(k for k, g in enumerate(net.gels) if g.G is not None)
        raise InputError(f"gels[{k}].G", net.gels[k].G, "G is the pool topology's conductance")
    import networkx as nx

    graph = net.graph()
    if not nx.is_connected(graph):
        source = net.senders[0]
        cut = [sorted(i for i in c if isinstance(i, int))
               for c in nx.connected_components(graph) if source not in c]
        cut = [c for c in cut if c]
        if net.topology == "pool":  # only a gel of conductance 0 is cut off from the pool
            G = net.conductances()
            k = source if G[source] == 0 else next(i for c in cut for i in c if G[i] == 0)
            field = f"gels[{k}].G" if net.gels[k].G is not None else "pool.G"
            raise InputError(field, float(G[k]), f"gel {net.gels[k].name!r} "
                             f"({net.gels[k].role}) exchanges with nothing at G = 0: the "
                             "network is disconnected")
        if net.physics.coupling == 0 and (net.topology == "row" or any(
                e.gap is not None for e in net.edges)):
            raise InputError("Q", net.physics.Q, "Q = 0 couples no gap (Q_ij = Q ell_ref / "
                             "gap): the network is disconnected")
        raise InputError("topology", net.topology,
                         f"the network is disconnected: {[net.gels[i].name for i in cut[0]]} "
                         f"are cut off from the sender {net.gels[source].name!r}")


# ------------------------------------------------------------------ files
def builtin_network_dir() -> Path:
    """The built-in network scenes: ``scenes/networks/*.toml``."""
    from hgchan.builtin import builtin_dir

    return builtin_dir("scenes") / "networks"


def network_names() -> list[str]:
    folder = builtin_network_dir()
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


def load_network(name_or_path: str | Path, overrides: dict[str, Any] | None = None
                 ) -> NetworkScene:
    """A built-in network scene by name, or a TOML file, with ``overrides`` (physics keys)
    applied, validated."""
    from hgchan._toml import read_toml

    text = str(name_or_path)
    path = builtin_network_dir() / f"{text}.toml"
    if path.is_file():
        data = read_toml(path, "scene")
    elif text.endswith(".toml") or Path(text).is_file():
        data = read_toml(Path(text), "scene")
        data.setdefault("name", Path(text).stem)
    else:
        raise InputError("scene", text, "unknown network scene; built-in: "
                         f"{', '.join(network_names())}, or a TOML file")
    if not is_network_data(data):
        raise InputError("scene", text, "not a network scene (it has no [[gels]])")
    return changed_network(data, overrides)


def changed_network(data: dict[str, Any], overrides: dict[str, Any] | None) -> NetworkScene:
    """The network of the scene table ``data`` with ``overrides`` (physics fields and the
    keys of :func:`is_change_key`) applied, validated: what ``--set`` does, for a loaded
    scene (:meth:`NetworkScene.replace`) as for a file."""
    changes = dict(overrides or {})
    check_unused_changes(data, changes)
    try:
        return network_from_dict(with_changes(data, changes), overrides)
    except InputError as exc:
        raise _topology_refusal(data, changes, exc) from None


def check_unused_changes(data: dict[str, Any], changes: dict[str, Any]) -> None:
    """Refuse a change that would be accepted and then do nothing: ``Q`` of a pool
    whose ``[pool]`` table gives the conductance, or of an edge list whose every edge
    has a Q of its own (Q is then unused)."""
    topology = changes.get("topology", data.get("topology", "row"))
    pool = changes.get("pool", data.get("pool") if topology == data.get("topology") else None)
    edges = changes.get("edges", data.get("edges") if topology == data.get("topology")
                        else None)
    if ("Q" in changes and topology == "edges" and isinstance(edges, list) and edges
            and all(isinstance(e, dict) and e.get("Q") is not None for e in edges)):
        raise InputError("Q", changes["Q"], f"scene {data.get('name', '')!r} gives every "
                         "edge a Q of its own, which the scene's Q does not change: set "
                         "edges[k].Q instead")
    if "Q" in changes and topology == "pool" and isinstance(pool, dict):
        raise InputError("Q", changes["Q"], f"scene {data.get('name', '')!r} is a pool whose "
                         f"[pool] table gives the conductance (pool.G = "
                         f"{pool.get('G', Pool.model_fields['G'].default)!r}), which Q does "
                         "not change: set pool.G (or gels[k].G) instead")


def _topology_refusal(data: dict[str, Any], changes: dict[str, Any],
                      exc: InputError) -> InputError:
    """``exc`` as a refusal of a changed ``topology`` where the new layout is what is
    missing (no [[edges]] for 'edges', a gel without a position for 'row'); else
    ``exc`` itself."""
    old, new = data.get("topology", "row"), changes.get("topology")
    if new is None or new == old or new not in TOPOLOGIES:
        return exc
    missing = {"edges": exc.field == "edges" and exc.value == [],
               "row": exc.field.endswith(".position") and exc.value is None}.get(new)
    if not missing:
        return exc
    name = data.get("name", "")
    what = ("its [[edges]] (--set edges=[{a = 'tx', b = 'rx', gap = 25.0}, ...])"
            if new == "edges" else "every gel's position (--set gels[k].position=X)")
    return InputError("topology", new, f"scene {name!r} has topology = {old!r}, whose layout "
                      f"a change of topology drops; topology = {new!r} needs {what} in the "
                      f"same call, or a scene file of its own (hgchan network show {name} "
                      "> my.toml, edit, --scene my.toml)")


#: one field of one table: ``gels[1].position``, ``gels[rx].kappa``, ``edges[0].Q``
_ITEM_KEY = re.compile(r"^(gels|edges)\[([^\]]+)\]\.(\w+)$")
#: a layout's own data, dropped when ``topology`` changes (unless given with it)
_LAYOUT = {"row": ("position",), "edges": ("edges",), "pool": ("pool", "G")}


def _is_item_key(key: str) -> bool:
    """``gels[k].field``, ``edges[k].field`` or ``pool.field``: one field of one table."""
    return bool(_ITEM_KEY.match(key)) or (key.startswith("pool.") and key.count(".") == 1)


def is_change_key(key: str) -> bool:
    """Whether ``key`` names something :func:`with_changes` sets beyond the physics
    fields (module docstring): ``topology``, ``reference_gap``, ``gels``, ``edges``,
    ``pool``, ``gels[k].field``, ``edges[k].field``, ``pool.field``."""
    return key in _NETWORK_KEYS or _is_item_key(key)


def with_changes(data: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    """The scene table ``data`` with ``changes`` (physics fields and the keys of
    :func:`is_change_key`) applied, not yet validated.

    A whole table replaces the scene's (``gels = [...]``); one field of one table is
    set in place (``gels[1].position``; a gel by index or by name; ``pool.G`` creates the
    ``[pool]`` table if the scene has none). A change of ``topology`` drops the old
    layout's data (a row's positions and its ``reference_gap``, the ``[[edges]]``, the
    ``[pool]`` table and the gels' ``G``) unless the same changes give it; the new layout
    must then come with it, or the refusal names ``topology``, its value and what is
    missing (:func:`_topology_refusal`)."""
    data = copy.deepcopy(dict(data))
    changes = dict(changes)
    old = data.get("topology", "row")
    new = changes.get("topology", old)
    items = {k: changes.pop(k) for k in list(changes) if _is_item_key(k)}
    data.update(changes)
    if new != old and isinstance(new, str) and old in _LAYOUT:
        given = set(changes) | {k.split("[")[0].split(".")[0] for k in items}
        for key in _LAYOUT[old]:
            if key in ("edges", "pool") and key not in given:
                data.pop(key, None)
            elif key in ("position", "G") and "gels" not in changes:
                for g in data.get("gels") or []:
                    if isinstance(g, dict):
                        g.pop(key, None)
        if new == "pool" and "reference_gap" not in changes:
            data.pop("reference_gap", None)
    for key, value in items.items():
        if key.startswith("pool."):
            pool = data.get("pool")
            data["pool"] = {**(pool if isinstance(pool, dict) else {}),
                            key.split(".", 1)[1]: value}
            continue
        table, index, field = _ITEM_KEY.match(key).groups()
        rows = data.get(table)
        if not isinstance(rows, list) or not rows:
            raise InputError(key, value, f"scene {data.get('name', '')!r} has no "
                             f"[[{table}]] to change")
        k = _row_index(rows, table, index, key, value)
        if not isinstance(rows[k], dict):
            raise InputError(f"{table}[{k}]", rows[k], "must be a table")
        rows[k] = {**rows[k], field: value}
    return data


def _row_index(rows: list[Any], table: str, index: str, key: str, value: Any) -> int:
    """The row ``index`` names: a number 0..n-1, or (a gel) its name."""
    if re.fullmatch(r"\s*-?[0-9]+\s*", index):  # ASCII digits only (str.isdigit takes "²")
        k = int(index)
        if not 0 <= k < len(rows):
            raise InputError(key, value, f"the scene has {len(rows)} {table} "
                             f"({table}[0] to {table}[{len(rows) - 1}])")
        return k
    names = [r.get("name") if isinstance(r, dict) else None for r in rows]
    if table == "gels" and index in names:
        return names.index(index)
    known = ", ".join(str(n) for n in names) if table == "gels" else "none: use an index"
    raise InputError(key, value, f"{index!r} names no row of [[{table}]] (by name: "
                     f"{known})")
