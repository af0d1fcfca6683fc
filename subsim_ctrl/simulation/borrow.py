"""Borrowed arrays for the engine's compiled entry points: no reference counting inside.

numba counts references to every array it handles: each view (``state[0][b]``, ``sea[1][u]``)
and each array handed to a compiled callee takes and drops a reference on the array's memory
owner, an atomic add and an out-of-line call. The plant step makes dozens of such views and
calls per step; with the counting, a single case's tick loop ran 7.9 ms per 60 s of periscope
depth (2.9 ms in calm water), without it 6.0 ms (1.5 ms): the counting was a third of a calm
step. numba's own parallel loops already run their bodies on arrays without an owner.

:func:`borrowed` returns a tuple's arrays without their owner (the meminfo and the parent
object set to null, the data, shape and strides unchanged), so numba counts nothing for them
or their views. That is safe where the owner is kept alive for as long as the borrowed arrays
are used: the engine's kernels borrow their arguments, which the calling Python code holds for
the whole call, and return nothing that holds an array. Arrays made inside a kernel keep their
own owner (borrowing one would free it while in use).
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic


@intrinsic
def borrowed(typingctx, tup):
    """``tup`` (a tuple of arrays, numbers and booleans) with its arrays borrowed (no owner, so no
    reference counting); the numbers and booleans unchanged. Use only on arrays the caller keeps
    alive: a kernel's arguments. Any other member (a nested tuple, a list, a string) is a typing
    error: it would be handed back without the reference numba expects an intrinsic's result to
    hold, and released once too often."""
    if not (isinstance(tup, types.BaseTuple)
            and all(isinstance(m, (types.Array, types.Number, types.Boolean)) for m in tup.types)):
        return None
    sig = tup(tup)

    def codegen(context, builder, sig, args):
        value = args[0]
        for i, member in enumerate(sig.args[0].types):
            if isinstance(member, types.Array):
                arr = context.make_array(member)(context, builder, builder.extract_value(value, i))
                arr.meminfo = cgutils.get_null_value(arr.meminfo.type)
                arr.parent = cgutils.get_null_value(arr.parent.type)
                value = builder.insert_value(value, arr._getvalue(), i)
        return value

    return sig, codegen
