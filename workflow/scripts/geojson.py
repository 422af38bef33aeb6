"""Rule `geojson`: a geographic track's segments as RFC 7946 GeoJSON (segments.geojson: WGS84
lon/lat, one LineString per segment and rail, each rail offset by half the contact arm,
with the statistics and indices of field.nc as properties; docs/field.md).

By hand: python workflow/scripts/geojson.py [--configfile FILE] [track=NAME]
"""

import json

from _helpers import Unreadable, job_name, mock_snakemake, read_netcdf, unreadable_error
from railslosh.io.atomic import atomic_write_text
from railslosh.io.logs import job_log
from railslosh.study.analysis.rail_field import geojson


def main(snakemake):
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        try:
            fld = read_netcdf(snakemake.input.field)
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        out = snakemake.output[0]
        if fld.attrs.get("refused"):
            fc = {"type": "FeatureCollection", "features": [], "refused": fld.attrs["refused"]}
            atomic_write_text(out, json.dumps(fc) + "\n")
        else:
            fc = geojson(fld, path=out, origin=snakemake.params.origin)
        log.info("wrote %s (%d features)", out, len(fc["features"]))


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("geojson", track="paper-path")
    main(snakemake)
