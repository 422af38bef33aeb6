"""The network map (``network/map.png``): all lines in lon/lat, north up and equal-aspect at
the network's latitude, coloured by the segments' 95 % relative damage (the larger of the
two rails), the top hot spots of the network's ranking labelled without overlaps
(:func:`railslosh.study.report.maps.place_labels`), and the OSM attribution in the corner."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
import xarray as xr

from railslosh.io.figures import pyplot, save_figure
from railslosh.study.analysis.geojson import segment_polyline
from railslosh.study.analysis.rail_field import xy_of
from railslosh.study.report.inputs import OSM_ATTRIBUTION
from railslosh.study.report.maps import MAP_HEIGHT, MAP_WIDTH, axis_labels, place_labels
from railslosh.track.planview import LONLAT, georeference

VALUE_LABEL = "95 % quantile of segment damage / static (larger rail) [-]"


def _lonlat_plan(fld: xr.Dataset, origin=None):
    """(station, lon, lat) of a field's plan, or None where it has no place on the Earth."""
    crs = fld.attrs.get("crs", "local")
    s, x, y = xy_of(fld)
    if crs == "local":
        if origin is None:
            return None
        plan = xr.Dataset(
            {"x": ("station", x), "y": ("station", y)}, coords={"station": s}, attrs={"crs": crs}
        )
        g = georeference(plan, origin)
        return g["station"].values, g["x"].values, g["y"].values
    if crs != LONLAT and "4326" not in str(crs):
        return None
    return s, x, y


def segment_q95(fld: xr.Dataset) -> np.ndarray:
    """Per segment, the larger over the rails of the 95 % quantile of relative damage."""
    q = [float(v) for v in fld["quantile"].values]
    i = q.index(0.95) if 0.95 in q else len(q) - 1
    rel = fld["relative_damage_quantile"].isel(quantile=i).transpose("rail", "segment").values
    return np.max(rel, axis=0)


def plot_network_map(
    fields: Mapping[str, xr.Dataset],
    ranking: pd.DataFrame,
    path,
    *,
    origins: Mapping | None = None,
    k: int = 10,
    attribution: str | None = OSM_ATTRIBUTION,
    title: str = "",
) -> list[str]:
    """Draw the network map to ``path``; returns the tracks drawn (those with a place on the
    Earth: lon/lat input, or a local track with an origin)."""
    from matplotlib.collections import LineCollection

    plt = pyplot()
    origins = origins or {}
    segs, vals, drawn, lines_xy = [], [], [], []
    for t, fld in fields.items():
        if fld is None or fld.attrs.get("refused"):
            continue
        plan = _lonlat_plan(fld, origins.get(t))
        if plan is None:
            continue
        s, x, y = plan
        line = (s, x, y)
        starts, ends = fld["segment_start"].values, fld["segment_end"].values
        segs += [
            segment_polyline(line, float(a), float(b)) for a, b in zip(starts, ends, strict=True)
        ]
        vals.append(segment_q95(fld))
        lines_xy.append((x, y))
        drawn.append(t)
    if not drawn:
        fig, ax = plt.subplots(figsize=(MAP_WIDTH, 3.0), layout="constrained")
        ax.set_axis_off()
        ax.text(
            0.5,
            0.5,
            "no track has along-rail statistics (field.nc) and a place on the Earth",
            ha="center",
            va="center",
        )
        save_figure(fig, path)
        return drawn
    allx = np.concatenate([a for a, _ in lines_xy])
    ally = np.concatenate([b for _, b in lines_xy])
    lat0 = float(np.mean(ally))
    w = max(float(np.ptp(allx)) * np.cos(np.deg2rad(lat0)), 1e-9)
    h = max(float(np.ptp(ally)), 1e-9)
    height = float(np.clip(MAP_WIDTH * h / w, *MAP_HEIGHT)) + 0.9
    fig, ax = plt.subplots(figsize=(MAP_WIDTH, height), layout="constrained")
    for x, y in lines_xy:
        ax.plot(x, y, color="0.85", lw=4, zorder=0, solid_capstyle="round")
    ax.set_aspect(1.0 / np.cos(np.deg2rad(lat0)), adjustable="datalim")
    xl, yl = axis_labels(LONLAT)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    n_lines = len({str(r) for r in ranking["line"]}) if len(ranking) else len(drawn)
    what = (
        f"{len(drawn)} lines"
        if n_lines >= len(drawn)
        else f"{len(drawn)} tracks of {n_lines} lines"
    )
    ax.set_title(title or f"Network: {what}, {VALUE_LABEL.split(' [')[0]}")
    lc = LineCollection(
        segs, array=np.concatenate(vals), cmap="inferno_r", linewidths=2.5, capstyle="butt"
    )
    ax.add_collection(lc)
    ax.autoscale_view()
    fig.colorbar(lc, ax=ax, label=VALUE_LABEL, location="bottom", shrink=0.6, aspect=40)
    if attribution:
        ax.text(
            0.995,
            0.005,
            attribution,
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=5.5,
            color="0.3",
            bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1.0},
        )
    top = ranking[ranking["track"].isin(drawn)].head(k) if not ranking.empty else ranking
    top = top[np.isfinite(top["lon"])] if not top.empty else top
    if not top.empty:
        cx, cy = top["lon"].values, top["lat"].values
        ax.plot(cx, cy, "o", mfc="none", mec="tab:blue", ms=9)
        texts = [
            f"{i}. {r.line} km {r.km:.3f}"
            + (f", R {r.radius_m:.0f} m" if np.isfinite(r.radius_m) else "")
            for i, r in enumerate(top.itertuples(), start=1)
        ]
        placed = place_labels(
            fig,
            ax,
            list(zip(cx, cy, strict=True)),
            texts,
            (allx, ally),
            fontsize=7,
            color="tab:blue",
        )
        shown = {a.get_text() for a in placed}
        rest = [i for i, t in enumerate(texts) if t not in shown]
        if rest:  # crowded: the rank alone ("#1") where the whole label finds no room
            short = place_labels(
                fig,
                ax,
                [(cx[i], cy[i]) for i in rest],
                [f"#{i + 1}" for i in rest],
                (allx, ally),
                avoid=placed,
                fontsize=7,
                color="tab:blue",
                fontweight="bold",
            )
            shown |= {texts[int(a.get_text()[1:]) - 1] for a in short}
        left = [t.split(".")[0] for t in texts if t not in shown]
        if left:  # no room even for the rank; the report's ranking lists them
            ax.text(
                0.005,
                0.995,
                f"not labelled (no room): {', '.join('#' + n for n in left)}; see the ranking",
                transform=ax.transAxes,
                ha="left",
                va="top",
                fontsize=6,
                color="tab:blue",
            )
    save_figure(fig, path)
    return drawn
