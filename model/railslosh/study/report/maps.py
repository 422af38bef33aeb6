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
from railslosh.study.report.labels import parameter_name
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


#: width of a map figure (in); its height follows the map's aspect within these bounds
MAP_WIDTH = 8.0
MAP_HEIGHT = (2.6, 7.5)


def _plan_extent(x, y, crs) -> tuple[float, float]:
    """(width, height) of the plan in metres (lon/lat: at the mean latitude)."""
    w, h = float(np.ptp(x)), float(np.ptp(y))
    if is_lonlat(crs):
        w *= np.cos(np.deg2rad(np.mean(y)))
    return max(w, 1e-9), max(h, 1e-9)


def axis_labels(crs) -> tuple[str, str]:
    """Plan-view axis labels that say what the coordinates are."""
    if is_lonlat(crs):
        return "longitude [deg E]", "latitude [deg N] (north up)"
    if str(crs) == "local":
        return (
            "x along the first heading [m] (integrated from the curvature)",
            "y, to the left of it [m]",
        )
    return f"easting [m] ({crs})", f"northing [m] ({crs}, north up)"


def _map_axes(plt, s, x, y, crs, title, *, legend_rows: int = 0):
    """A figure sized to the map's aspect (north up for lon/lat and projected CRSs, equal
    scales), with the track drawn in light grey; the colour bar or legend goes below."""
    w, h = _plan_extent(x, y, crs)
    below = 0.9 + 0.25 * legend_rows
    height = float(np.clip(MAP_WIDTH * h / w, *MAP_HEIGHT)) + below
    fig, ax = plt.subplots(figsize=(MAP_WIDTH, height), layout="constrained")
    ax.plot(x, y, color="0.85", lw=4, zorder=0, solid_capstyle="round")
    # datalim: a thin map gets room above and below (for the labels), not a thin strip
    ax.set_aspect(
        1.0 / np.cos(np.deg2rad(np.mean(y))) if is_lonlat(crs) else "equal", adjustable="datalim"
    )
    xl, yl = axis_labels(crs)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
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


def map_hot_spots(stats: xr.Dataset, rail: str, k: int = 5) -> list[tuple[float, str]]:
    """(station, label) of the k most probable hot spots on ``rail``: one per curve or
    straight where the field knows the curvature (study/analysis/curves.py), else per segment."""
    if "curvature" in stats and "station" in stats.dims:
        from railslosh.study.analysis.curves import hot_spots_by_curve

        df = hot_spots_by_curve(stats, rails=[rail]).head(k)
        out = []
        for r in df.itertuples():
            where = f"R {r.radius_m:.0f} m" if r.kind == "curve" else "straight"
            out.append(
                (1000.0 * r.km_worst, f"km {r.km_worst:.3f}, {where}, p = {r.p_hot_spot:.2f}")
            )
        return out
    from railslosh.study.analysis.hotspots import top_hot_spots

    top = top_hot_spots(stats, rail, k)
    top = top[top["p_hot_spot"] > 0]
    return [
        (float(st), f"km {st / 1000:.3f}, p = {p:.2f}")
        for st, p in zip(top["station"], top["p_hot_spot"], strict=True)
    ]


#: label offsets tried around a hot spot (points), nearest first
_OFFSETS = [
    (r * np.cos(a), r * np.sin(a))
    for r in (28, 52, 80, 115)
    for a in np.deg2rad([45, 135, -45, -135, 90, -90, 0, 180, 20, 160, -20, -160])
]


