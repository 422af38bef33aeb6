"""Rule `sample`: draw the design with SALib and write results/<study>/samples.nc.

By hand (from the study's working directory): python workflow/scripts/sample.py
[--configfile FILE]
"""

from _helpers import history, job_name, mock_snakemake
from railslosh.io.logs import job_log
from railslosh.io.netcdf import write_netcdf
from railslosh.study.design import problem, sample_dataset


def main(snakemake):
    p = snakemake.params
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        ds = sample_dataset(problem(p.parameters), p.sampling)
        write_netcdf(
            ds,
            snakemake.output[0],
            title="Sensitivity-study design (railslosh)",
            config={"parameters": p.parameters, "sampling": p.sampling},
            history=history(snakemake),
        )
        log.info(
            "%d runs of %d parameters (%s)",
            ds.sizes["run"],
            len(ds.data_vars),
            ds.attrs["sampling_method"],
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("sample")
    main(snakemake)
