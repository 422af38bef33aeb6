"""What SIMD the compiled streaming kernels of :mod:`railslosh.engine.kernels` really use, and
whether the CPU has AVX-512 (tests/engine and the benchmark check the kernels use the widest
vectors the CPU has)."""

from __future__ import annotations

import numba
from numba import types

from railslosh.engine.kernels import MAX_INPUTS, SIGNALS, _block, _block_u


def vector_width() -> int:
    """Widest SIMD register (bits) in the compiled streaming kernels -- the narrower of the
    fused one and the general one for the largest shape (4 states, 3 inputs, 6 signals): 512
    with zmm, 256 with ymm, 128 otherwise.  Numba does not keep the assembly of cached code,
    so this compiles uncached copies of the per-block kernels (seconds) and reads them."""
    f8, i8 = types.float64[::1], types.int64
    tail = (types.int64[::1], types.float64[:, :, ::1], types.int64)  # bos, bins, r0
    tags = tuple(types.Array(types.float64, d, "C") for d in (4, MAX_INPUTS, SIGNALS[-1]))
    widths = []
    shapes = (
        (_block, (f8, i8, f8, f8) + tail),
        (_block_u, (f8, *tags, types.float64[:, ::1]) + tail),
    )
    for fn, sig in shapes:
        probe = numba.njit(error_model="numpy")(fn.py_func)
        probe.compile(sig)
        asm = "\n".join(probe.inspect_asm().values())
        widths.append(512 if "%zmm" in asm else 256 if "%ymm" in asm else 128)
    return min(widths)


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
