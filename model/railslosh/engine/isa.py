"""The instruction set the compiled kernels are built for (a leaf: it imports nothing of the
package).

numba compiles for the host CPU unless ``NUMBA_CPU_NAME`` (and ``NUMBA_CPU_FEATURES``) name
another; ``NUMBA_CPU_NAME=haswell NUMBA_CPU_FEATURES=`` builds AVX2 + FMA code on any x86-64
machine, ``NUMBA_CPU_NAME=skylake-avx512 NUMBA_CPU_FEATURES=`` AVX-512 code (which only an
AVX-512 machine can run).  :func:`target_isa` reads the same settings numba's code generator
does, without compiling anything, so that a kernel can fold its choices at compile time and
:mod:`railslosh.engine.stream` can pick the damage method measured fastest for that instruction
set (docs/engine.md).  numba's cache keys its entries on the target CPU name and features, so
the builds for two instruction sets do not mix.
"""

from __future__ import annotations

import functools

ISAS = ("avx512", "avx2", "other")

# LLVM CPU names with AVX-512 F and DQ (for a named CPU whose features are left to LLVM)
_AVX512_CPUS = (
    "skylake-avx512",
    "cascadelake",
    "cooperlake",
    "cannonlake",
    "icelake-client",
    "icelake-server",
    "tigerlake",
    "rocketlake",
    "sapphirerapids",
    "emeraldrapids",
    "graniterapids",
    "graniterapids-d",
    "diamondrapids",
    "znver4",
    "znver5",
    "x86-64-v4",
)
_AVX2_CPUS = (
    "haswell",
    "broadwell",
    "skylake",
    "alderlake",
    "raptorlake",
    "meteorlake",
    "arrowlake",
    "arrowlake-s",
    "lunarlake",
    "gracemont",
    "znver1",
    "znver2",
    "znver3",
    "x86-64-v3",
)


def _from_features(features: str) -> str:
    on = {f[1:] for f in features.split(",") if f.startswith("+")}
    if {"avx512f", "avx512dq"} <= on:
        return "avx512"
    if {"avx2", "fma"} <= on:
        return "avx2"
    return "other"


@functools.cache
def target() -> tuple[str, str, str]:
    """(isa, LLVM CPU name, feature string) of numba's compilation target."""
    import llvmlite.binding as ll
    from numba.core import config

    name = config.CPU_NAME or ll.get_host_cpu_name()
    if config.CPU_FEATURES is not None:
        features = config.CPU_FEATURES
    else:
        features = ll.get_host_cpu_features().flatten()
    if features:
        isa = _from_features(features)
    else:  # the features LLVM implies for the named CPU
        isa = "avx512" if name in _AVX512_CPUS else "avx2" if name in _AVX2_CPUS else "other"
    return isa, name, features


def target_isa() -> str:
    """``"avx512"``, ``"avx2"`` (with FMA) or ``"other"``: what the kernels are compiled for."""
    return target()[0]
