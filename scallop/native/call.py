"""Calling a kernel by its address from numba-compiled code.

The address is an ordinary int64 argument, so the compiled loops that call kernels do not
depend on any one kernel: they are compiled once (and cached by numba), whatever the field.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_F64 = ir.DoubleType()
_KERNEL = ir.FunctionType(ir.VoidType(), [_F64, _F64.as_pointer(),
                                          ir.IntType(8).as_pointer().as_pointer(),
                                          _F64.as_pointer(), ir.IntType(32)])


@intrinsic
def kernel_call(typingctx, address, mode, t, y, inputs, out):
    """Call the kernel at ``address`` in ``mode`` (which output group it writes): (t, y
    (float64 array), inputs (int64 array of input addresses), out (float64 array))."""
    sig = types.void(address, mode, t, y, inputs, out)

    def codegen(context, builder, signature, args):
        address_v, mode_v, t_v, y_v, inputs_v, out_v = args
        _, mode_t, _, y_t, inputs_t, out_t = signature.args

        def data(ty, value):
            return context.make_array(ty)(context, builder, value).data

        fn = builder.inttoptr(address_v, _KERNEL.as_pointer())
        builder.call(fn, [t_v, builder.bitcast(data(y_t, y_v), _F64.as_pointer()),
                          builder.bitcast(data(inputs_t, inputs_v),
                                          ir.IntType(8).as_pointer().as_pointer()),
                          builder.bitcast(data(out_t, out_v), _F64.as_pointer()),
                          context.cast(builder, mode_v, mode_t, types.int32)])
        return context.get_dummy_value()

    return sig, codegen
