"""The hash of the engine's source files that a compiled kernel module inlines (a leaf: it
imports nothing of the package).

numba's cache of a function keys on the file that defines it, not on the files whose code it
inlines; so :mod:`~railslosh.engine.kernels` and :mod:`~railslosh.engine.kernels_local` carry the
hash of those files (``DEPENDS``) and compile without caching, with a warning, when it is stale
(tests/engine asserts it is current: after changing one of the files, set ``DEPENDS`` to
:func:`digest` of the module's list, which also renews the module's own cache).
"""

from __future__ import annotations

import hashlib
import warnings
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def digest(names) -> str:
    """sha256 (16 hex digits) of the engine's files ``names``, in order."""
    h = hashlib.sha256()
    for name in names:
        h.update((_HERE / name).read_bytes())
    return h.hexdigest()[:16]


def cache_ok(module: str, names, recorded: str) -> bool:
    """Whether ``module``'s recorded hash of ``names`` is current (warns once when not)."""
    if digest(names) == recorded:
        return True
    warnings.warn(
        f"{module}: DEPENDS is stale (a source it inlines changed); its kernels are compiled "
        "without caching",
        RuntimeWarning,
        stacklevel=2,
    )
    return False
