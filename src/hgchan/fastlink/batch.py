"""Batch path of the reduced channel for symbol-error-rate work (Python side).

:func:`batch_plan` checks that a cell can take the compiled path of
:mod:`hgchan.fastlink._batch` and tabulates what the kernel needs (strain levels and their
compressed equilibria, the formula decoder's decision thresholds, the integrator's options);
:func:`send_batch` sends many messages through it in one call and returns counts only.

The batch path gives the same window periods and decisions as
:func:`hgchan.link.send_symbols` on the same symbols (tested); it covers the reduced model
with instant swelling, no measurement noise nor any other observation model of
:mod:`hgchan.receiver.sensor` (with them the receiver sees camera frames, not the events:
the caller falls back to the per-message path), the ``zero-crossing`` receiver
with the median estimator and a known frame (``sync = "known"``), and the formula decoders (``formula``, ``formula-volume``,
``formula-storage``; the ``calibrated`` one learns per message: per-message path). Chemical
noise is supported (each message its seed). A message in which the receiver gel slides
(Filippov mode) is returned to the caller, which sends it through the per-message path.

The strain estimate in the statistics (``strain_err_mean``) is interpolated in a
4001-point table of the formula instead of polished by Brent's method: within ~1e-6 of
the per-message value; decisions use the exact formula periods at the decision boundaries.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.errors import InputError, NumericalError

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["MARGIN_LADDER", "BatchPlan", "BatchResult", "MarginTolerance", "batch_plan",
           "batch_unsupported", "margin_tolerance", "send_batch"]

#: points of the formula table the strain statistics interpolate in
STRAIN_TABLE_POINTS = 4001


@dataclass
class BatchResult:
    """Counts of the messages one :func:`send_batch` call tallied (module docstring).

    The counts are those of :class:`hgchan.analysis.statistics.SymbolTally`, which the
    compiled path fills in arrays (``_batch.K_*``, ``_batch.S_*``) instead of calling its
    :meth:`~hgchan.analysis.statistics.SymbolTally.add`; :meth:`partial` hands them over in
    that class's format, so a tally takes them with ``add_partial`` (this module stays below
    ``analysis`` and does not import it).
    """

    confusion: np.ndarray
    messages: int = 0
    symbols: int = 0
    errors: int = 0
    bit_errors: int = 0
    strain_n: int = 0
    strain_sum: float = 0.0
    strain_sumsq: float = 0.0
    period_n: int = 0
    period_sum: float = 0.0
    #: index of the first message not tallied (all of them: ``len(messages)``)
    next_message: int = 0
    #: whether that message was left for the per-message path (its receiver gel slides)
    fallback: bool = False
    decided: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    periods: np.ndarray = field(default_factory=lambda: np.empty(0))

    def partial(self) -> dict[str, Any]:
        """The counts as :meth:`SymbolTally.partial
        <hgchan.analysis.statistics.SymbolTally.partial>` gives them (its ``SUMS`` and the
        confusion matrix), for :meth:`~hgchan.analysis.statistics.SymbolTally.add_partial`.

        >>> r = BatchResult(np.zeros((2, 3), dtype=np.int64), messages=1, bit_errors=2)
        >>> sorted(r.partial())[:3], r.partial()["bit_errors"]
        (['bit_errors', 'confusion', 'messages'], 2)
        """
        return {"confusion": self.confusion, "bit_errors": self.bit_errors,
                "strain_n": self.strain_n, "strain_sum": self.strain_sum,
                "strain_sumsq": self.strain_sumsq, "period_n": self.period_n,
                "period_sum": self.period_sum, "messages": self.messages}


@dataclass
class BatchPlan:
    """What :func:`hgchan.fastlink._batch.run_messages` needs for one scene and protocol."""

    scene: Any
    protocol: Any
    args: dict[str, Any]
    thresholds: np.ndarray
    slot: float


def _receiver_reason(receiver: str, options: dict[str, Any]) -> str | None:
    if receiver != "zero-crossing":
        return f"receiver {receiver!r} (the batch path has the zero-crossing receiver)"
    if options.get("estimator", "median") != "median":
        return "the receiver's estimator is not the median"
    unknown = set(options) - {"estimator", "settle_time", "mean_window", "hysteresis"}
    if unknown:
        return f"receiver options {sorted(unknown)}"
    return None


def batch_unsupported(scene: Scene, protocol: Protocol, decoder: str = "formula", *,
                      model: str | None = None, receiver: str = "zero-crossing",
                      receiver_options: dict[str, Any] | None = None,
                      sync: str = "known") -> str | None:
    """Why the batch path cannot send this cell (``None``: it can)."""
    from hgchan.channel import channel_for
    from hgchan.decoder import make_decoder
    from hgchan.decoder.formula import FormulaDecoder

    try:
        name = channel_for(scene, model).name
    except InputError as err:
        return err.message
    if name != "reduced":
        return f"the {name} model (the batch path has the reduced model)"
    if scene.swelling != "instant":
        return f"swelling = {scene.swelling!r} (the receiver width is not two-level)"
    if scene.measurement_noise > 0:
        return "measurement noise (the receiver sees noisy frames, not the events)"
    from hgchan.receiver.sensor import active_observation

    observed = active_observation(scene)
    if observed:
        return (f"{', '.join(observed)} (the receiver sees the camera's frames, not the "
                "events)")
    reason = _receiver_reason(receiver, dict(receiver_options or {}))
    if reason:
        return reason
    if sync != "known":
        return f"sync {sync!r} (the batch path knows the frame start and clock)"
    dec = make_decoder(decoder, scene, protocol)
    if not isinstance(dec, FormulaDecoder) or type(dec).decode is not FormulaDecoder.decode \
            or dec.needs_preamble:
        return f"decoder {decoder!r} (the batch path has the formula decoders)"
    return None


def _decision_tables(scene: Scene, protocol: Protocol, decoder: str) -> Any:
    """``(thresholds, direction, order, tab_T, tab_E)`` or a reason string."""
    from hgchan.decoder import make_decoder
    from hgchan.physics.periods import tabulate_period

    dec = make_decoder(decoder, scene, protocol)
    grid, values = tabulate_period(dec.period_of_strain)  # invert_period's own table
    if grid.size < 2:
        return "the formula has no period on [0, 0.99]"
    step = np.diff(values)
    if not (np.all(step < 0) or np.all(step > 0)) or grid.size != np.flatnonzero(
            np.isfinite(values)).size or np.any(np.diff(grid) > 1.5 * (grid[1] - grid[0])):
        return "the formula period is not monotone on one interval of E"
    direction = 1.0 if step[0] > 0 else -1.0
    levels = np.asarray(protocol.levels, dtype=float)
    order = np.argsort(levels, kind="stable")
    srt = levels[order]
    if np.any(np.diff(srt) <= 0):
        return "two symbols share a strain level"
    mids = 0.5 * (srt[1:] + srt[:-1])
    if np.any(mids <= grid[0]) or np.any(mids >= grid[-1]):
        return "a decision boundary lies outside the formula's range"
    thresholds = np.array([dec.period_of_strain(float(m)) for m in mids])
    fine_E, fine_T = tabulate_period(dec.period_of_strain, E_max=float(grid[-1]),
                                     n_grid=STRAIN_TABLE_POINTS)
    fine_E, fine_T = fine_E[fine_E >= grid[0]], fine_T[fine_E >= grid[0]]
    if direction < 0:
        fine_E, fine_T = fine_E[::-1], fine_T[::-1]
    return (thresholds, direction, order.astype(np.int64), np.ascontiguousarray(fine_T),
            np.ascontiguousarray(fine_E))


def batch_plan(scene: Scene, protocol: Protocol, decoder: str = "formula", *,
               rtol: float = 1e-5, atol: float = 1e-8, model: str | None = None,
               settle_periods: int = 1, receiver: str = "zero-crossing",
               receiver_options: dict[str, Any] | None = None,
               labels: np.ndarray | None = None, sync: str = "known") -> BatchPlan | str:
    """The plan of the batch path for one cell, or the reason it cannot take it."""
    from hgchan.channel.kernels import reduced_kernel as k
    from hgchan.channel.integrator import ChunkedRun
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.numeric import bit_labels
    from hgchan.physics.compression import compressed_polymer_fraction
    from hgchan.receiver.base import check_settle_periods

    reason = batch_unsupported(scene, protocol, decoder, model=model, receiver=receiver,
                               receiver_options=receiver_options, sync=sync)
    if reason:
        return reason
    tables = _decision_tables(scene, protocol, decoder)
    if isinstance(tables, str):
        return tables
    thresholds, direction, order, tab_T, tab_E = tables
    ropts = dict(receiver_options or {})
    from hgchan.receiver import make_receiver

    rx = make_receiver(receiver, settle_periods=settle_periods, **ropts)  # validates
    channel = ReducedChannel(scene, rtol=rtol, atol=atol, record=False)
    levels = np.asarray(protocol.levels, dtype=float)
    lo = np.array([compressed_polymer_fraction(float(e), 1.0, scene.m) for e in levels])
    hi = np.array([compressed_polymer_fraction(float(e), scene.Phi_inf, scene.m)
                   for e in levels])
    y0 = channel.initial_state.copy()
    p0 = channel.parameters(float(levels[0]))
    modes0 = np.array([1 if y0[1 + 2 * g] > scene.Y_star else 0 for g in range(2)],
                      dtype=np.int64)
    slot = float(protocol.dtau + protocol.guard)
    # the core's options exactly as the per-message path sets them
    run = ChunkedRun(k.advance, y0, p0, modes0, k.workspace(4),
                     (np.array([0.0, slot]), levels[:1], lo[:1], hi[:1]), rec_width=8,
                     h0=min(1e-3, 1e-3 * slot), rtol=channel.rtol, atol=channel.atol,
                     merge_tol=channel.merge_tol, noise_dt=channel.noise_dt, record=False,
                     jumps=True, noisy=scene.chemical_noise > 0)
    if labels is None:
        labels = bit_labels(len(levels))
    args = dict(lv_E=levels, lv_lo=lo, lv_hi=hi, slot=slot, guard=float(protocol.guard),
                settle_periods=int(check_settle_periods(settle_periods)),
                settle_time=float(getattr(rx, "settle_time", 0.0)), p0=run.p, y0=run.y,
                modes0=run.modes, opts=run.opts, flags=int(run.flags),
                thresholds=np.ascontiguousarray(thresholds, dtype=float),
                direction=float(direction), order=order, tab_T=tab_T, tab_E=tab_E,
                labels=np.ascontiguousarray(labels, dtype=np.int64))
    return BatchPlan(scene, protocol, args, thresholds, slot)


def send_batch(plan: BatchPlan, messages: Sequence[np.ndarray], seeds: Sequence[int] = (),
               *, stop_errors: int = 2**62, keep: bool = False) -> BatchResult:
    """Send ``messages`` (arrays of symbols) through the batch path; counts come back.

    Args:
        seeds: the chemical-noise seed of each message (default: the scene's seed).
        stop_errors: stop after the message at which the errors reach this many.
        keep: also return the per-window decisions and periods (tests).

    Raises:
        NumericalError: the integration of a message failed (as the per-message path).
    """
    from hgchan.channel.kernels import reduced_kernel
    from hgchan.fastlink import _batch
    from hgchan.channel.integrator import FAILURES, announce_compile

    lengths = np.array([len(m) for m in messages], dtype=np.int64)
    starts = np.zeros(lengths.size + 1, dtype=np.int64)
    np.cumsum(lengths, out=starts[1:])
    symbols = (np.concatenate([np.asarray(m, dtype=np.int64) for m in messages])
               if len(messages) else np.empty(0, dtype=np.int64))
    if len(seeds):
        seed_arr = np.asarray(seeds, dtype=np.int64)
    else:
        seed_arr = np.full(lengths.size, plan.scene.seed, dtype=np.int64)
    radix = plan.args["lv_E"].shape[0]
    confusion = np.zeros((radix, radix + 1), dtype=np.int64)
    counts = np.zeros(_batch.N_COUNTS, dtype=np.int64)
    sums = np.zeros(_batch.N_SUMS)
    total = int(starts[-1])
    decided = np.full(total if keep else 0, -2, dtype=np.int64)
    periods = np.full(total if keep else 0, np.nan)
    a = plan.args
    h0 = min(1e-3, 1e-3 * plan.slot)
    call = (symbols, starts, seed_arr, a["lv_E"], a["lv_lo"], a["lv_hi"], a["slot"],
            a["guard"], a["settle_periods"], a["settle_time"], a["p0"], a["y0"], a["modes0"],
            a["opts"], h0, a["flags"], a["thresholds"], a["direction"], a["order"],
            a["tab_T"], a["tab_E"], a["labels"], int(stop_errors), confusion, counts, sums,
            decided, periods, reduced_kernel.workspace(a["y0"].shape[0]))
    announce_compile(_batch.run_messages, call, "the batch kernel")
    nxt = int(_batch.run_messages(*call))
    if counts[_batch.K_STATUS] != 0:
        var = int(counts[_batch.K_FAIL_VAR])
        names = ("X1", "Y1", "X2", "Y2")
        raise NumericalError(plan.scene.name, float(sums[_batch.S_FAIL_T]),
                             names[var] if 0 <= var < 4 else "state",
                             FAILURES[int(counts[_batch.K_STATUS])])
    K = _batch
    return BatchResult(
        confusion=confusion, messages=int(counts[K.K_MESSAGES]),
        symbols=int(counts[K.K_SYMBOLS]), errors=int(counts[K.K_ERRORS]),
        bit_errors=int(counts[K.K_BIT_ERRORS]), strain_n=int(counts[K.K_STRAIN_N]),
        strain_sum=float(sums[K.S_STRAIN]), strain_sumsq=float(sums[K.S_STRAIN_SQ]),
        period_n=int(counts[K.K_PERIOD_N]), period_sum=float(sums[K.S_PERIOD]),
        next_message=nxt, fallback=bool(counts[K.K_FALLBACK]), decided=decided,
        periods=periods)


#: tolerances :func:`margin_tolerance` tries, loosest first
MARGIN_LADDER = (3e-2, 2e-2, 1e-2, 5e-3, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5)


@dataclass(frozen=True)
class MarginTolerance:
    """What :func:`margin_tolerance` chose and why (periods in tau)."""

    rtol: float
    margin: float
    period_error: float
    safety: float
    tight: float

    def text(self) -> str:
        return (f"rtol {self.rtol:g} from the decision margin: the smallest distance of a "
                f"window period to a decision boundary is {self.margin:.3g} tau, the "
                f"period error at that rtol {self.period_error:.2g} tau (vs rtol "
                f"{self.tight:g}; at most 1/{self.safety:g} of the margin)")


def margin_tolerance(scene: Scene, protocol: Protocol, decoder: str = "formula", *,
                     symbols: int = 24, tight: float = 1e-8, safety: float = 10.0,
                     seed: int = 0) -> MarginTolerance | str:
    r"""The loosest tolerance of :data:`MARGIN_LADDER` whose window periods stay within
    ``margin / safety`` of those at ``tight``, for SER work; or why the batch path cannot
    measure it.

    The *margin* is the smallest distance :math:`\min_k \min_j |T_k - T^{thr}_j|` of the
    window periods :math:`T_k` of a random message of ``symbols`` symbols (at ``tight``)
    to the decision boundaries :math:`T^{thr}_j` (the formula period at the midpoints
    between levels); the *period error* at a tolerance is :math:`\max_k |T_k(r) - T_k|`
    (a window that gains or loses its period counts as infinite). A decision can only
    change where the error reaches the margin, so at ``safety`` >= 10 the decisions at the
    chosen tolerance are those at the tight one on this message, and (the period error
    being a smooth function of the strain history) on messages like it.

    Limitation: the margin bounds decisions between levels, not whether a window keeps
    its crossings. Near the erasure edge (two or three crossings per window) a crossing
    close to a window edge can move across it: at Q = 0.03, dtau = 100 one window in 40
    changed between an erasure and a decision from rtol 1e-2 to 1e-7. Measure the margin
    at the cells it is used for.
    """
    plan = batch_plan(scene, protocol, decoder, rtol=tight, atol=tight * 1e-3)
    if isinstance(plan, str):
        return plan
    msg = np.random.default_rng(seed).integers(0, len(protocol.levels), symbols)
    ref = send_batch(plan, [msg], keep=True).periods
    finite = np.isfinite(ref)
    if not finite.any() or plan.thresholds.size == 0:
        return "no window of the test message has a period"
    margin = float(np.min(np.abs(ref[finite, None] - plan.thresholds[None, :])))
    for rtol in MARGIN_LADDER:
        trial = batch_plan(scene, protocol, decoder, rtol=rtol, atol=rtol * 1e-3)
        got = send_batch(trial, [msg], keep=True).periods  # type: ignore[arg-type]
        if not np.array_equal(np.isfinite(got), finite):
            continue
        err = float(np.max(np.abs(got[finite] - ref[finite])))
        if err * safety <= margin:
            return MarginTolerance(rtol, margin, err, safety, tight)
    return MarginTolerance(MARGIN_LADDER[-1], margin, float("nan"), safety, tight)
