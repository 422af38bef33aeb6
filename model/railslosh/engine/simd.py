"""What SIMD the compiled streaming kernels of :mod:`railslosh.engine.kernels` really use, and
whether the CPU has AVX-512 (tests/engine and the benchmark check the kernels use the widest
vectors the CPU has, and that their loops, the damage power's included, have no scalar
int <-> float conversion: on AVX2 the power's exponent is formed with packed 64-bit integer
operations, docs/engine.md)."""

from __future__ import annotations

import functools
import re

import numba
from numba import types

from railslosh.engine.kernels import MAX_INPUTS, SIGNALS, _block, _block_u

# scalar conversions between the integer and the float registers, and lane extracts/inserts of
# 64-bit integers: what a loop the vectoriser could not pack (or packed by scalar pieces) shows
_SCALAR = re.compile(r"^\s+(v?cvt(?:t?sd2si|si2sd)q?|vpextrq|vpinsrq)\b", re.M)


@functools.cache
def kernel_asm() -> dict[str, str]:
    """Assembly of the per-block kernels (the fused one, and the general one for the largest
    shape: 4 states, 3 inputs, 6 signals), for numba's current target.  Numba does not keep the
    assembly of cached code, so this compiles uncached copies (seconds)."""
    f8, i8 = types.float64[::1], types.int64
    tail = (types.int64[::1], types.float64[:, :, ::1], types.int64)  # bos, bins, r0
    tags = tuple(types.Array(types.float64, d, "C") for d in (4, MAX_INPUTS, SIGNALS[-1]))
    shapes = {
        "block": (_block, (f8, i8, f8, f8) + tail),
        "block_u": (_block_u, (f8, *tags, types.float64[:, ::1]) + tail),
    }
    out = {}
    for name, (fn, sig) in shapes.items():
        probe = numba.njit(error_model="numpy")(fn.py_func)
        probe.compile(sig)
        out[name] = "\n".join(probe.inspect_asm().values())
    return out


def _width(asm: str) -> int:
    return 512 if "%zmm" in asm else 256 if "%ymm" in asm else 128


def vector_width() -> int:
    """Widest SIMD register (bits) in the compiled streaming kernels -- the narrower of the
    fused one and the general one: 512 with zmm, 256 with ymm, 128 otherwise."""
    return min(_width(a) for a in kernel_asm().values())


def scalar_conversions() -> dict[str, int]:
    """Per kernel, the scalar int <-> float conversions and 64-bit lane extracts/inserts in its
    code (0: every loop, the power's included, runs on packed registers)."""
    return {name: len(_SCALAR.findall(a)) for name, a in kernel_asm().items()}


def cpu_has_avx512() -> bool:
    """Whether the CPU numba compiles for has AVX-512F: the host's, unless
    ``NUMBA_CPU_FEATURES`` names other features (numba then compiles for those; with only
    ``NUMBA_CPU_NAME`` set it keeps the host's features, so AVX-512 where the host has it)."""
    from numba.core import config

    if config.CPU_FEATURES is not None:
        features = config.CPU_FEATURES
    else:
        import llvmlite.binding as llvm  # LLVM's host CPU features include AVX-512F

        features = llvm.get_host_cpu_features().flatten()
    return "+avx512f" in features.split(",")
