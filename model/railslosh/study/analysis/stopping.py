"""Convergence-controlled sampling: has a level of the design met its confidence target?

A study with ``sampling.until_ci`` analyses the Sobol design of n, 2n, 4n, ... base samples
(the levels, :mod:`railslosh.study.config.sampling`) and stops at the first level whose
widest confidence interval of a total-order index -- ``ST_conf``, the half-width of the
bootstrap interval at ``analysis.conf_level``, of every analysed output and parameter on every
track -- is below ``until_ci``, or at ``max_n`` (docs/workflow.md).  :func:`level_decision`
judges one level from its indices; :func:`stopping_lines` writes the report's section from
the decisions of the levels up to the one where the study stopped.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

from railslosh.io.markdown import md_table


def widest_ci(indices: Mapping[str, object]) -> dict:
    """The widest ``ST_conf`` over the analysed outputs (an output refused by the analysis
    has none) and parameters of every track: ``{ci, output, parameter, track}``.  A missing
    interval (NaN) of an analysed output counts as infinitely wide."""
    widest = None
    for track, ind in indices.items():
        refused = set(json.loads(ind.attrs.get("refused", "{}")))
        conf = ind["ST_conf"].transpose("output", "parameter")
        for i, out in enumerate(conf["output"].values):
            if str(out) in refused:
                continue
            for j, par in enumerate(conf["parameter"].values):
                v = float(conf.values[i, j])
                v = v if math.isfinite(v) else math.inf
                if widest is None or v > widest["ci"]:
                    widest = {"ci": v, "output": str(out), "parameter": str(par), "track": track}
    if widest is None:
        raise ValueError("no analysed output: no confidence interval to stop on")
    return widest


def level_decision(indices: Mapping[str, object], *, n: int, until_ci: float) -> dict:
    """The decision of one level: its n, the widest interval and whether it is below
    ``until_ci`` (``met``).  Whether the study stops there (met, or n = max_n) is for the
    workflow to say, so that raising max_n does not change a level's decision."""
    first = next(iter(indices.values()))
    widest = widest_ci(indices)
    return {
        "n": int(n),
        "until_ci": float(until_ci),
        "conf_level": float(first.attrs.get("conf_level", 0.95)),
        "widest": {**widest, "ci": widest["ci"] if math.isfinite(widest["ci"]) else None},
        "met": bool(widest["ci"] < until_ci),
    }


def _ci(widest: Mapping) -> float:
    return math.inf if widest["ci"] is None else float(widest["ci"])


def stopping_reason(decisions: Sequence[Mapping]) -> str:
    """One sentence: where the doubling stopped and why, from the decisions of the levels
    n, 2n, ... up to the last one (where it stopped)."""
    last = decisions[-1]
    w = last["widest"]
    where = f"output `{w['output']}` (parameter `{w['parameter']}`) on track `{w['track']}`"
    conf = f"{last['conf_level']:.0%}"
    if last["met"]:
        return (
            f"Met the target at n = {last['n']}: the widest {conf} confidence interval of ST "
            f"(half-width ST_conf) is {_ci(w):.4f} < until_ci = {last['until_ci']:g}, for {where}."
        )
    return (
        f"Stopped at max_n = {last['n']} without meeting the target: the widest "
        f"{conf} confidence interval of ST (half-width ST_conf) is {_ci(w):.4f} >= until_ci = "
        f"{last['until_ci']:g}, for {where}."
    )


def stopping_lines(decisions: Sequence[Mapping], max_n: int) -> list[str]:
    """The report's section on convergence-controlled sampling (Markdown lines)."""
    first = decisions[0]
    md = [
        "## Convergence-controlled sampling",
        "",
        f"The design was doubled from n = {first['n']} until the widest confidence interval "
        f"of ST of every output on every track was below until_ci = {first['until_ci']:g}, or "
        f"n reached max_n = {max_n}; every level reuses the runs of the one before. "
        + stopping_reason(decisions)
        + " The indices, figures and tables of this report are those of n = "
        f"{decisions[-1]['n']}.",
        "",
    ]
    head = ["n", "widest ST_conf", "output", "parameter", "track", "below until_ci"]
    body = [
        [
            str(d["n"]),
            f"{_ci(d['widest']):.4f}",
            *(str(d["widest"][k]) for k in ("output", "parameter", "track")),
            "yes" if d["met"] else "no",
        ]
        for d in decisions
    ]
    return [*md, *md_table(head, body).splitlines(), ""]
