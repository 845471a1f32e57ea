"""What a cell counts: symbol and bit errors, strain and period statistics, the flags'
record and the soft output (:class:`CellTally`), a bounded sample of its first windows
(:class:`CellSample`), and a stored cell as flat numbers (:func:`summarize_cell`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.analysis.statistics import SymbolTally
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["FLAG_FIELDS", "CellSample", "CellTally", "cell_tally", "flag_summary",
           "summarize_cell", "symbol_labels"]


def symbol_labels(protocol: Protocol) -> Any:
    """The integer each symbol value carries under the protocol's codec (``None`` =
    natural binary): a codec may define ``symbol_labels()`` (e.g. Gray mapping)."""
    labels = getattr(protocol.codec_instance, "symbol_labels", None)
    return labels() if callable(labels) else None


class CellSample:
    r"""The bounded per-window sample of a cell (:attr:`SweepSettings.sample_windows`).

    Whole messages, the cell's first ones in the order it sends them (of chunk 0 for a
    chunked cell), are added until at least ``limit`` windows are kept, so the sample is
    at most ``limit + batch - 1`` windows and the same whoever computes the cell. Every
    message of the sample goes through :func:`hgchan.link.send_symbols` (with the first
    noise seed of the message): the batch path keeps no receiver events, and the eye
    diagram needs them; a cell on the per-message path reuses its transmissions.

    Per window: ``message`` (index in the cell), ``sent``, ``decided`` (-1: erased),
    ``strain`` (:math:`\hat E`), ``period`` (the window period; both ``None`` where there
    is none: JSON has no ``nan``, and ``None == None`` keeps samples comparable). Per
    period between successive receiver events (the eye diagram,
    :func:`hgchan.receiver.eye.eye_points`): ``eye_message``, ``eye_phase`` (time
    of its end within its slot), ``eye_period``, ``eye_symbol`` (the symbol of that slot,
    preamble included). ``reference_periods``: the decoder's, of the first message.
    """

    def __init__(self, limit: int):
        self.limit = int(limit)
        self.messages = 0
        self.data: dict[str, list[Any]] = {k: [] for k in (
            "message", "sent", "decided", "strain", "period", "eye_message", "eye_phase",
            "eye_period", "eye_symbol")}
        self.reference_periods: list[float] | None = None

    @property
    def windows(self) -> int:
        return len(self.data["sent"])

    @property
    def wanted(self) -> bool:
        """Whether another message goes into the sample."""
        return self.windows < self.limit

    def add(self, tx: Any) -> None:
        """Add one transmission (:class:`hgchan.link.Transmission`): its windows and
        its eye points."""
        from hgchan.receiver.eye import transmission_eye_points

        d, m = self.data, self.messages
        sent = np.asarray(tx.sent_symbols, dtype=int)
        d["message"] += [m] * sent.size
        d["sent"] += sent.tolist()
        d["decided"] += np.asarray(tx.decoded.symbols, dtype=int).tolist()
        d["strain"] += _json_floats(tx.decoded.strain)
        d["period"] += _json_floats(tx.decoded.periods)
        eye = transmission_eye_points(tx)
        d["eye_message"] += [m] * eye.phase.size
        d["eye_phase"] += eye.phase.tolist()
        d["eye_period"] += _json_floats(eye.period)
        d["eye_symbol"] += eye.symbol.tolist()
        if self.reference_periods is None:
            self.reference_periods = _json_floats(tx.decoded.reference_periods)
        self.messages += 1

    def to_record(self) -> dict[str, Any] | None:
        """The sample as stored (``None``: empty)."""
        if not self.windows:
            return None
        return {"windows": self.windows, "messages": self.messages,
                "source": "hgchan.link.send_symbols", **self.data,
                "reference_periods": self.reference_periods}


def _json_floats(values: Any) -> list[float | None]:
    """Floats as a list, ``None`` for the non-finite ones.

    >>> _json_floats([1.5, float("nan")])
    [1.5, None]
    """
    return [v if math.isfinite(v) else None for v in np.asarray(values, dtype=float).tolist()]


#: flag counts a cell stores (:class:`CellTally`), in the order of ``partial["flags"]``
FLAG_FIELDS = ("flag_windows", "flagged", "unflagged_errors", "flagged_right")


def cell_tally(scene: Scene, protocol: Protocol) -> Any:
    """The empty :class:`CellTally` of a cell: the protocol's bit labels, a soft histogram
    around the levels' strong-coupling periods (:meth:`SoftHistogram.around
    <hgchan.analysis.capacity.SoftHistogram.around>`)."""
    from hgchan.analysis.capacity import SoftHistogram
    from hgchan.analysis.statistics import bit_labels
    from hgchan.decoder import FormulaDecoder

    law = FormulaDecoder(scene, protocol)
    periods = []
    for e in protocol.levels:  # the cells' span only: e^0.5 either side of these
        try:
            periods.append(law.period_of_strain(float(e)))
        except InputError:
            periods.append(float("nan"))
    return CellTally(protocol.radix, labels=bit_labels(protocol.radix,
                                                       symbol_labels(protocol)),
                     soft=SoftHistogram.around(periods, protocol.radix))


@dataclass
class CellTally(SymbolTally):
    """A :class:`~hgchan.analysis.statistics.SymbolTally` that also counts how the
    per-window flags track the errors (:data:`FLAG_FIELDS`: windows judged, flagged
    ones, wrong decisions not flagged, flagged ones decided right; a window is flagged
    when its status is not ``"ok"``, :attr:`hgchan.link.Transmission.flagged`) and the
    soft output, the window period per sent level
    (:class:`~hgchan.analysis.capacity.SoftHistogram`). The batch path keeps no window
    status: its windows are not judged (``flag_windows`` counts the judged ones), but
    their periods are counted."""

    soft: Any = None
    flags: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        self.flags = np.zeros(len(FLAG_FIELDS), dtype=np.int64)

    def add(self, sent: Any, decoded: Any, strain_sent: Any = None,
            strain_estimate: Any = None, periods: Any = None, flagged: Any = None) -> None:
        """:meth:`SymbolTally.add`, the periods also into the soft histogram, and the
        message windows' flags (``None``: not judged)."""
        super().add(sent, decoded, strain_sent, strain_estimate, periods)
        if periods is not None and self.soft is not None:
            self.soft.add(sent, periods)
        if flagged is not None:
            wrong = np.asarray(decoded) != np.asarray(sent)
            flagged = np.asarray(flagged, dtype=bool)
            self.flags += [flagged.size, int(flagged.sum()), int(np.sum(wrong & ~flagged)),
                           int(np.sum(~wrong & flagged))]

    def partial(self) -> dict[str, Any]:
        out = super().partial()
        out["flags"] = self.flags.tolist()
        if self.soft is not None:
            out["soft"] = self.soft.to_record()
        return out

    def add_partial(self, partial: dict[str, Any]) -> None:
        """:meth:`SymbolTally.add_partial`; a partial stored before flags and soft counts
        existed adds none."""
        from hgchan.analysis.capacity import SoftHistogram

        super().add_partial({k: v for k, v in partial.items() if k not in ("flags", "soft")})
        if "flags" in partial:
            self.flags += np.asarray(partial["flags"], dtype=np.int64)
        if partial.get("soft") is not None and self.soft is not None:
            self.soft.merge(SoftHistogram.from_record(partial["soft"]))

    def to_record(self) -> dict[str, Any]:
        """:meth:`SymbolTally.to_record` with the flag counts (``None`` when no window
        was judged) and ``soft`` (the histogram's record, or ``None``)."""
        out = super().to_record()
        judged = int(self.flags[0]) > 0
        out.update({k: int(v) if judged else None for k, v in zip(FLAG_FIELDS, self.flags)})
        out["soft"] = None if self.soft is None else self.soft.to_record()
        return out


def summarize_cell(cell: dict[str, Any], ci: str = "wilson",
                   confidence: float = 0.95) -> dict[str, Any]:
    """A stored cell as flat numbers: params, counts, SER and BER with intervals."""
    from hgchan.analysis.statistics import binomial_interval

    ser = binomial_interval(cell["errors"], cell["symbols"], ci, confidence)
    ber = binomial_interval(cell["bit_errors"], cell["bits"], ci, confidence)
    return {**cell["params"], "symbols": cell["symbols"], "errors": cell["errors"],
            "erasures": cell["erasures"], "ser": ser.estimate, "ser_low": ser.low,
            "ser_high": ser.high, "bit_errors": cell["bit_errors"], "bits": cell["bits"],
            "ber": ber.estimate, "ber_low": ber.low, "ber_high": ber.high,
            "strain_err_mean": cell["strain_err_mean"],
            "strain_err_std": cell["strain_err_std"], "mean_period": cell["mean_period"],
            "messages": cell["messages"], "noise_seeds": cell["noise_seeds"],
            "wall_time": cell["wall_time"], "confusion": cell["confusion"],
            "cell_key": cell["cell_key"], "run_key": cell["run_key"], "ci": ci,
            **flag_summary(cell)}


def flag_summary(cell: dict[str, Any]) -> dict[str, Any]:
    """A stored cell's flag counts (:data:`FLAG_FIELDS`, ``None`` where not judged: the
    batch path, a file of schema < 5) and the shares: ``unflagged_error_share`` of the
    wrong decisions among the judged windows (wrong ones not flagged), and
    ``flagged_right_share`` of the flagged ones (decided right); ``None`` where a
    denominator is 0 or unknown.

    >>> flag_summary({"flag_windows": 10, "flagged": 4, "unflagged_errors": 1,
    ...               "flagged_right": 2})["unflagged_error_share"]
    0.3333333333333333
    """
    out = {k: cell.get(k) for k in FLAG_FIELDS}
    shares: dict[str, Any] = {"unflagged_error_share": None, "flagged_right_share": None}
    if out["flag_windows"]:
        flagged, missed, right = out["flagged"], out["unflagged_errors"], out["flagged_right"]
        wrong = missed + flagged - right
        shares = {"unflagged_error_share": missed / wrong if wrong else None,
                  "flagged_right_share": right / flagged if flagged else None}
    return {**out, **shares}
