"""The GeoJSON of the along-rail statistics: one LineString per segment and rail.

Conventions (docs/field.md):

* the plan view ``xy`` is a Dataset or ``(station, x, y)`` (:mod:`railslosh.track.planview`);
  its CRS is ``"local"`` (metres, integrated from curvature), any projected CRS in metres
  (named, e.g. ``"EPSG:2056"``), or WGS84 lon/lat (``"EPSG:4326"``, e.g. OSM input);
* each segment is the plan-view polyline from its start to its end station (linear
  interpolation of the plan at both ends, the plan's own points in between);
* each rail is offset laterally by ``rail_offset`` (default 0.745 m, half the default
  contact arm of 1.49 m): the right rail to the right of the running direction, the left
  rail to the left, so the two rails' features do not overlap.  With lon/lat input the
  offset is applied in the local transverse Mercator plane of
  :func:`railslosh.track.planview.local_plane` (as the track readers project) and
  transformed back;
* the GeoJSON is RFC 7946: WGS84 lon/lat only.  A track in local metres gets one only when
  it is georeferenced (``origin``: the lon/lat of its start and the bearing of its first
  heading, :func:`railslosh.track.planview.georeference`); otherwise it has no GeoJSON, and
  :func:`segments_table` (``segments.csv``, local x/y) holds the same segments.

Writing the file: :func:`railslosh.io.geojson.write_geojson`.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.io.geojson import write_geojson
from railslosh.study.analysis.hotspots import quantile_name
from railslosh.track.planview import LONLAT, as_plan, georeference, is_lonlat, local_plane

RAIL_OFFSET = 0.745  # m: half of the default contact arm (1.49 m)
SIDE = {"right": -1.0, "left": 1.0}  # along the left normal


def rail_lines(xy, crs=None, *, rail_offset: float = RAIL_OFFSET) -> dict[str, tuple]:
    """Per rail, (station, x, y) of the plan offset by ``rail_offset`` to that rail's side."""
    s, x, y, crs = as_plan(xy, crs)
    geo = is_lonlat(crs)
    if geo:
        fwd, inv = local_plane(x, y)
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
        if "indices_masked" in f:  # the indices are null there (docs/field.md)
            cols["indices_masked"] = f["indices_masked"].values.astype(bool)
    return {
        k: [_py(x) for x in (v.tolist() if isinstance(v, np.ndarray) else v)]
        for k, v in cols.items()
    }


def segments_geojson(
    stats: xr.Dataset,
    field: xr.Dataset | None,
    xy,
    crs: str | None = None,
    *,
    rail_offset: float = RAIL_OFFSET,
    path=None,
    digits: int = 8,
    origin=None,
    columns: dict | None = None,
) -> dict:
    """GeoJSON FeatureCollection (RFC 7946, WGS84 lon/lat): one LineString per segment and
    rail with its statistics, each rail offset by ``rail_offset`` to its side.

    A plan in local metres needs ``origin`` (see the module doc); without it the plan has no
    place on the Earth and this raises :class:`StudyError`.  ``path``: also write it there
    (atomically).  Coordinates are rounded to ``digits`` decimals (8: about 1 mm).
    ``columns``: more properties, name -> one JSON-ready value per segment (the same on
    both rails), put first (the network's line, track, km, curve radius:
    :func:`railslosh.study.analysis.network.network_geojson`)."""
    _, _, _, crs = as_plan(xy, crs)
    if not is_lonlat(crs):
        if origin is None:
            raise StudyError(
                "no GeoJSON for a track in local metres (integrated from its curvature): it "
                "has no place on the Earth; give the track the option origin: {lon, lat, "
                "bearing_deg} to georeference it (segments.csv has its local x/y)"
            )
        xy = georeference(xy if isinstance(xy, xr.Dataset) else _as_dataset(xy), origin)
        crs = LONLAT
    lines = rail_lines(xy, crs, rail_offset=rail_offset)
    features = []
    for rail in [str(r) for r in stats["rail"].values]:
        if rail not in lines:
            raise StudyError(f"rail '{rail}' is not one of: {', '.join(SIDE)}")
        cols = property_columns(stats, field, rail)
        if columns:
            cols = {**dict(columns), **cols}
            cols = {k: cols[k] for k in [*columns, *[c for c in cols if c not in columns]]}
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
    if path is not None:
        write_geojson(fc, path)
    return fc


def _as_dataset(xy) -> xr.Dataset:
    s, x, y, crs = as_plan(xy)
    return xr.Dataset(
        {"x": ("station", x), "y": ("station", y)}, coords={"station": s}, attrs={"crs": crs}
    )


def segments_table(stats: xr.Dataset, field: xr.Dataset | None, xy, crs: str | None = None):
    """The segments of every rail as a table (pandas DataFrame): the GeoJSON's properties
    and the plan-view x, y of each segment's start, centre and end on the centre line, in
    the plan's coordinates (local metres, or lon/lat degrees); ``crs`` names them."""
    import pandas as pd

    s, x, y, crs = as_plan(xy, crs)
    parts = []
    for rail in [str(r) for r in stats["rail"].values]:
        cols = property_columns(stats, field, rail)
        for where, st in (
            ("start", stats["segment_start"].values),
            ("centre", stats["segment_centre"].values),
            ("end", stats["segment_end"].values),
        ):
            cols[f"x_{where}"] = np.interp(st, s, x).tolist()
            cols[f"y_{where}"] = np.interp(st, s, y).tolist()
        parts.append(pd.DataFrame(cols))
    out = pd.concat(parts, ignore_index=True)
    out.attrs["crs"] = crs
    return out
