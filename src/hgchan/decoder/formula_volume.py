"""The ``formula-volume`` decoder: the strong-coupling formula with the volume-weighted rate
(:class:`~hgchan.decoder.formula.FormulaDecoder` with ``weighting = "volume"``)."""

from __future__ import annotations

from hgchan.decoder.formula import FormulaDecoder


class FormulaVolumeDecoder(FormulaDecoder):
    """Invert the strong-coupling period with the volume-weighted coupling rate."""

    name = "formula-volume"
    weighting = "volume"
