"""Maps of the hot-spot statistics and field indices: GeoJSON and plan-view figures.

Conventions (docs/field.md):

* the plan view ``xy`` is a Dataset or ``(station, x, y)`` (:mod:`railslosh.track.planview`);
  its CRS is ``"local"`` (metres, integrated from curvature), any projected CRS in metres
  (named, e.g. ``"EPSG:2056"``), or WGS84 lon/lat (``"EPSG:4326"``, e.g. OSM input);
* each segment is drawn as the plan-view polyline from its start to its end station
  (linear interpolation of the plan at both ends, the plan's own points in between);
* in the GeoJSON each rail is offset laterally by ``rail_offset`` (default 0.745 m, half
  the default contact arm of 1.49 m): the right rail to the right of the running
  direction, the left rail to the left, so the two rails' features do not overlap.  With
  lon/lat input the offset is applied in a local transverse Mercator plane (pyproj,
  centred on the data, as the track readers project) and transformed back;
* the FeatureCollection has a top-level ``"crs"`` member (``{"type": "name", ...}``)
  unless the coordinates are WGS84 lon/lat (RFC 7946's only CRS);
* the figures draw the centreline (no offset) of one rail's statistics.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.io.atomic import atomic_write_text
from railslosh.io.figures import pyplot, save_figure
from railslosh.study.analysis.hotspots import quantile_name
from railslosh.track.geometry import CURVE_THRESHOLD
from railslosh.track.planview import as_plan, is_lonlat

RAIL_OFFSET = 0.745  # m: half of the default contact arm (1.49 m)
SIDE = {"right": -1.0, "left": 1.0}  # along the left normal


def _local_plane(lon, lat):
    """Forward and inverse transforms WGS84 <-> the readers' local transverse Mercator plane."""
    from pyproj import Transformer

    lon0 = 0.5 * (np.min(lon) + np.max(lon))
    lat0 = 0.5 * (np.min(lat) + np.max(lat))
    tm = (
        f"+proj=tmerc +lat_0={lat0:.10f} +lon_0={lon0:.10f} +k=1 +x_0=0 +y_0=0 "
        "+ellps=WGS84 +units=m"
    )
    fwd = Transformer.from_crs("EPSG:4326", tm, always_xy=True)
    inv = Transformer.from_crs(tm, "EPSG:4326", always_xy=True)
    return fwd, inv


def rail_lines(xy, crs=None, *, rail_offset: float = RAIL_OFFSET) -> dict[str, tuple]:
    """Per rail, (station, x, y) of the plan offset by ``rail_offset`` to that rail's side."""
    s, x, y, crs = as_plan(xy, crs)
    geo = is_lonlat(crs)
    if geo:
        fwd, inv = _local_plane(x, y)
        px, py = (np.asarray(a, dtype=float) for a in fwd.transform(x, y))
    else:
        px, py = x, y
    tx, ty = np.gradient(px, s), np.gradient(py, s)
    norm = np.hypot(tx, ty)
    nx, ny = -ty / norm, tx / norm  # left normal
    out = {}
    for rail, side in SIDE.items():
        ox, oy = px + side * rail_offset * nx, py + side * rail_offset * ny
        if geo:
            ox, oy = (np.asarray(a, dtype=float) for a in inv.transform(ox, oy))
        out[rail] = (s, ox, oy)
    return out


def segment_polyline(line: tuple, start: float, end: float) -> np.ndarray:
    """(n, 2) points of ``line`` = (station, x, y) from station ``start`` to ``end``."""
    s, x, y = line
    if start < s[0] - 1e-6 or end > s[-1] + 1e-6:
        raise StudyError(
            f"the plan view ({s[0]:g}..{s[-1]:g} m) does not cover the segment {start:g}..{end:g} m"
        )
    inner = s[np.searchsorted(s, start, side="right") : np.searchsorted(s, end, side="left")]
    ss = np.concatenate(([start], inner, [end]))
    return np.column_stack((np.interp(ss, s, x), np.interp(ss, s, y)))


