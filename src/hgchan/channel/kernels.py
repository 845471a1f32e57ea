"""The compiled core of the channel models, for compiled code outside this package.

Code that calls the integrator core from numba functions of its own (the compiled link of
:mod:`hgchan.fastlink`) takes it from here, not from the private kernel modules:

- ``core``: the core's layout and codes (the control arrays ``ctl``/``ictl`` and their
  slots ``C_*``/``I_*``, the event kinds ``EV_*``, the results ``DONE``/``FAILED``, the
  buffer sizes), read as compile-time constants by the caller's kernels;
- ``reduced_kernel``: the reduced model's kernel (``advance``, ``advance_noisy`` with its
  ``.inlined`` variant, ``workspace``);
- :func:`stamp_cached`: the cache stamp of a kernel module (the digest of every channel
  kernel source, :data:`KERNEL_SOURCES`): a module whose compiled code calls the core calls
  ``stamp_cached(globals())`` at its end, so that an edit of the core recompiles it
  (numba's own stamp covers the module's own file).

Importing this module imports numba and compiles nothing.
"""

from __future__ import annotations

from hgchan.channel import _reduced_kernel as reduced_kernel
from hgchan.channel import _rodas as core
from hgchan.channel._cache import KERNEL_SOURCES, stamp_cached

__all__ = ["KERNEL_SOURCES", "core", "reduced_kernel", "stamp_cached"]
