"""Rule `simulate`: one chunk of the design on one track, streaming damage.

By hand: python workflow/scripts/simulate.py [--configfile FILE] [track=NAME] [chunk=0000]
"""

import os

# The matrix exponentials of the set-up use OpenBLAS; its idle threads keep spinning for
# ~0.1 s and slow the engine's own threads on a small machine (benchmarks/README.md).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import time  # noqa: E402

from _helpers import (  # noqa: E402
    Unreadable,
    history,
    job_name,
    mock_snakemake,
    provenance,
    read_netcdf,
    unreadable_error,
    use_job_threads,
)
from railslosh.errors import UserError  # noqa: E402
from railslosh.io.logs import job_log  # noqa: E402
from railslosh.io.netcdf import write_netcdf  # noqa: E402
from railslosh.study.design import run_chunk  # noqa: E402
from railslosh.track.store import read_track_netcdf  # noqa: E402


def main(snakemake):
    p, chunk = snakemake.params, int(snakemake.wildcards.chunk)
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        if os.environ.get("SLURM_JOB_ID"):
            log.info(
                "running in SLURM job %s on %s",
                os.environ["SLURM_JOB_ID"],
                os.environ.get("SLURMD_NODENAME", "?"),
            )
        use_job_threads(snakemake)
        try:
            samples = read_netcdf(snakemake.input.design)  # this chunk's rows of the design
            read_netcdf(snakemake.input.track)  # readable?
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        track = read_track_netcdf(snakemake.input.track)
        # fault injection for testing a cluster set-up (docs/workflow.md): fail one chunk
        name = f"{track.name}/{chunk:04d}"
        if os.environ.get("RAILSLOSH_FAIL_CHUNK") == name:
            raise RuntimeError(f"deliberate failure of chunk {name} (RAILSLOSH_FAIL_CHUNK is set)")
        runs = samples["run"].values
        start, stop = int(runs[0]), int(runs[-1]) + 1
        if runs.size != stop - start or start != chunk * int(p.chunk_size):
            raise UserError(
                f"{snakemake.input.design}: the design of chunk {chunk:04d} holds runs "
                f"{start}..{stop - 1}; rerun snakemake to rebuild it"
            )
        model = dict(p.model)
        profile = bool(model.pop("store_profiles", True))
        t0 = time.perf_counter()
        res = run_chunk(
            track,
            samples,
            0,
            stop - start,
            fixed=p.fixed,
            model=model,
            irregularity=p.irregularity,
            profile=profile,
        )
        dt = time.perf_counter() - t0
        n = stop - start
        log.info(
            "track %s, runs %d..%d (%d runs x %d stations x %d cargos) in %.2f s: %.0f runs/s;"
            " %d failed",
            track.name,
            start,
            stop - 1,
            n,
            track.station.size,
            1 + len(model.get("references", [1, 2])),
            dt,
            n / dt,
            int((~res["stable"].values.astype(bool)).sum()),
        )
        res.attrs["track"] = track.name
        config = provenance(
            samples,
            chunk_size=p.chunk_size,
            fixed=p.fixed,
            model=p.model,
            irregularity=p.irregularity,
        )
        write_netcdf(
            res,
            snakemake.output[0],
            title=f"Runs {start}..{stop - 1} on track {track.name} (railslosh)",
            config=config,
            single_precision=("damage_profile",),
            bulky=("damage_profile",),  # zlib only where it pays (as in gather)
            history=history(snakemake),
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("simulate", track="paper-path", chunk="0000")
    main(snakemake)
