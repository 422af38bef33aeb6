"""Logging for batch jobs: one log file per job, progress lines, no half-written output.

Used by the workflow scripts; plain Python, no Snakemake.
"""

from __future__ import annotations

import contextlib
import logging
import sys
import time
import traceback
from pathlib import Path

from railslosh.errors import UserError


def process_usage() -> str:
    """This process's CPU seconds since it started (Python's start-up and imports included:
    a job's whole cost in core-seconds) and its peak resident memory, in words:
    ``process 3.2 s CPU, peak 312 MiB`` (``resource.getrusage``; "" where it is missing)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return ""
    use = resource.getrusage(resource.RUSAGE_SELF)
    peak = use.ru_maxrss * (1 if sys.platform == "darwin" else 1024)  # macOS: bytes
    return f"process {use.ru_utime + use.ru_stime:.1f} s CPU, peak {peak / 2**20:.0f} MiB"


@contextlib.contextmanager
def job_log(path: str | None, name: str):
    """Log to ``path`` (and stderr) for the duration of a job.

    Its last line says how long the job's body took and what the whole process cost
    (:func:`process_usage`: ``benchmarks/overhead.py`` sums it per rule).
    A :class:`UserError` is logged as one line and the process exits with status 1;
    any other exception is logged with its traceback and re-raised.
    """
    logger = logging.getLogger("railslosh")
    logger.setLevel(logging.INFO)
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(path, mode="w"))
    fmt = logging.Formatter(f"%(asctime)s {name}: %(message)s", "%H:%M:%S")
    for h in handlers:
        h.setFormatter(fmt)
        logger.addHandler(h)
    logging.captureWarnings(True)
    t0 = time.perf_counter()
    try:
        yield logger
        logger.info("done in %.1f s (%s)", time.perf_counter() - t0, process_usage())
    except UserError as exc:
        logger.error("error: %s", exc)
        sys.exit(1)
    except Exception:
        logger.error("failed:\n%s", traceback.format_exc())
        raise
    finally:
        for h in handlers:
            logger.removeHandler(h)
            h.close()
