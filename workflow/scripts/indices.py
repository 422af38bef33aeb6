"""Rule `indices`: sensitivity indices of every configured output on one track.

By hand: python workflow/scripts/indices.py [--configfile FILE] [track=NAME]
"""

import json

from _helpers import (
    Unreadable,
    history,
    job_name,
    mock_snakemake,
    provenance,
    read_netcdf,
    unreadable_error,
)
from railslosh.io.atomic import atomic_path
from railslosh.io.logs import job_log
from railslosh.io.netcdf import write_netcdf
from railslosh.study.analysis import analyse, indices_table


def main(snakemake):
    p, out = snakemake.params, snakemake.output
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        try:  # the scalars suffice
            runs = read_netcdf(snakemake.input.runs, drop=["damage_profile"])
            samples = read_netcdf(snakemake.input.samples)
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        ind = analyse(runs, samples, p.outputs, p.analysis)
        for name, why in json.loads(ind.attrs.get("refused", "{}")).items():
            log.warning("output %s not analysed: %s", name, why)
        ind.attrs["track"] = runs.attrs.get("track", "")
        write_netcdf(
            ind,
            out.nc,
            config=provenance(runs, outputs=p.outputs, analysis=p.analysis),
            history=history(snakemake),
        )
        table = indices_table(ind)
        with atomic_path(out.csv) as tmp:
            table.to_csv(tmp, index=False, float_format="%.6g")
        log.info(
            "indices of %d outputs x %d parameters\n%s",
            ind.sizes["output"],
            ind.sizes["parameter"],
            table.to_string(index=False, float_format=lambda v: f"{v:.3f}"),
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("indices", track="paper-path")
    main(snakemake)
