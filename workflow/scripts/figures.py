"""Rule `figures`: the figures of one track's study (PNG, and SVG with figures.svg).

By hand: python workflow/scripts/figures.py [--configfile FILE] [track=NAME]
"""

from _helpers import Unreadable, job_name, mock_snakemake, read_netcdf, unreadable_error
from railslosh.io.figures import vector_copies
from railslosh.io.logs import job_log
from railslosh.study.report.plots import (
    plot_convergence,
    plot_indices,
    plot_message,
    plot_profiles,
    plot_scatter,
    plot_speed_profile,
    plot_validity,
)
from railslosh.track.store import read_track_netcdf


def main(snakemake):
    out = snakemake.output
    svg = "svg" if snakemake.params.svg else None
    with job_log(snakemake.log[0], job_name(snakemake)) as log, vector_copies(svg):
        try:
            ind = read_netcdf(snakemake.input.indices)
            field = read_netcdf(snakemake.input.field)
            runs = read_netcdf(snakemake.input.runs, load=False)  # profiles of two runs only
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        with runs:
            plot_indices(ind, out.indices)
            plot_convergence(ind, out.convergence)
            params = [str(p) for p in ind["parameter"].values]
            plot_scatter(runs, params, snakemake.params.outputs[0], out.scatter)
            plot_profiles(runs, out.profiles)
            plot_validity(runs.drop_vars("damage_profile", errors="ignore"), ind, out.validity)
            track = read_track_netcdf(snakemake.input.track)
            p = snakemake.params
            plot_speed_profile(track, runs, out.speed, fixed=p.fixed, model=p.model)
        _field_figures(field, out)
        log.info("wrote %s", ", ".join(out))  # (out: with figures.svg, the SVGs too)


def _field_figures(field, out):
    """Maps and along-track figures from field.nc (or a figure that says why there are none)."""
    why = field.attrs.get("refused", "")
    if why:
        for path in (out.map_damage, out.map_dominant, out.along_track):
            plot_message(f"no indices along the rail: {why}", path)
        return
    from railslosh.study.analysis.rail_field import xy_of
    from railslosh.study.report.maps import plot_along_track, plot_dominant_map, plot_map

    xy, crs = xy_of(field), field.attrs.get("crs", "local")
    plot_map(field, xy, "relative_damage_p95", out.map_damage, crs=crs)
    plot_dominant_map(field, xy, out.map_dominant, crs=crs)
    plot_along_track(
        field,
        field,
        out.along_track,
        station=field["station"].values,
        curvature=field["curvature"].values,
    )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("figures", track="paper-path")
    main(snakemake)
