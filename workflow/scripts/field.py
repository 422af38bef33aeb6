"""Rule `field`: indices and hot spots along the rail of one track (field.nc) and its
segments as CSV (segments.csv: one row per segment and rail, with its plan-view x/y).

The damage profiles are read from runs.nc a block of segments at a time, within the
memory budget ``field.block_mib`` (docs/field.md, "Blocks of segments").

By hand: python workflow/scripts/field.py [--configfile FILE] [track=NAME]
"""

from pathlib import Path

from _helpers import (
    Unreadable,
    history,
    job_name,
    mock_snakemake,
    provenance,
    read_netcdf,
    unreadable_error,
)
from railslosh.io.atomic import atomic_write_text
from railslosh.io.logs import job_log
from railslosh.io.netcdf import write_netcdf
from railslosh.study.analysis.rail_field import FIELD_DEFAULTS, along_rail, segments_csv
from railslosh.track.store import read_track_netcdf


def main(snakemake):
    p, out = snakemake.params, snakemake.output
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        try:
            read_netcdf(snakemake.input.runs, drop=["damage_profile"])  # readable?
            runs = read_netcdf(snakemake.input.runs, load=False)  # the profiles by blocks
            samples = read_netcdf(snakemake.input.samples)
            read_netcdf(snakemake.input.track)  # readable?
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        track = read_track_netcdf(snakemake.input.track)
        with runs:
            try:
                fld = along_rail(
                    runs,
                    samples,
                    track,
                    analysis=p.analysis,
                    threshold=float(p.field["threshold"]),
                    ci_segments=p.field["ci_segments"],
                    min_log_sd=float(p.field["min_log_sd"]),
                    block_mib=float(p.field.get("block_mib", FIELD_DEFAULTS["block_mib"])),
                )
            except (OSError, RuntimeError) as exc:  # a block of the profiles is unreadable
                runs.close()
                Path(snakemake.input.runs).unlink(missing_ok=True)
                reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise unreadable_error([Unreadable(snakemake.input.runs, reason)]) from None
        fld.attrs["track"] = track.name
        if fld.attrs["refused"]:
            log.warning("no indices along the rail: %s", fld.attrs["refused"])
            atomic_write_text(out.csv, f"# no indices along the rail: {fld.attrs['refused']}\n")
        else:
            segments_csv(fld, out.csv)
        write_netcdf(
            fld,
            out.nc,
            config=provenance(runs, field=p.field, analysis=p.analysis),
            history=history(snakemake),
        )
        log.info("wrote %s, %s", out.nc, out.csv)


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("field", track="paper-path")
    main(snakemake)
