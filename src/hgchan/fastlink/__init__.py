"""The compiled link: many short messages through channel, receiver and decoder in one
compiled call, counts out (the batch path of sweeps).

- :mod:`hgchan.fastlink.batch`: which cells it can send (:func:`~hgchan.fastlink.batch.
  batch_unsupported`), their plan (:func:`~hgchan.fastlink.batch.batch_plan`), the call
  (:func:`~hgchan.fastlink.batch.send_batch`), and the loosest tolerance the decisions
  allow (:func:`~hgchan.fastlink.batch.margin_tolerance`);
- ``_batch``: the numba kernel (the reduced model's integrator core, the zero-crossing
  receiver and the formula decoders, compiled into one function).

It sits beside :mod:`hgchan.link` (the same pipeline, message by message), above the
stages it compiles (:mod:`hgchan.channel`, :mod:`hgchan.receiver`, :mod:`hgchan.decoder`),
and below :mod:`hgchan.analysis`, whose sweeps call it. Importing this package imports
nothing heavy.
"""

__all__: list[str] = []
