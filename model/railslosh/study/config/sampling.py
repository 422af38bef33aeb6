"""The sampling section of a study configuration: its checks and the design's levels and chunks.

Convergence-controlled sampling (``sampling.until_ci``, ``sampling.max_n``; docs/workflow.md):
the study analyses the design of n base samples, then of 2n, 4n, ... (the *levels*) until the
widest confidence interval of the total-order indices is below ``until_ci`` or n reaches
``max_n``.  The Sobol design of 2n starts with the design of n, so each level only adds runs:
the simulate chunks are those of the design of ``max_n`` (:func:`chunk_ranges`), and a level's
runs are the first ones, held by the first chunks (:func:`level_chunks`), shared by all
levels.  A study without ``until_ci`` has one level, n, and the chunks it always had.

Light on purpose (imported when the DAG is parsed): no numpy.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from railslosh.errors import UserError
from railslosh.study.methods import METHODS, method_of

#: sampling keys of the stopping rule: they choose the levels, not the rows of the design
STOPPING_KEYS = ("until_ci", "max_n")


def _power_of_two(n: int) -> bool:
    return n >= 2 and not n & (n - 1)


def check_sampling(sampling: Mapping, fail: Callable[[str], None]) -> None:
    """What the schema cannot say about ``sampling`` (the method's own checks, then those of
    the stopping rule); ``fail(message)`` raises."""
    method, n = method_of(sampling), int(sampling["n"])
    try:
        method.check(sampling)
    except UserError as exc:
        fail(str(exc))
    until, max_n = sampling.get("until_ci"), sampling.get("max_n")
    if until is None and max_n is None:
        return
    if not method.NESTED:
        key = "until_ci" if until is not None else "max_n"
        nested = ", ".join(m.NAME for m in METHODS.values() if m.NESTED)
        fail(
            f"sampling.{key}: only for method {nested} (the doubling of n reuses the runs of "
            f"the smaller design; a {method.NAME} design is not the prefix of a larger one)"
        )
    if until is None:
        fail("sampling.max_n: only with sampling.until_ci (the target it stops on)")
    if max_n is None:
        fail(
            "sampling.until_ci: needs sampling.max_n, the largest n to reach "
            f"(a power of two >= sampling.n = {n})"
        )
    max_n = int(max_n)
    if not _power_of_two(max_n) or max_n < n:
        fail(
            f"sampling.max_n = {max_n}: must be a power of two >= sampling.n = {n} "
            f"(e.g. {n * 8}, {n * 16})"
        )


def levels(cfg: Mapping) -> list[int]:
    """The base sample sizes the study may analyse: n, 2n, ..., max_n (just n without
    ``until_ci``)."""
    s = cfg["sampling"]
    n = int(s["n"])
    top = int(s["max_n"]) if s.get("until_ci") is not None else n
    out = [n]
    while out[-1] < top:
        out.append(out[-1] * 2)
    return out


def runs_per_base(cfg: Mapping) -> int:
    """Runs per base sample of the study's design (the method's ``runs_per_base``)."""
    s = cfg["sampling"]
    return method_of(s).runs_per_base(len(cfg["parameters"]), s)


def chunk_ranges(cfg: Mapping) -> list[tuple[int, int]]:
    """The run range [start, stop) of every simulate chunk: pieces of ``chunk_size`` of the
    design of the largest level (the last one may be shorter), as in a study of that n.
    Without ``until_ci`` these are the chunks 0..ceil(runs / chunk_size) - 1 of the design."""
    size, stop = int(cfg["chunk_size"]), levels(cfg)[-1] * runs_per_base(cfg)
    return [(s, min(s + size, stop)) for s in range(0, stop, size)]


def level_chunks(cfg: Mapping, n: int) -> int:
    """How many chunks (the first ones) hold the runs of the level of ``n`` base samples; the
    last may hold runs of the next levels too (the level's gather keeps its own)."""
    return -(-int(n) * runs_per_base(cfg) // int(cfg["chunk_size"]))


def level_sampling(cfg: Mapping, n: int) -> dict:
    """The sampling section of one level: that of a study with ``n`` base samples."""
    out = {k: v for k, v in cfg["sampling"].items() if k not in STOPPING_KEYS}
    out["n"] = int(n)
    return out
