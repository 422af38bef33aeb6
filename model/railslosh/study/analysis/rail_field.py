"""Answers along the rail for a study's track: indices per segment (``field``), hot-spot
statistics (``hotspots``) and the plan view, in one Dataset (``field.nc``), and its GeoJSON.

The indices along the rail are those of ln(relative segment damage), the damage over the
damage of the static wheel load on the same segment, ln((F/F_static)^n) summed: the absolute
damage has units N^n, and its logarithm's variance would be n ln F -- the damage exponent's
mere choice of units (a segment's ln damage changes by ~12 per unit of n), which buries
every physical driver (docs/field.md).  The bootstrap of the per-segment indices uses
``analysis.convergence_resamples`` resamples on ``ci_segments`` evenly spaced segments.

A track's plan view is integrated from its curvature (:mod:`railslosh.track.planview`),
in local metres (CRS "local"; x along the first heading, y to the left).  Damage profiles
with runs that have no valid damage (wheel lift-off, failed runs) cannot be analysed along
the rail: the Dataset then carries only the reason (attribute ``refused``)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.io.markdown import md_table
from railslosh.study.analysis.curves import curve_table
from railslosh.study.analysis.field_blocks import BLOCK_MIB, blocked_field, peak_variable
from railslosh.study.analysis.hotspots import hot_spot_stats, static_damage
from railslosh.study.analysis.segment_indices import MIN_LOG_SD, field_indices
from railslosh.study.design.samples import problem_of
from railslosh.track.planview import plan_from_lonlat, plan_of_track

#: defaults of the configuration's ``field`` section
FIELD_DEFAULTS = {
    "threshold": 2.0,
    "ci_segments": 32,
    "min_log_sd": MIN_LOG_SD,
    "block_mib": BLOCK_MIB,
}


def along_rail(
    runs: xr.Dataset,
    samples: xr.Dataset,
    track,
    *,
    analysis: dict,
    threshold: float = FIELD_DEFAULTS["threshold"],
    ci_segments: int | None = FIELD_DEFAULTS["ci_segments"],
    min_log_sd: float = FIELD_DEFAULTS["min_log_sd"],
    block_mib: float | None = None,
    block_segments: int | None = None,
) -> xr.Dataset:
    """Field indices and hot-spot statistics of one track, merged; or the refusal.

    With ``block_mib`` (the memory budget of a block, MiB) or ``block_segments`` (segments
    per block) they are computed in blocks of segments (:mod:`.field_blocks`), ``runs``
    opened lazily or in memory; the numbers are the whole computation's (the aggregated
    indices to rounding).  Without either, all runs and segments at once (``runs`` in
    memory)."""
    plan = plan_of(track)
    if samples.attrs.get("sampling_method") != "sobol":
        return _refused("indices along the rail need a Sobol design (sampling.method: sobol)")
    try:
        static = static_damage(runs)
        settings = dict(
            num_resamples=int(analysis.get("convergence_resamples", 100)),
            conf_level=float(analysis.get("conf_level", 0.95)),
            seed=int(analysis.get("seed", 1)) or 1,
            ci_segments=ci_segments,
            plan=plan,
            second_order=bool(samples.attrs.get("second_order", 0)),
            min_log_sd=min_log_sd,
        )
        if block_mib is not None or block_segments is not None:
            fld, stats = blocked_field(
                runs,
                problem_of(samples),
                static,
                **settings,
                threshold=threshold,
                budget_bytes=float(BLOCK_MIB if block_mib is None else block_mib) * 2**20,
                block_segments=block_segments,
            )
            fld.attrs["output"] = "ln(damage_profile / static segment damage)"
            return _merged(fld, stats, plan, track, threshold)
        peak = runs["damage_profile"].transpose("run", "rail", "segment").max("segment")
        rel = runs.assign(
            damage_profile=runs["damage_profile"]
            / xr.DataArray(static, dims=("run", "rail"), coords={"rail": runs["rail"]})
        )
        fld = field_indices(rel, problem_of(samples), **settings)
        fld.attrs["output"] = "ln(damage_profile / static segment damage)"
        stats = hot_spot_stats(
            runs,
            static=static,
            threshold=threshold,
            field=fld,
            plan=plan,
            relative=rel["damage_profile"],
        )  # computed once, for both
        stats["peak_relative_damage"] = peak_variable(peak.values.astype(float) / static)
    except StudyError as exc:
        return _refused(str(exc))
    return _merged(fld, stats, plan, track, threshold)


def _merged(fld: xr.Dataset, stats: xr.Dataset, plan, track, threshold) -> xr.Dataset:
    """field.nc's Dataset: the indices and the hot spots, the plan view and the curvature."""
    clash = set(fld.data_vars) & set(stats.data_vars)
    out = xr.merge(
        [fld, stats.drop_vars(clash)],
        combine_attrs="drop_conflicts",
        compat="override",
        join="outer",
    )
    geo = plan.attrs.get("crs", "local") != "local"
    out = out.assign_coords(plan_station=("plan_station", plan["station"].values))
    out["plan_x"] = (
        "plan_station",
        plan["x"].values,
        {"units": "degrees_east" if geo else "m", "long_name": "plan view x"},
    )
    out["plan_y"] = (
        "plan_station",
        plan["y"].values,
        {"units": "degrees_north" if geo else "m", "long_name": "plan view y"},
    )
    out["curvature"] = (
        "station",
        np.asarray(track.curvature, dtype=float),
        {"units": "m-1", "long_name": "curvature (+ left-hand curve)"},
    )
    out = out.assign_coords(station=("station", np.asarray(track.station, dtype=float)))
    out.attrs.update(
        {
            "title": "Indices and hot spots along the rail (railslosh)",
            "crs": plan.attrs.get("crs", "local"),
            "threshold": threshold,
            "refused": "",
        }
    )
    return out


