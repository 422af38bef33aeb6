"""What the machine has: its memory and cores, and sizes in words (no numpy; the DAG-time
configuration check uses it).

The size checks of the library (:func:`check_fits`) and of a study's configuration
(:mod:`railslosh.study.config.size`) refuse work whose memory estimate exceeds the
machine's physical memory, naming the estimate, before anything is allocated.
"""

from __future__ import annotations

import os

from railslosh.errors import ParameterError

#: bytes per station of a track on its grid and of one run's signals and forces along it
BYTES_PER_STATION = 32 * 8


def physical_memory() -> int | None:
    """Bytes of physical memory of this machine (None where the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):  # pragma: no cover - not POSIX
        return None


def cores() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def size(n: float) -> str:
    """Bytes in words: ``298.0 GiB``."""
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024:
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} PiB" if n < 1e4 else f"{n:.3g} PiB"


def check_fits(nbytes: float, what: str, hint: str, error=ParameterError) -> None:
    """``error`` if ``nbytes`` exceed the machine's memory: ``"{what} needs ~X of memory,
    more than this machine's Y; {hint}"``."""
    have = physical_memory()
    if have is not None and nbytes > have:
        raise error(f"{what} needs ~{size(nbytes)} of memory, more than this machine's "
                    f"{size(have)}; {hint}")  # fmt: skip
