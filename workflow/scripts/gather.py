"""Rule `gather`: concatenate one track's chunks in run order into runs.nc.

An unreadable chunk (truncated, corrupt) is named and deleted, and the job fails; a plain
rerun of Snakemake rebuilds it.

By hand: python workflow/scripts/gather.py [--configfile FILE] [track=NAME]
"""

import numpy as np
from _helpers import (
    Unreadable,
    history,
    job_name,
    mock_snakemake,
    provenance,
    read_netcdf,
    unreadable_error,
)
from railslosh.io.logs import job_log
from railslosh.io.netcdf import write_netcdf
from railslosh.study.design.runner import gather  # not .core: no scipy.stats to import


def main(snakemake):
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        parts, bad = [], []
        for path in snakemake.input:
            try:
                parts.append(read_netcdf(path))
            except Unreadable as exc:
                bad.append(exc)
        if bad:
            raise unreadable_error(bad)
        runs = gather(parts, snakemake.params.n_runs, prefix=snakemake.params.get("prefix", False))
        for flag in ("stable", "valid"):
            if flag in runs:
                runs[flag] = runs[flag].astype(bool)
        ok = runs["valid" if "valid" in runs else "stable"].values
        runs.attrs["failed_runs"] = int((~runs["stable"].values).sum())
        runs.attrs["invalid_runs"] = n_failed = int((~ok).sum())
        runs.attrs["title"] = f"All runs on track {runs.attrs.get('track', '')} (railslosh)"
        log.info(
            "%d runs from %d chunks; %d failed or invalid (wheel lift-off)",
            runs.sizes["run"],
            len(parts),
            n_failed,
        )
        if n_failed:
            reasons, counts = np.unique(runs["failure"].values[~ok], return_counts=True)
            for r, c in zip(reasons, counts, strict=True):
                log.info("  %d runs: %s", c, r)
        write_netcdf(
            runs,
            snakemake.output[0],
            config=provenance(parts[0], sampling=snakemake.params.sampling),
            single_precision=("damage_profile",),
            bulky=("damage_profile",),  # zlib only where it pays (5 s per 30 000 runs for a third)
            history=history(snakemake),
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("gather", track="paper-path")
    main(snakemake)
