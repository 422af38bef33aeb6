"""Plan view (x, y) of a track from its curvature, and plan views from lon/lat polylines.

Convention (as :mod:`railslosh.track.geometry`, docs/tracks.md): curvature kappa in 1/m is
positive for a left-hand curve in the running direction; the heading
``theta(s) = int_0^s kappa`` is counter-clockwise positive; the track starts at (0, 0)
heading along +x, so +y is to the left of the start direction.  CRS ``"local"``: a
right-handed metric plane of unknown orientation and origin.

Between the curvature samples kappa is taken as linear in s (the project's first-order
hold), so theta is exactly quadratic there: theta is integrated with the trapezoid
(exact), and ``x = int cos(theta)``, ``y = int sin(theta)`` (Fresnel integrals) with
8-point Gauss-Legendre on sub-intervals whose heading change is at most 0.25 rad
(error at rounding level).

A plan view is passed around as an :class:`xarray.Dataset` with coordinate ``station``
(m) and variables ``x``, ``y`` and the attribute ``crs``, or as a tuple
``(station, x, y)``; :func:`as_plan` accepts both.  For lon/lat input (OSM, GeoJSON) x
is the longitude and y the latitude in degrees and ``crs`` is ``"EPSG:4326"``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.errors import TrackError

LOCAL = "local"
LONLAT = "EPSG:4326"
LONLAT_NAMES = {
    "EPSG:4326",
    "WGS84",
    "OGC:CRS84",
    "URN:OGC:DEF:CRS:OGC:1.3:CRS84",
    "URN:OGC:DEF:CRS:EPSG::4326",
}
MAX_DTHETA = 0.25  # rad per Gauss-Legendre sub-interval
_GL_T, _GL_W = np.polynomial.legendre.leggauss(8)


def local_plane(lon, lat):
    """The transforms WGS84 lon/lat <-> a local transverse Mercator plane (m, x east, y
    north), centred on the middle of the data's bounding box (scale 1 on the central
    meridian, so distances are true to ~1e-6 within 10 km): ``(forward, inverse)`` pyproj
    Transformers (always x = lon, y = lat)."""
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


def georeference(plan, origin) -> xr.Dataset:
    """A local plan view (metres, from (0, 0) along +x, +y to the left) placed on the Earth:
    ``origin`` = ``{"lon": deg, "lat": deg, "bearing_deg": deg}`` puts the plan's start at
    (lon, lat) with its first heading at ``bearing_deg`` clockwise from north.  The plan is
    rotated into east/north (E = x sin b - y cos b, N = x cos b + y sin b) in the transverse
    Mercator plane centred on the origin (scale 1 there: lengths true to 1e-6 within 9 km
    of it, 1e-5 within 28 km) and transformed to WGS84 lon/lat; the stations are kept."""
    from pyproj import Transformer

    s, x, y, crs = as_plan(plan)
    if is_lonlat(crs):
        raise TrackError("georeference: the plan view is in lon/lat already")
    try:
        lon0, lat0 = float(origin["lon"]), float(origin["lat"])
        b = np.radians(float(origin.get("bearing_deg", 0.0)))
    except (KeyError, TypeError, ValueError):
        raise TrackError(
            "origin: expected {lon: degrees, lat: degrees, bearing_deg: degrees clockwise "
            f"from north}}, got {origin!r}"
        ) from None
    if not (-180 <= lon0 <= 180 and -90 < lat0 < 90 and np.isfinite(b)):
        raise TrackError(f"origin: lon {lon0:g}, lat {lat0:g} are not a place on the Earth")
    east = x * np.sin(b) - y * np.cos(b)
    north = x * np.cos(b) + y * np.sin(b)
    tm = (
        f"+proj=tmerc +lat_0={lat0:.10f} +lon_0={lon0:.10f} +k=1 +x_0=0 +y_0=0 "
        "+ellps=WGS84 +units=m"
    )
    lon, lat = Transformer.from_crs(tm, "EPSG:4326", always_xy=True).transform(east, north)
    name = plan.attrs.get("track", "") if isinstance(plan, xr.Dataset) else ""
    return xr.Dataset(
        {
            "x": ("station", np.asarray(lon), {"units": "degrees_east", "long_name": "longitude"}),
            "y": ("station", np.asarray(lat), {"units": "degrees_north", "long_name": "latitude"}),
        },
        coords={"station": ("station", s, {"units": "m", "long_name": "station"})},
        attrs={
            "crs": LONLAT,
            "track": name,
            "georeference": f"start at lon {lon0:.7f}, lat {lat0:.7f}, first heading "
            f"{np.degrees(b):g} deg from north (local plan integrated from the curvature)",
        },
    )


def is_lonlat(crs) -> bool:
    return crs is not None and str(crs).strip().upper() in LONLAT_NAMES


def _check(station, curvature) -> tuple[np.ndarray, np.ndarray]:
    s = np.asarray(station, dtype=float)
    k = np.asarray(curvature, dtype=float)
    if s.ndim != 1 or s.shape != k.shape or s.size < 2:
        raise TrackError(
            f"plan view: station and curvature must be 1-D of equal length >= 2, "
            f"got {s.shape} and {k.shape}"
        )
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(k))):
        raise TrackError("plan view: station and curvature must be finite")
    if np.any(np.diff(s) <= 0):
        raise TrackError("plan view: station must increase strictly")
    return s, k


def heading(station, curvature) -> np.ndarray:
    """theta(s) in rad, 0 at the first station: trapezoid of kappa (exact for linear kappa)."""
    s, k = _check(station, curvature)
    return np.concatenate(([0.0], np.cumsum(0.5 * np.diff(s) * (k[1:] + k[:-1]))))


def plan_view(station, curvature) -> tuple[np.ndarray, np.ndarray]:
    """Plan-view coordinates (x, y) in m at ``station``, CRS "local" (see the module doc)."""
    s, k = _check(station, curvature)
    th = heading(s, k)
    h = np.diff(s)
    k0, dk = k[:-1], np.diff(k)
    # sub-intervals: the heading change in each is at most MAX_DTHETA
    span = h * np.maximum(np.abs(k[:-1]), np.abs(k[1:]))
    nsub = np.maximum(1, np.ceil(span / MAX_DTHETA)).astype(int)
    iv = np.repeat(np.arange(h.size), nsub)
    first = np.concatenate(([0], np.cumsum(nsub)[:-1]))
    j = np.arange(iv.size) - np.repeat(first, nsub)  # index of the sub-interval in its interval
    w = h[iv] / nsub[iv]
    # nodes t (distance from the interval start) of every sub-interval
    t = (j[:, None] + 0.5 * (1.0 + _GL_T[None, :])) * w[:, None]
    ang = th[iv][:, None] + k0[iv][:, None] * t + 0.5 * (dk[iv] / h[iv])[:, None] * t * t
    wt = 0.5 * w[:, None] * _GL_W[None, :]
    dx = np.bincount(iv, weights=(wt * np.cos(ang)).sum(axis=1), minlength=h.size)
    dy = np.bincount(iv, weights=(wt * np.sin(ang)).sum(axis=1), minlength=h.size)
    return np.concatenate(([0.0], np.cumsum(dx))), np.concatenate(([0.0], np.cumsum(dy)))


def plan_view_dataset(station, curvature, *, name: str = "") -> xr.Dataset:
    """:func:`plan_view` as a plan-view Dataset (x, y, heading over station; crs "local")."""
    s, k = _check(station, curvature)
    x, y = plan_view(s, k)
    return xr.Dataset(
        {
            "x": ("station", x, {"units": "m", "long_name": "plan-view x (start direction)"}),
            "y": (
                "station",
                y,
                {"units": "m", "long_name": "plan-view y (+ = left of start direction)"},
            ),
            "heading": (
                "station",
                heading(s, k),
                {"units": "rad", "long_name": "heading, counter-clockwise"},
            ),
            "curvature": (
                "station",
                k,
                {"units": "1/m", "long_name": "curvature, + = left-hand curve"},
            ),
        },
        coords={"station": ("station", s, {"units": "m", "long_name": "station"})},
        attrs={
            "crs": LOCAL,
            "track": name,
            "note": "integrated from curvature: starts at (0, 0) heading +x; +y left",
        },
    )


def plan_of_track(track) -> xr.Dataset:
    """Plan view of a :class:`railslosh.track.geometry.Track` (integrated from its curvature)."""
    return plan_view_dataset(track.station, track.curvature, name=track.name)


def plan_from_lonlat(lon, lat, *, name: str = "") -> xr.Dataset:
    """Plan view of a WGS84 lon/lat polyline; station = chord length in the local transverse
    Mercator plane of :func:`local_plane` (as the track readers count it), so the stations
    match a track loaded from the same points."""
    lon = np.asarray(lon, dtype=float)
    lat = np.asarray(lat, dtype=float)
    px, py = (np.asarray(a, dtype=float) for a in local_plane(lon, lat)[0].transform(lon, lat))
    station = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))))
    return xr.Dataset(
        {
            "x": ("station", lon, {"units": "degrees_east", "long_name": "longitude (WGS84)"}),
            "y": ("station", lat, {"units": "degrees_north", "long_name": "latitude (WGS84)"}),
        },
        coords={"station": ("station", station, {"units": "m", "long_name": "station"})},
        attrs={"crs": LONLAT, "track": name},
    )


def as_plan(plan, crs: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """(station, x, y, crs) from a plan-view Dataset or a (station, x, y) tuple."""
    if isinstance(plan, xr.Dataset):
        s, x, y = (np.asarray(plan[k].values, dtype=float) for k in ("station", "x", "y"))
        crs = crs or plan.attrs.get("crs", LOCAL)
    else:
        try:
            s, x, y = (np.asarray(a, dtype=float) for a in plan)
        except (TypeError, ValueError):
            raise TrackError("plan view: expected a Dataset or a (station, x, y) tuple") from None
    if not (s.ndim == 1 and s.shape == x.shape == y.shape and s.size >= 2):
        raise TrackError("plan view: station, x and y must be 1-D of equal length >= 2")
    if np.any(np.diff(s) <= 0) or not np.all(np.isfinite(np.r_[s, x, y])):
        raise TrackError("plan view: stations must increase strictly and all values be finite")
    return s, x, y, str(crs or LOCAL)


def at_stations(plan, stations, crs: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """x, y linearly interpolated at ``stations`` (TrackError outside the plan)."""
    s, x, y, _ = as_plan(plan, crs)
    q = np.asarray(stations, dtype=float)
    tol = 1e-9 * max(1.0, abs(s[-1]))
    if q.size and (q.min() < s[0] - tol or q.max() > s[-1] + tol):
        raise TrackError(
            f"plan view covers stations {s[0]:g}..{s[-1]:g} m; asked for {q.min():g}..{q.max():g} m"
        )
    return np.interp(q, s, x), np.interp(q, s, y)
