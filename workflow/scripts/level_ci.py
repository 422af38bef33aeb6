"""Checkpoint `level_ci`: has the level of n base samples met sampling.until_ci?

Reads the indices of every track at this level and writes the level's decision (JSON: the
widest ST_conf, where, and whether it is below until_ci); the workflow then plans the next
level or stops (workflow/rules/until_ci.smk, docs/workflow.md).

By hand: python workflow/scripts/level_ci.py --configfile FILE n=N
"""

import json

from _helpers import Unreadable, job_name, mock_snakemake, read_netcdf, unreadable_error
from railslosh.io.atomic import atomic_write_text
from railslosh.io.logs import job_log
from railslosh.study.analysis.stopping import level_decision


def main(snakemake):
    p = snakemake.params
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        try:
            indices = {t: read_netcdf(f) for t, f in zip(p.tracks, snakemake.input, strict=True)}
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        decision = level_decision(indices, n=int(snakemake.wildcards.n), until_ci=p.until_ci)
        atomic_write_text(snakemake.output[0], json.dumps(decision, indent=1) + "\n")
        w = decision["widest"]
        log.info(
            "n = %d: widest ST_conf %s (output %s, parameter %s, track %s) is %s until_ci = %g",
            decision["n"],
            "n/a" if w["ci"] is None else f"{w['ci']:.4f}",
            w["output"],
            w["parameter"],
            w["track"],
            "below" if decision["met"] else "not below",
            p.until_ci,
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("level_ci")
    main(snakemake)
