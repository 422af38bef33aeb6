"""LLVM intrinsics of the compiled kernels (:mod:`railslosh.engine.kernels`): float64 <-> int64
bit casts, a logical right shift of int64 (vpsrlq, which AVX2 has packed, unlike the arithmetic
one), a fused multiply-add (llvm.fma, vfmadd) and the request for 512-bit vectors.

They act at code generation: numba's cache of a kernel keys on the kernel's own file, so after
changing this file clear ``model/railslosh/engine/__pycache__/*.nb[ic]`` (the kernels_local
hash, ``DEPENDS``, includes it).
"""

from __future__ import annotations

import warnings

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic


@intrinsic
def _f2i(typingctx, x):
    """Bit pattern of a float64 as int64."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def _i2f(typingctx, i):
    """float64 with the given int64 bit pattern."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def _lshr(typingctx, i, s):
    """i >> s as unsigned 64 bits (a logical shift: zeros in from the left)."""
    sig = types.int64(types.int64, types.int64)

    def codegen(context, builder, signature, args):
        return builder.lshr(args[0], args[1])

    return sig, codegen


@intrinsic
def _fma(typingctx, a, b, c):
    """a * b + c rounded once (llvm.fma; vectorises to vfmadd)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fty = ir.FunctionType(d, [d, d, d])
        fn = cgutils.get_or_insert_function(builder.module, fty, "llvm.fma.f64")
        return builder.call(fn, args)

    return sig, codegen


_WIDE = '"prefer-vector-width"="512"'


@intrinsic
def _prefer_wide_vectors(typingctx):
    """Mark the function being compiled with prefer-vector-width=512 (no code)."""
    sig = types.void()

    def codegen(context, builder, signature, args):
        attrs = builder.function.attributes
        try:  # llvmlite's attribute set only knows enum attributes: extend this instance's
            attrs._known = frozenset(attrs._known) | {_WIDE}
            attrs.add(_WIDE)
        except (AttributeError, TypeError, ValueError) as exc:  # pragma: no cover
            warnings.warn(
                f"railslosh: cannot ask LLVM for 512-bit vectors ({exc}); the "
                "kernel keeps LLVM's default width",
                RuntimeWarning,
                stacklevel=1,
            )
        return context.get_dummy_value()

    return sig, codegen
