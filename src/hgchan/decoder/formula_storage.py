"""The ``formula-storage`` decoder: the strong-coupling formula with the container-wide rate
of a gap that stores species, for the full model and the reduced model with lumped storage
(:class:`~hgchan.decoder.formula.FormulaDecoder` with ``weighting = "storage"``)."""

from __future__ import annotations

from hgchan.decoder.formula import FormulaDecoder


class FormulaStorageDecoder(FormulaDecoder):
    """Invert the strong-coupling period with the storing gap's container-wide rate."""

    name = "formula-storage"
    weighting = "storage"
