"""The machine a benchmark ran on, for its JSON (no side effects: safe to import first)."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def _cpuinfo(key: str) -> str:
    """The first ``key`` line's value of /proc/cpuinfo ('' where there is none)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith(key):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def cpu_model() -> str:
    """The CPU's model name (the platform's processor or machine where /proc has none)."""
    return _cpuinfo("model name") or platform.processor() or platform.machine()


def cpu_info() -> dict:
    """Model, widest vector ISA (avx512, avx2 or other), cores and Python version."""
    flags = _cpuinfo("flags").split()
    isa = "avx512" if "avx512f" in flags else "avx2" if "avx2" in flags else "other"
    return {
        "model": cpu_model(),
        "isa": isa,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
    }
