"""``prefetch(a, index)`` for numba kernels: a hint that brings the element ``a[index]``
(an integer for a 1D array, a tuple for more dimensions) into the caches. It loads nothing
into a register and nothing waits for it, so it neither faults nor changes a result; a
kernel issues it for memory it will read later (LLVM's ``llvm.prefetch``: a read, kept in
all cache levels)."""
from __future__ import annotations

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


@intrinsic
def prefetch(typingctx, a, index):
    """Prefetch ``a[index]``; ``index``: an integer, or a tuple of ``a.ndim`` integers."""
    if not isinstance(a, types.Array):
        return None
    if isinstance(index, types.Integer):
        n = 1
    elif isinstance(index, types.UniTuple) and isinstance(index.dtype, types.Integer):
        n = index.count
    else:
        return None
    if n != a.ndim:
        return None

    def codegen(context, builder, signature, args):
        aryty, idxty = signature.args
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = [args[1]] if n == 1 and isinstance(idxty, types.Integer) else cgutils.unpack_tuple(builder, args[1], n)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, idx, wraparound=False)
        i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]),
                                            "llvm.prefetch.p0i8")
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return types.void(a, index), codegen
