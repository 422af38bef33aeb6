"""Rule `design_chunk`: the rows [start, stop) of the study's design, for one chunk.

The Sobol design of N base samples is the prefix of the design of any larger power of two
(SALib's scrambled Sobol sequence with the same seed), so the rows are drawn from the
smallest design that covers them; they do not depend on sampling.n.  Morris trajectories are
not prefixes: their rows come from the design of sampling.n itself (n is then part of the
rule's params, so a new n redraws every chunk).

By hand: python workflow/scripts/design_chunk.py [--configfile FILE] [chunk=0000]
"""

from _helpers import history, job_name, mock_snakemake
from railslosh.io.logs import job_log
from railslosh.io.netcdf import write_netcdf
from railslosh.study.design import design_rows


def main(snakemake):
    p = snakemake.params
    start, stop = (int(v) for v in p.runs)
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        ds = design_rows(p.design["parameters"], p.design["sampling"], start, stop)
        write_netcdf(
            ds,
            snakemake.output[0],
            title=f"Design rows {start}..{stop - 1} (railslosh)",
            config=dict(p.design),
            history=history(snakemake),
        )
        log.info("rows %d..%d of the design", start, stop - 1)


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("design_chunk", chunk="0000")
    main(snakemake)