def place_labels(fig, ax, anchors, texts, line_xy, *, avoid=(), **text_kw) -> list:
    """Annotate ``anchors`` (data coordinates) with ``texts`` and leader lines, each label
    where it overlaps no other label (nor an annotation of ``avoid``), hides no anchor, stays
    inside the axes (off the ticks) and covers the fewest points of ``line_xy``; a label
    that fits nowhere is left out.  Returns the annotations."""
    fig.get_layout_engine().execute(fig)
    ax.apply_aspect()
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer).padded(-2)
    pts = ax.transData.transform(np.column_stack(line_xy))
    marks = ax.transData.transform(np.asarray(anchors, dtype=float).reshape(-1, 2))
    scale = fig.dpi / 72.0
    placed = []
    boxes = [a.get_window_extent(renderer).padded(2) for a in avoid]
    for anchor, text in zip(anchors, texts, strict=True):
        best = None
        for dx, dy in _OFFSETS:
            ann = ax.annotate(
                text,
                anchor,
                xytext=(dx, dy),
                textcoords="offset points",
                ha="left" if dx > 1 else ("right" if dx < -1 else "center"),
                va="bottom" if dy > 1 else ("top" if dy < -1 else "center"),
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85},
                arrowprops={"arrowstyle": "-", "color": "tab:blue", "lw": 0.6},
                annotation_clip=False,
                **text_kw,
            )
            ann.set_in_layout(False)
            box = ann.get_window_extent(renderer).padded(2)
            ok = (
                frame.x0 <= box.x0
                and box.x1 <= frame.x1
                and frame.y0 <= box.y0
                and box.y1 <= frame.y1
                and not any(box.overlaps(b) for b in boxes)
                and not any(box.contains(mx, my) for mx, my in marks)  # no hot spot hidden
            )
            if ok:
                inside = np.count_nonzero(
                    (pts[:, 0] > box.x0)
                    & (pts[:, 0] < box.x1)
                    & (pts[:, 1] > box.y0)
                    & (pts[:, 1] < box.y1)
                )
                cost = inside + 0.002 * np.hypot(dx, dy) * scale
                if best is None or cost < best[0]:
                    if best is not None:
                        best[1].remove()
                    best = (cost, ann, box)
                    if inside == 0:
                        break
                    continue
            ann.remove()
        if best is not None:
            placed.append(best[1])
            boxes.append(best[2])
    return placed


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
    the k most probable hot spots (by curve where the field has the curvature) labelled
    with km, radius and probability, the labels placed so that none overlaps another.
    PNG (+ SVG: see :func:`railslosh.io.figures.vector_copies`)."""
    from matplotlib.collections import LineCollection

    plt = pyplot()
    s, x, y, crs, segs = _segments(stats, xy, crs)
    v, label = segment_values(stats, rail, value)
    fig, ax = _map_axes(plt, s, x, y, crs, title or f"{label}, {rail} rail")
    lc = LineCollection(segs, array=v, cmap="inferno_r", linewidths=3, capstyle="butt")
    ax.add_collection(lc)
    ax.autoscale_view()
    fig.colorbar(lc, ax=ax, label=f"{label} [-]", location="bottom", shrink=0.6, aspect=40)
    spots = map_hot_spots(stats, rail, k)
    if spots:
        st = np.array([a for a, _ in spots])
        cx, cy = (np.interp(st, s, c) for c in (x, y))
        ax.plot(cx, cy, "o", mfc="none", mec="tab:blue", ms=9)
        place_labels(
            fig,
            ax,
            list(zip(cx, cy, strict=True)),
            [t for _, t in spots],
            (x, y),
            fontsize=8,
            color="tab:blue",
        )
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
    fig, ax = _map_axes(
        plt,
        s,
        x,
        y,
        crs,
        title or f"parameter with the largest total index ST of the segment damage, {rail} rail",
        legend_rows=int(np.ceil((len(names) + 1) / 3)),
    )
    ax.add_collection(LineCollection(segs, colors=[colour[d] for d in dom], linewidths=3))
    handles = [Line2D([], [], color=colour[n], lw=3, label=parameter_name(n)) for n in names]
    if "" in set(dom):
        handles.append(Line2D([], [], color=colour[""], lw=3, label="varies too little (masked)"))
    fig.legend(handles=handles, loc="outside lower center", fontsize=8, ncol=3, frameon=False)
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


#: a legend to the right of its axes, outside the data
_OUTSIDE = {"fontsize": 8, "loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0}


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
        nrow, 1, figsize=(10.5, 3.0 * nrow + 0.5), sharex=True, squeeze=False, layout="constrained"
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
    ax.set_title(title or f"segment damage relative to the static load's, {rail} rail")
    if field is not None:
        ax2 = axes[1, 0]
        f = field.sel(rail=rail)
        names = [str(p) for p in field["parameter"].values]
        ax2.stackplot(
            c,
            f["ST"].transpose("parameter", "segment").values,
            labels=[parameter_name(n) for n in names],
            step="mid",
            alpha=0.85,
        )
        ax2.set_ylabel("total-order index ST [-], stacked")
        if "indices_masked" in f and bool(f["indices_masked"].any()):
            ax2.set_title(
                "blank: segments whose damage varies too little for indices (docs/field.md)",
                fontsize=8,
            )
        ax2.legend(**_OUTSIDE, title="parameter")
    if station is not None and curvature is not None:
        for i, (a, b) in enumerate(curve_spans(station, curvature)):
            for axi in axes[:, 0]:
                axi.axvspan(
                    a, b, color="0.9", zorder=-1, label="curve" if i == 0 and axi is ax else None
                )
    ax.legend(**_OUTSIDE)
    axes[-1, 0].set_xlabel("station [m]")
    return save_figure(fig, path)
