"""Backend selection of the engine: the compiled numba kernels or the numpy fallback."""

from __future__ import annotations

import os

BACKENDS = ("auto", "numba", "numpy")

_KERNELS = None
_LOCAL = None


def kernels():
    """The compiled kernels module (imported, and so compiled or loaded from cache, lazily)."""
    global _KERNELS
    if _KERNELS is None:
        from railslosh.engine import kernels as _k

        _KERNELS = _k
    return _KERNELS


def kernels_local():
    """The compiled kernels with the damage power by periods (lazily, as :func:`kernels`)."""
    global _LOCAL
    if _LOCAL is None:
        from railslosh.engine import kernels_local as _k

        _LOCAL = _k
    return _LOCAL


def numba_available() -> bool:
    if os.environ.get("RAILSLOSH_NO_NUMBA"):
        return False
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def use_numba(backend: str) -> bool:
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}")
    return backend == "numba" or (backend == "auto" and numba_available())
