"""Borrowed views for compiled hot loops: an array's memory without numba's reference count.

numba counts the references to an array's memory: every view a kernel makes (``rows[k]``,
``row[0:3]``) and every array it hands to another compiled function takes an atomic increment
and a decrement. In the per-wheel path of a physics step those atomics cost as much as a
wheel's Magic Formula. `borrowed` gives the same array (data, shape, strides, type) with no
owner attached, so views of it and calls with it count nothing. A kernel borrows only arrays
its caller keeps alive for the whole call (the plant's own arrays, handed down as arguments),
and never returns or stores a borrowed array.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic
from numba.np.arrayobj import make_array


@intrinsic
def borrowed(typingctx, array):
    """The array ``array`` (any numba array type), not reference counted (module docstring)."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, signature, args):
        source = make_array(array)(context, builder, value=args[0])
        view = make_array(array)(context, builder)
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        view.nitems = source.nitems
        view.itemsize = source.itemsize
        view.data = source.data
        view.shape = source.shape
        view.strides = source.strides
        return view._getvalue()

    return array(array), codegen
