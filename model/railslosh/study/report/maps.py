"""Plan-view figures of the hot-spot statistics and field indices (the GeoJSON:
:mod:`railslosh.study.analysis.geojson`).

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

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.io.figures import pyplot, save_figure
from railslosh.study.analysis.geojson import segment_polyline
from railslosh.study.analysis.hotspots import quantile_name
from railslosh.track.geometry import CURVE_THRESHOLD
from railslosh.track.planview import as_plan, is_lonlat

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
        handles.append(Line2D([], [], color=colour[""], lw=3, label="varies too little (masked)"))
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
        if "indices_masked" in f and bool(f["indices_masked"].any()):
            ax2.set_title(
                "blank: segments whose damage varies too little for indices (docs/field.md)",
                fontsize=8,
            )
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
