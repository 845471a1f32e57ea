r"""Borrowed arrays: the integrator core's way round numba's reference counting.

numba counts references to every array a compiled function binds: each argument of a call,
each array an inlined helper receives and each element taken out of a tuple costs an atomic
increment and decrement of the array's *meminfo* (its reference-counted owner). For the
4-state reduced model those atomics cost more than the arithmetic of a RODAS4 step (measured:
494 ns per step with them, 340 ns borrowed, 256 ns for the same arithmetic written in one
function). numba skips the count when the meminfo is null, as it is for views of foreign
memory (:func:`numba.carray`).

:func:`borrowed` returns the same array (data, shape, strides) with a null meminfo, or a
tuple of such arrays for a tuple. The borrowed array does not keep its memory alive: it is
valid only while the original is referenced elsewhere. The core borrows only

- its own arguments, which the caller holds for the whole call, and
- scratch arrays it allocates itself and keeps referenced until it returns
  (:func:`hgchan.channel._rodas` ends with a use of each).

Nothing borrowed is returned or stored.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic


def _borrow_array(context, builder, aryty, value):
    src = context.make_array(aryty)(context, builder, value=value)
    out = context.make_array(aryty)(context, builder)
    out.meminfo = cgutils.get_null_value(out.meminfo.type)
    out.parent = cgutils.get_null_value(out.parent.type)
    out.nitems = src.nitems
    out.itemsize = src.itemsize
    out.data = src.data
    out.shape = src.shape
    out.strides = src.strides
    return out._getvalue()


@intrinsic
def borrowed(typingctx, x):
    """``x`` (an array, or a tuple of arrays) with its reference counting switched off.

    Only for arrays that something else keeps alive (module docstring).
    """
    if isinstance(x, types.Array):
        def codegen(context, builder, signature, args):
            return _borrow_array(context, builder, x, args[0])
        return x(x), codegen
    if isinstance(x, types.BaseTuple) and all(isinstance(t, types.Array) for t in x):
        def codegen_tuple(context, builder, signature, args):
            items = [_borrow_array(context, builder, t, builder.extract_value(args[0], i))
                     for i, t in enumerate(x)]
            return context.make_tuple(builder, x, items)
        return x(x), codegen_tuple
    return None
