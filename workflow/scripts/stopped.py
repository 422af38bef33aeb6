"""Rules `stopped_samples`, `stopped_track`: the results of the level where the doubling of
sampling.until_ci stopped become the study's samples.nc, runs.nc, indices.nc and indices.csv
(copies, written atomically; the level's files stay in results/<study>/levels/<n>/).

Only through Snakemake: which level is known once the levels' decisions (checkpoints) are.
"""

import shutil
from pathlib import Path

from _helpers import job_name
from railslosh.errors import UserError
from railslosh.io.atomic import atomic_path
from railslosh.io.logs import job_log


def main(snakemake):
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        pairs = list(zip(snakemake.input, snakemake.output, strict=False))
        if len(snakemake.input) != len(snakemake.output) or any(
            Path(src).name != Path(dest).name for src, dest in pairs
        ):
            raise UserError(
                f"rule {snakemake.rule} copies the files of the level where the study stopped; "
                "run it through snakemake (the levels' decisions are checkpoints)"
            )
        for src, dest in pairs:
            with atomic_path(dest) as tmp:
                shutil.copyfile(src, tmp)
            log.info("%s -> %s", src, dest)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - given by Snakemake
