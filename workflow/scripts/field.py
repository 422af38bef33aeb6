"""Rules `field` and `field_geojson`: indices and hot spots along the rail of one track
(field.nc) and its segments as CSV (segments.csv: one row per segment and rail, with its
plan-view x/y); for a geographic track (`field_geojson`) also as RFC 7946 GeoJSON
(segments.geojson: WGS84 lon/lat, one LineString per segment and rail, each rail offset by
half the contact arm, with the statistics and indices as properties; docs/field.md).

The damage profiles are read from runs.nc a block of segments at a time, within the
memory budget ``field.block_mib`` (docs/field.md, "Blocks of segments").

By hand: python workflow/scripts/field.py [--configfile FILE] [track=NAME]
(a geographic track's job is rule field_geojson's: `rule=field_geojson`)
"""

import json
import sys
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
from railslosh.study.analysis.rail_field import (
    FIELD_DEFAULTS,
    along_rail,
    geojson,
    segments_csv,
)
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
        why = fld.attrs["refused"]
        if why:
            log.warning("no indices along the rail: %s", why)
            atomic_write_text(out.csv, f"# no indices along the rail: {why}\n")
        else:
            segments_csv(fld, out.csv)
        if hasattr(out, "geojson"):  # rule field_geojson
            write_geojson(fld, out.geojson, snakemake.params.get("origin"), log)
        write_netcdf(
            fld,
            out.nc,
            config=provenance(runs, field=p.field, analysis=p.analysis),
            history=history(snakemake),
        )
        log.info("wrote %s, %s", out.nc, out.csv)


def write_geojson(fld, path, origin, log) -> None:
    """segments.geojson of the field Dataset (an empty FeatureCollection with the reason
    where the field was refused)."""
    if fld.attrs.get("refused"):
        fc = {"type": "FeatureCollection", "features": [], "refused": fld.attrs["refused"]}
        atomic_write_text(path, json.dumps(fc) + "\n")
    else:
        fc = geojson(fld, path=path, origin=origin)
    log.info("wrote %s (%d features)", path, len(fc["features"]))


if __name__ == "__main__":
    if "snakemake" not in globals():
        rule = next((a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("rule=")), "field")
        sys.argv = [a for a in sys.argv if not a.startswith("rule=")]
        snakemake = mock_snakemake(rule, track="paper-path")
    main(snakemake)