def _refused(why: str) -> xr.Dataset:
    ds = xr.Dataset()
    ds.attrs.update({"title": "Indices and hot spots along the rail (railslosh)", "refused": why})
    return ds


def plan_of(track) -> xr.Dataset:
    """The track's plan view: its source polyline's WGS84 lon/lat where it has one (GeoJSON,
    OSM), else integrated from its curvature in local metres."""
    if getattr(track, "lonlat", None) is not None:
        return plan_from_lonlat(track.lonlat[:, 0], track.lonlat[:, 1], name=track.name)
    return plan_of_track(track)


def xy_of(field: xr.Dataset) -> tuple:
    """(station, x, y) of the plan view stored in a field Dataset (x, y: lon, lat in degrees
    for a WGS84 plan)."""
    return (field["plan_station"].values, field["plan_x"].values, field["plan_y"].values)


def geojson(field: xr.Dataset, path=None, *, origin=None) -> dict:
    """The field Dataset's segments as an RFC 7946 FeatureCollection (WGS84 lon/lat; one
    LineString per segment and rail with its statistics, each rail offset by half the
    default contact arm, 0.745 m, to its side).  A track in local metres needs ``origin``
    (:func:`railslosh.track.planview.georeference`); without it this raises StudyError."""
    from railslosh.study.analysis.geojson import segments_geojson

    return segments_geojson(
        field, field, xy_of(field), field.attrs.get("crs", "local"), path=path, origin=origin
    )


def segments_csv(field: xr.Dataset, path) -> None:
    """The field Dataset's segments as CSV (``segments.csv``): per segment and rail its
    statistics and indices and its plan-view x, y (start, centre, end) in the plan's
    coordinates, named in a comment line at the top."""
    from railslosh.io.atomic import atomic_write_text
    from railslosh.study.analysis.geojson import segments_table

    crs = field.attrs.get("crs", "local")
    table = segments_table(field, field, xy_of(field), crs)
    unit = (
        "degrees (WGS84 lon, lat)"
        if crs != "local"
        else "m (local plan from the curvature: start (0, 0), first heading +x, +y left)"
    )
    atomic_write_text(path, f"# x, y: {unit}\n" + table.to_csv(index=False))


def hot_spot_table(field: xr.Dataset, rails=None, k: int = 10) -> str:
    """The ``k`` most likely hot spots by curve (or straight) of ``rails`` (default both) as
    a Markdown table (:func:`railslosh.study.analysis.curves.curve_table`)."""
    head, *body = curve_table(field, k, rails=rails)
    if not body:
        return "No segment was the hot spot of any run."
    return md_table(head, body)


def refusal(field: xr.Dataset) -> str:
    return str(field.attrs.get("refused", "")) if field is not None else ""


__all__ = [
    "FIELD_DEFAULTS",
    "geojson",
    "hot_spot_table",
    "plan_of",
    "refusal",
    "along_rail",
    "xy_of",
]