def _py(v):
    """JSON-ready Python value (NaN/inf -> None)."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


def property_columns(stats: xr.Dataset, field: xr.Dataset | None, rail: str) -> dict:
    """The GeoJSON properties of every segment of ``rail`` as columns (docs/field.md table)."""
    s = stats.sel(rail=rail)
    n = s.sizes["segment"]
    cols = {
        "rail": [rail] * n,
        "segment": s["segment"].values,
        "station_start": s["segment_start"].values,
        "station_end": s["segment_end"].values,
        "station_centre": s["segment_centre"].values,
        "relative_damage_mean": s["relative_damage_mean"].values,
    }
    rel = s["relative_damage_quantile"].transpose("quantile", "segment").values
    for i, q in enumerate(stats["quantile"].values):
        cols[f"relative_damage_{quantile_name(q)}"] = rel[i]
    for name in ("p_hot_spot", "p_top", "p_exceed", "dominant_parameter", "dominant_ST"):
        if name in s:
            cols[name] = s[name].values
    if field is not None:
        f = field.sel(rail=rail)
        if f.sizes["segment"] != n:
            raise StudyError("the field indices do not have the segments of the statistics")
        for key in ("ST", "S1"):
            v = f[key].transpose("segment", "parameter").values
            for j, p in enumerate(field["parameter"].values):
                cols[f"{key}_{p}"] = v[:, j]
        cols["zero_variance"] = f["zero_variance"].values.astype(bool)
    return {
        k: [_py(x) for x in (v.tolist() if isinstance(v, np.ndarray) else v)]
        for k, v in cols.items()
    }


def segment_properties(stats: xr.Dataset, field: xr.Dataset | None, rail: str, seg: int) -> dict:
    """The GeoJSON properties of one segment and rail."""
    return {k: v[seg] for k, v in property_columns(stats, field, rail).items()}


def segments_geojson(
    stats: xr.Dataset,
    field: xr.Dataset | None,
    xy,
    crs: str | None = None,
    *,
    rail_offset: float = RAIL_OFFSET,
    path=None,
    digits: int | None = None,
) -> dict:
    """GeoJSON FeatureCollection: one LineString per segment and rail with its statistics.

    ``path``: also write it there (atomically).  Coordinates are rounded to ``digits``
    decimals (default 3 for metres, 8 for degrees: about 1 mm)."""
    _, _, _, crs = as_plan(xy, crs)
    geo = is_lonlat(crs)
    digits = (8 if geo else 3) if digits is None else digits
    lines = rail_lines(xy, crs, rail_offset=rail_offset)
    features = []
    for rail in [str(r) for r in stats["rail"].values]:
        if rail not in lines:
            raise StudyError(f"rail '{rail}' is not one of: {', '.join(SIDE)}")
        cols = property_columns(stats, field, rail)
        for k in range(stats.sizes["segment"]):
            a = float(stats["segment_start"].values[k])
            b = float(stats["segment_end"].values[k])
            pts = np.round(segment_polyline(lines[rail], a, b), digits)
            features.append(
                {
                    "type": "Feature",
                    "geometry": {"type": "LineString", "coordinates": pts.tolist()},
                    "properties": {key: v[k] for key, v in cols.items()},
                }
            )
    fc = {
        "type": "FeatureCollection",
        "name": stats.attrs.get("track", "segments"),
        "rail_offset_m": float(rail_offset),
        "features": features,
    }
    if not geo:
        fc["crs"] = {"type": "name", "properties": {"name": crs}}
    if path is not None:
        write_geojson(fc, path)
    return fc


def write_geojson(fc: dict, path):
    """Write a FeatureCollection atomically (strict JSON: no NaN)."""
    return atomic_write_text(path, json.dumps(fc, allow_nan=False, separators=(",", ":")) + "\n")


# ------------------------------------------------------------------------------- figures


def segment_values(stats: xr.Dataset, rail: str, value: str) -> tuple[np.ndarray, str]:
    """Values of ``value`` on ``rail`` per segment; ``relative_damage_pXX`` picks a quantile."""
    s = stats.sel(rail=rail)
    if value in s and s[value].dims == ("segment",):
        return s[value].values, s[value].attrs.get("long_name", value)
    for i, q in enumerate(stats["quantile"].values):
        if value == f"relative_damage_{quantile_name(q)}":
            return (
                s["relative_damage_quantile"].values[i],
                f"{100 * q:g} % quantile of segment damage / static",
            )
    raise StudyError(f"no per-segment value '{value}' in the hot-spot statistics")


def _map_axes(plt, s, x, y, crs, title):
    fig, ax = plt.subplots(figsize=(7.5, 6.0), layout="constrained")
    ax.plot(x, y, color="0.85", lw=4, zorder=0, solid_capstyle="round")
    if is_lonlat(crs):
        ax.set_aspect(1.0 / np.cos(np.deg2rad(np.mean(y))))
        ax.set_xlabel("longitude [deg]")
        ax.set_ylabel("latitude [deg]")
    else:
        ax.set_aspect("equal")
        ax.set_xlabel(f"x [m] ({crs})")
        ax.set_ylabel(f"y [m] ({crs})")
    ax.set_title(title)
    return fig, ax


def _segments(stats, xy, crs):
    s, x, y, crs = as_plan(xy, crs)
    line = (s, x, y)
    segs = [
        segment_polyline(line, float(a), float(b))
        for a, b in zip(stats["segment_start"].values, stats["segment_end"].values, strict=True)
    ]
    return s, x, y, crs, segs


def plot_map(
    stats: xr.Dataset,
    xy,
    value: str = "relative_damage_p95",
    path="map.png",
    *,
    rail: str = "right",
    crs: str | None = None,
    k: int = 5,
    title: str = "",
):
    """Plan-view map coloured by ``value`` (default the 95 % relative segment damage);
    the k most probable hot spots labelled with station and probability.  PNG (+ SVG: see
    :func:`railslosh.io.figures.vector_copies`)."""
    from matplotlib.collections import LineCollection

    plt = pyplot()
    s, x, y, crs, segs = _segments(stats, xy, crs)
    v, label = segment_values(stats, rail, value)
    fig, ax = _map_axes(plt, s, x, y, crs, title or f"{label} ({rail} rail)")
    lc = LineCollection(segs, array=v, cmap="inferno_r", linewidths=3, capstyle="butt")
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label=label, shrink=0.8)
    from railslosh.study.analysis.hotspots import top_hot_spots

    top = top_hot_spots(stats, rail, k)
    cx, cy = (np.interp(top["station"], s, c) for c in (x, y))
    ax.plot(cx, cy, "o", mfc="none", mec="tab:blue", ms=9)
    for i, (xi, yi, st, p) in enumerate(
        zip(cx, cy, top["station"], top["p_hot_spot"], strict=True)
    ):
        ax.annotate(
            f"{st:.0f} m, p = {p:.2f}",
            (xi, yi),
            xytext=(10, 10 - 14 * i),
            textcoords="offset points",
            fontsize=8,
            color="tab:blue",
            arrowprops={"arrowstyle": "-", "color": "tab:blue", "lw": 0.5},
        )
    ax.autoscale_view()
    return save_figure(fig, path)


def plot_dominant_map(
    stats: xr.Dataset,
    xy,
    path="dominant.png",
    *,
    rail: str = "right",
    crs: str | None = None,
    title: str = "",
):
    """Plan-view map coloured by the dominant parameter (largest ST) of each segment."""
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    if "dominant_parameter" not in stats:
        raise StudyError("the hot-spot statistics have no dominant_parameter (pass field=...)")
    plt = pyplot()
    s, x, y, crs, segs = _segments(stats, xy, crs)
    dom = stats["dominant_parameter"].sel(rail=rail).values.astype(str)
    names = sorted(set(dom) - {""}, key=list(dom).index)
    cmap = plt.get_cmap("tab10")
    colour = {n: cmap(i % 10) for i, n in enumerate(names)}
    colour[""] = (0.6, 0.6, 0.6, 1.0)
    fig, ax = _map_axes(plt, s, x, y, crs, title or f"dominant parameter (largest ST), {rail} rail")
    ax.add_collection(LineCollection(segs, colors=[colour[d] for d in dom], linewidths=3))
    handles = [Line2D([], [], color=colour[n], lw=3, label=n) for n in names]
    if "" in set(dom):
        handles.append(Line2D([], [], color=colour[""], lw=3, label="constant output"))
    ax.legend(handles=handles, loc="best", fontsize=8, title="parameter")
    ax.autoscale_view()
    return save_figure(fig, path)


def curve_spans(
    station, curvature, threshold: float = CURVE_THRESHOLD
) -> list[tuple[float, float]]:
    """(start, end) station ranges where |curvature| > threshold (geometry's curve threshold)."""
    s = np.asarray(station, dtype=float)
    on = np.abs(np.asarray(curvature, dtype=float)) > threshold
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    return [(float(s[a]), float(s[b - 1])) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def plot_along_track(
    stats: xr.Dataset,
    field: xr.Dataset | None,
    path="along_track.png",
    *,
    rail: str = "right",
    station=None,
    curvature=None,
    title: str = "",
):
    """Relative segment damage (quantile band, median, mean) and stacked ST of each
    parameter against the station; curves (|kappa| > 1e-4 1/m) shaded."""
    plt = pyplot()
    s = stats.sel(rail=rail)
    c = stats["segment_centre"].values
    q = list(np.round(stats["quantile"].values, 9))
    nrow = 2 if field is not None else 1
    fig, axes = plt.subplots(
        nrow, 1, figsize=(9.0, 3.0 * nrow + 0.5), sharex=True, squeeze=False, layout="constrained"
    )
    ax = axes[0, 0]
    rel = s["relative_damage_quantile"].values
    lo, hi = int(np.argmin(q)), int(np.argmax(q))
    ax.fill_between(
        c,
        rel[lo],
        rel[hi],
        step="mid",
        color="tab:orange",
        alpha=0.35,
        lw=0,
        label=f"{100 * q[lo]:g}-{100 * q[hi]:g} % quantiles",
    )
    if 0.5 in q:
        ax.step(c, rel[q.index(0.5)], where="mid", color="tab:red", lw=1, label="median")
    ax.step(
        c, s["relative_damage_mean"].values, where="mid", color="k", lw=0.8, ls="--", label="mean"
    )
    ax.set_ylabel("segment damage / static [-]")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or f"{rail} rail")
    if field is not None:
        ax2 = axes[1, 0]
        f = field.sel(rail=rail)
        names = [str(p) for p in field["parameter"].values]
        ax2.stackplot(
            c,
            f["ST"].transpose("parameter", "segment").values,
            labels=names,
            step="mid",
            alpha=0.85,
        )
        ax2.set_ylabel("total-order index ST [-], stacked")
        ax2.legend(fontsize=8, loc="upper right", ncol=min(4, len(names)))
    if station is not None and curvature is not None:
        for i, (a, b) in enumerate(curve_spans(station, curvature)):
            for axi in axes[:, 0]:
                axi.axvspan(
                    a, b, color="0.9", zorder=-1, label="curve" if i == 0 and axi is ax else None
                )
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("station [m]")
    return save_figure(fig, path)
