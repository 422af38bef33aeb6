"""Rule `network`: a study with several tracks read as one network (docs/network.md): the
network's outputs per run (network/runs.nc) and their indices (indices.nc/.csv), the ranking
of its hot spots by curve (hotspots.csv, .md), the table of its lines (lines.csv), one GeoJSON
of all segments of all lines (segments.geojson) and the map (map.png).

By hand: python workflow/scripts/network.py [--configfile FILE]
"""

from _helpers import (
    Unreadable,
    history,
    job_name,
    mock_snakemake,
    provenance,
    read_netcdf,
    unreadable_error,
)
from railslosh.io.atomic import atomic_path, atomic_write_text
from railslosh.io.logs import job_log
from railslosh.io.markdown import md_table
from railslosh.io.netcdf import write_netcdf
from railslosh.study.analysis.indices import indices_table
from railslosh.study.analysis.network import (
    analyse_network,
    lines_csv,
    network_geojson,
    ranking_csv,
    ranking_table,
)
from railslosh.study.report.network_map import plot_network_map


def main(snakemake):
    p, inp, out = snakemake.params, snakemake.input, snakemake.output
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        try:
            samples = read_netcdf(inp.samples)
            fields = {t: read_netcdf(f) for t, f in zip(p.tracks, inp.field, strict=True)}
        except Unreadable as exc:
            raise unreadable_error([exc]) from None

        def track_runs():  # one track's profiles in memory at a time
            for t, f in zip(p.tracks, inp.runs, strict=True):
                try:
                    yield t, read_netcdf(f)
                except Unreadable as exc:
                    raise unreadable_error([exc]) from None

        lines = dict(p.lines)
        res = analyse_network(
            track_runs(),
            fields,
            samples,
            analysis=p.analysis,
            threshold=float(p.field["threshold"]),
            lines=lines,
        )
        config = provenance(samples, analysis=p.analysis, field=p.field)
        write_netcdf(res["runs"], out.runs, config=config, history=history(snakemake))
        if res["indices"] is not None:
            ind = res["indices"]
            write_netcdf(ind, out.indices, config=config, history=history(snakemake))
            with atomic_path(out.indices_csv) as tmp:
                indices_table(ind).to_csv(tmp, index=False, float_format="%.6g")
        else:
            log.warning("no network indices: %s", res["refused"])
            ds = res["runs"][[]]
            ds.attrs.update({"refused": res["refused"]})
            write_netcdf(ds, out.indices, config=config, history=history(snakemake))
            atomic_write_text(out.indices_csv, f"# no indices: {res['refused']}\n")
        ranking_csv(res["ranking"], out.hotspots)
        head, *body = ranking_table(res["ranking"], k=len(res["ranking"]))
        text = md_table(head, body) if body else "No curve on any line (no field, or none)."
        atomic_write_text(out.hotspots_md, text + "\n")
        lines_csv(res["summary"], lines, out.lines)
        fc = network_geojson(fields, lines, dict(p.origins), path=out.geojson)
        for t, why in fc.get("skipped", {}).items():
            log.warning("track %s not in the network GeoJSON: %s", t, why)
        drawn = plot_network_map(fields, res["ranking"], out.map, origins=dict(p.origins))
        log.info(
            "network of %d tracks: %d runs, %d curves ranked, %d features, map of %d lines",
            len(p.tracks),
            res["runs"].sizes["run"],
            len(res["ranking"]),
            len(fc["features"]),
            len(drawn),
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("network")
    main(snakemake)
