"""``--isa avx2|avx512`` of the benchmarks: numba reads ``NUMBA_CPU_NAME`` / ``_FEATURES`` once,
at import, so importing this module (before anything imports numba) sets them from the command
line; ``native`` (or no ``--isa``) leaves numba's target the host CPU."""

from __future__ import annotations

import os
import sys

ISA_CPUS = {"avx2": "haswell", "avx512": "skylake-avx512"}


def requested(argv) -> str | None:
    for i, a in enumerate(argv):
        if a.startswith("--isa="):
            return a.split("=", 1)[1]
        if a == "--isa" and i + 1 < len(argv):
            return argv[i + 1]
    return None


if requested(sys.argv) in ISA_CPUS:
    os.environ["NUMBA_CPU_NAME"] = ISA_CPUS[requested(sys.argv)]
    os.environ["NUMBA_CPU_FEATURES"] = ""  # the features LLVM implies for that CPU
