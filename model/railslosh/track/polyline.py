"""Plan-view polylines: GeoJSON reading, OSM way chaining, projection, curvature estimate.

A polyline gives positions, not curvature, so curvature is ESTIMATED here
(``Track.estimated`` is True):

1. lon/lat (WGS84) are projected with pyproj to a local transverse Mercator
   plane centred on the data (x east, y north, m);
2. each chord's heading ``atan2(dy, dx)`` is assigned to its midpoint's arc
   length (for a circle the chord direction equals the tangent there, whatever
   the spacing), unwrapped and interpolated linearly onto the station grid
   (extended linearly beyond the first and last midpoints);
3. chords longer than ``smoothing_length / 2`` are taken as straight (OSM nodes
   are up to ~1 km apart on straights): their heading is held along the chord
   (samples every ``smoothing_length / 8`` at most), so a turn at their end is
   not spread over half of a long chord;
4. the heading is differentiated with a derivative-of-Gaussian kernel of
   standard deviation ``smoothing_length`` (truncated at 4 sigma, normalised to
   be exact for a linear heading); the heading is extended beyond both ends by
   point reflection so a constant curvature stays constant up to the ends.

Counter-clockwise turns (left-hand in the running direction) come out positive.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np

from railslosh.errors import TrackError
from railslosh.track.geometry import DEFAULT_DS, Track, station_grid
from railslosh.track.plausibility import check_path

#: Default standard deviation (m) of the Gaussian heading-derivative kernel.
DEFAULT_SMOOTHING_LENGTH = 50.0
#: Consecutive plan-view points must be at least this far apart (m).
MIN_POINT_SPACING = 1e-3


# ---------------------------------------------------------------------- curvature estimate
def check_smoothing_length(smoothing_length, ds: float, where: str) -> float:
    if smoothing_length is None:
        return DEFAULT_SMOOTHING_LENGTH
    try:
        sl = float(smoothing_length)
    except (TypeError, ValueError):
        sl = math.nan
    if not (math.isfinite(sl) and sl >= 2 * ds):
        raise TrackError(
            f"{where}: smoothing_length must be a length in m of at least 2 ds = {2 * ds:g} m, "
            f"got {smoothing_length!r}"
        )
    return sl


def estimate_curvature(
    x,
    y,
    *,
    ds: float = DEFAULT_DS,
    smoothing_length: float = DEFAULT_SMOOTHING_LENGTH,
    where: str = "polyline",
    point_label: Callable[[int], str] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Estimate curvature (1/m, + = counter-clockwise) of the plan-view polyline (x, y) in m.

    Returns ``(station, curvature)`` on the grid 0, ds, ..., floor(L/ds) ds with L the
    polyline length.  ``point_label(i)`` names point i (0-based) in error messages.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    label = point_label or (lambda i: f"point {i + 1}")
    if x.ndim != 1 or x.shape != y.shape:
        raise TrackError(f"{where}: x and y must be 1-D arrays of equal length")
    if x.size < 3:
        raise TrackError(f"{where}: a plan-view polyline needs at least 3 points, got {x.size}")
    bad = np.flatnonzero(~(np.isfinite(x) & np.isfinite(y)))
    if bad.size:
        raise TrackError(f"{where}: {label(int(bad[0]))} has a NaN or infinite coordinate")
    chord = np.hypot(np.diff(x), np.diff(y))
    close = np.flatnonzero(chord < MIN_POINT_SPACING)
    if close.size:
        i = int(close[0])
        raise TrackError(
            f"{where}: {label(i)} and {label(i + 1)} are {chord[i] * 1e3:.3g} mm apart; "
            f"consecutive points must be at least {MIN_POINT_SPACING * 1e3:g} mm apart "
            "(remove duplicates)"
        )
    total = float(np.sum(chord))
    if total < 2 * ds:
        raise TrackError(
            f"{where}: polyline length {total:g} m is shorter than 2 ds = {2 * ds:g} m"
        )
    heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
    # chords longer than smoothing_length/2 are taken as straight: their heading is held
    # along them (split into pieces of at most smoothing_length/8); shorter chords carry
    # their heading at their midpoint only
    long = chord > 0.5 * smoothing_length
    nsub = np.where(long, np.ceil(chord / (smoothing_length / 8.0)), 1).astype(int)
    piece = np.repeat(chord / nsub, nsub)
    edges = np.concatenate(([0.0], np.cumsum(piece)))
    mid = 0.5 * (edges[:-1] + edges[1:])
    head = np.repeat(heading, nsub)
    grid = station_grid(edges[-1], ds)
    theta = np.interp(grid, mid, head)
    # before the first and after the last midpoint: extend the heading linearly
    if mid.size > 1:
        first, last = grid < mid[0], grid > mid[-1]
        theta[first] = head[0] + (grid[first] - mid[0]) * (head[1] - head[0]) / (mid[1] - mid[0])
        theta[last] = head[-1] + (grid[last] - mid[-1]) * (head[-1] - head[-2]) / (
            mid[-1] - mid[-2]
        )
    return grid, _gaussian_derivative(theta, ds, smoothing_length)


def _gaussian_derivative(theta: np.ndarray, ds: float, sigma: float) -> np.ndarray:
    from scipy.ndimage import correlate1d

    half = int(math.ceil(4.0 * sigma / ds))
    k = np.arange(-half, half + 1) * ds
    phi = np.exp(-0.5 * (k / sigma) ** 2)
    weights = k * phi / np.sum(k * k * phi)  # exact slope for a linear signal
    n = theta.size
    p = min(half, n - 1)
    head = 2.0 * theta[0] - theta[1 : p + 1][::-1]  # point reflection keeps the end slope
    tail = 2.0 * theta[-1] - theta[n - 1 - p : n - 1][::-1]
    ext = np.concatenate((head, theta, tail))
    return correlate1d(ext, weights, mode="nearest")[p : p + n]


def track_from_polyline(
    x,
    y,
    *,
    name: str,
    ds: float = DEFAULT_DS,
    smoothing_length=None,
    source: str = "",
    description: str = "",
    where: str | None = None,
    point_label: Callable[[int], str] | None = None,
) -> Track:
    """Track with curvature estimated from plan-view points (x, y) in m; no cant;
    ``estimated=True``."""
    where = where or source or f"track {name!r}"
    sl = check_smoothing_length(smoothing_length, ds, where)
    check_path(x, y, where, point_label)  # a warning: points out of order
    station, kappa = estimate_curvature(
        x, y, ds=ds, smoothing_length=sl, where=where, point_label=point_label
    )
    note = f"curvature estimated from {np.size(x)} plan-view points, smoothing length {sl:g} m"
    return Track(
        name=name,
        station=station,
        curvature=kappa,
        cant=np.zeros_like(kappa),
        ds=ds,
        source=source,
        description=f"{description}; {note}" if description else note,
        estimated=True,
    )


# ---------------------------------------------------------------------- projection
def project_lonlat(lon, lat) -> tuple[np.ndarray, np.ndarray]:
    """Project WGS84 lon/lat (degrees) to the local transverse Mercator plane of
    :func:`railslosh.track.planview.local_plane` (m, x east, y north)."""
    from railslosh.track.planview import local_plane  # (xarray, only for lon/lat input)

    lon = np.asarray(lon, dtype=float)
    lat = np.asarray(lat, dtype=float)
    x, y = local_plane(lon, lat)[0].transform(lon, lat)
    return np.asarray(x, dtype=float), np.asarray(y, dtype=float)


# ---------------------------------------------------------------------- GeoJSON
class LineFeature:
    """One LineString (or one part of a MultiLineString) of a GeoJSON file."""

    __slots__ = ("index", "name", "ident", "coords", "props")

    def __init__(self, index: int, name: str | None, ident: str, coords: np.ndarray, props=None):
        self.index = index  # 1-based feature number in the file
        self.name = name
        self.ident = ident  # OSM id ("way/123") if given, else "feature N"
        self.coords = coords  # (n, 2) lon, lat
        self.props = props or {}  # the feature's properties (OSM tags)


def read_json(path: Path):
    """Parse a JSON file; malformed JSON is a TrackError naming the line."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise TrackError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except UnicodeDecodeError:
        raise TrackError(f"{path}: not a UTF-8 text file") from None


def read_geojson_lines(path, top=None) -> tuple[list[LineFeature], dict]:
    """All LineStrings of a GeoJSON file (FeatureCollection, Feature or bare geometry).

    ``top`` is the already parsed file, if at hand.  Returns ``(lines, top)``."""
    path = Path(path)
    if top is None:
        top = read_json(path)
    if not isinstance(top, dict) or "type" not in top:
        raise TrackError(f"{path}: not GeoJSON (no top-level 'type')")
    if top["type"] == "FeatureCollection":
        features = top.get("features")
        if not isinstance(features, list):
            raise TrackError(f"{path}: FeatureCollection without a 'features' list")
    elif top["type"] == "Feature":
        features = [top]
    else:
        features = [{"type": "Feature", "properties": {}, "geometry": top}]
    lines: list[LineFeature] = []
    for n, feat in enumerate(features, start=1):
        if not isinstance(feat, dict):
            raise TrackError(f"{path}: feature {n} is not a JSON object")
        geom = feat.get("geometry") or {}
        props = feat.get("properties") or {}
        if not isinstance(geom, dict) or not isinstance(props, dict):
            raise TrackError(f"{path}: feature {n}: 'geometry' and 'properties' must be objects")
        kind = geom.get("type")
        if kind == "LineString":
            parts = [geom.get("coordinates")]
        elif kind == "MultiLineString":
            parts = geom.get("coordinates")
            if not isinstance(parts, list):
                raise TrackError(f"{path}: feature {n}: MultiLineString without a coordinate list")
        else:
            continue
        name = props.get("name")
        ident = str(props.get("@id") or feat.get("id") or f"feature {n}")
        for part in parts:
            lines.append(
                LineFeature(
                    n,
                    None if name is None else str(name),
                    ident,
                    _coords(part, f"{path}: feature {n} ({ident})"),
                    props,
                )
            )
    return lines, top


def _coords(raw, where: str) -> np.ndarray:
    if not isinstance(raw, list) or len(raw) < 2:
        raise TrackError(f"{where}: a LineString needs a list of at least 2 [lon, lat] positions")
    out = np.empty((len(raw), 2))
    for i, pos in enumerate(raw):
        if not (
            isinstance(pos, list)
            and len(pos) >= 2
            and all(isinstance(c, int | float) and not isinstance(c, bool) for c in pos[:2])
        ):
            raise TrackError(f"{where}: position {i + 1} is {pos!r}; expected [lon, lat] numbers")
        lon, lat = float(pos[0]), float(pos[1])
        if not (
            math.isfinite(lon) and math.isfinite(lat) and -180 <= lon <= 180 and -90 <= lat <= 90
        ):
            raise TrackError(
                f"{where}: position {i + 1} = [{lon}, {lat}] is not a WGS84 lon/lat in degrees"
            )
        out[i] = lon, lat
    return out


def name_summary(lines: list[LineFeature], limit: int = 8) -> str:
    """'Westbahn (400 ways), ...' for error messages."""
    counts = Counter(f.name for f in lines if f.name is not None)
    if not counts:
        return "none of them has a 'name' property"
    shown = ", ".join(
        f"{name!r} ({n} way{'s' if n > 1 else ''})" for name, n in counts.most_common(limit)
    )
    more = len(counts) - limit
    return shown + (f", and {more} more" if more > 0 else "")


def _approx_length(coords: np.ndarray) -> float:
    """Length in m of a lon/lat polyline (equirectangular, for messages only)."""
    lat = np.radians(coords[:, 1])
    dx = np.radians(np.diff(coords[:, 0])) * np.cos(0.5 * (lat[1:] + lat[:-1]))
    return float(np.sum(np.hypot(dx, np.diff(lat))) * 6371008.8)


def chain_ways(ways: list[LineFeature], name: str, where: str) -> np.ndarray:
    """Chain ways that share end nodes into one polyline, (n, 2) lon/lat.

    Ways are reversed as needed; the result keeps the direction of the first way in
    file order.  A branch (3 or more ways at one node) or a gap (more than one
    connected piece) raises TrackError naming the line and what is wrong."""
    return _chain(ways, name, where)[1]


def _chain(
    ways: list[LineFeature], name: str, where: str
) -> tuple[list[tuple[LineFeature, bool]], np.ndarray]:
    """:func:`chain_ways`, also returning the ways in running order with their direction
    (True: along the way's own node order)."""
    line = f"{where}: line {name!r}"
    if not ways:
        raise TrackError(f"{line}: no ways")

    def key(p) -> tuple[int, int]:
        return (round(p[0] * 1e7), round(p[1] * 1e7))  # OSM stores 7 decimals

    at: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for w, way in enumerate(ways):
        a, b = key(way.coords[0]), key(way.coords[-1])
        if a == b:
            raise TrackError(
                f"{line}: way {way.ident} is closed (starts where it ends); cannot chain a loop"
            )
        at.setdefault(a, []).append((w, 0))
        at.setdefault(b, []).append((w, 1))
    for node, ends in at.items():
        if len(ends) > 2:
            ids = ", ".join(ways[w].ident for w, _ in ends)
            raise TrackError(
                f"{line} branches: {len(ends)} ways meet at lon {node[0] / 1e7:.7f}, "
                f"lat {node[1] / 1e7:.7f} "
                f"({ids}); a track must be one unbranched chain of ways"
            )
    used = [False] * len(ways)

    def walk(w: int, forward: bool) -> list[tuple[int, bool]]:
        chain = []
        while True:
            used[w] = True
            chain.append((w, forward))
            end = key(ways[w].coords[-1] if forward else ways[w].coords[0])
            nxt = [(v, e) for v, e in at[end] if not used[v]]
            if not nxt:
                return chain
            w, e = nxt[0]
            forward = e == 0

    pieces = []
    for ends in at.values():  # start at chain ends (nodes used by one way)
        if len(ends) == 1 and not used[ends[0][0]]:
            w, e = ends[0]
            pieces.append(walk(w, forward=e == 0))
    for w in range(len(ways)):  # what is left are closed rings
        if not used[w]:
            pieces.append(walk(w, forward=True))
    polylines = [_join(ways, p) for p in pieces]
    if len(pieces) > 1:
        lengths = sorted((_approx_length(c) for c in polylines), reverse=True)
        shown = ", ".join(f"{x / 1e3:.2f} km" for x in lengths[:6])
        raise TrackError(
            f"{line} has gaps: its {len(ways)} ways form {len(pieces)} separate pieces ({shown}) "
            "instead of one chain sharing end nodes"
        )
    chain, coords = pieces[0], polylines[0]
    first = min(chain)  # the way listed first in the file keeps its direction
    if not first[1]:
        coords = coords[::-1]
        chain = [(w, not fwd) for w, fwd in reversed(chain)]
    return [(ways[w], fwd) for w, fwd in chain], coords


def _join(ways: list[LineFeature], chain: list[tuple[int, bool]]) -> np.ndarray:
    parts = []
    for i, (w, forward) in enumerate(chain):
        c = ways[w].coords if forward else ways[w].coords[::-1]
        parts.append(c if i == 0 else c[1:])  # drop the shared node
    return np.concatenate(parts)


def _select_line(
    path: Path, lines: list[LineFeature], line_name: str | None
) -> tuple[np.ndarray, str, int, list[tuple[LineFeature, bool]]]:
    if not lines:
        raise TrackError(f"{path}: the GeoJSON file contains no LineString (a track needs one)")
    if line_name is None:
        if len(lines) == 1:
            return lines[0].coords, lines[0].name or path.stem, 1, [(lines[0], True)]
        names = {f.name for f in lines}
        if len(names) == 1 and None not in names:  # every way belongs to one line: chain it
            (only,) = names
            parts, coords = _chain(lines, only, str(path))
            return coords, only, len(lines), parts
        raise TrackError(
            f"{path}: contains {len(lines)} LineStrings; choose one line by its name "
            f"(line_name / --line-name). Names: {name_summary(lines)}"
        )
    ways = [f for f in lines if f.name == line_name]
    if not ways:
        raise TrackError(
            f"{path}: no LineString has name {line_name!r}. Names: {name_summary(lines)}"
        )
    parts, coords = _chain(ways, line_name, str(path))
    return coords, line_name, len(ways), parts


def check_line_choice(path, line_name: str | None = None) -> str:
    """The name of the line a GeoJSON file gives for ``line_name`` (None: the file's only
    LineString, or the one line all its ways belong to); a TrackError otherwise (the same
    as reading the track would raise, without chaining or resampling)."""
    path = Path(path)
    lines, _ = read_geojson_lines(path)
    if not lines:
        raise TrackError(f"{path}: the GeoJSON file contains no LineString (a track needs one)")
    names = {f.name for f in lines}
    if line_name is None:
        if len(lines) == 1:
            return lines[0].name or path.stem
        if len(names) == 1 and None not in names:
            return next(iter(names))
        raise TrackError(
            f"{path}: contains {len(lines)} LineStrings of {len(names)} lines; choose one line "
            f"by its name (line_name / --line-name). Names: {name_summary(lines)}"
        )
    if line_name not in names:
        raise TrackError(
            f"{path}: no LineString has name {line_name!r}. Names: {name_summary(lines)}"
        )
    return line_name


def chain_osm_line(path, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Chain the ways of an OSM GeoJSON export whose tag ``name`` equals ``name`` into one polyline.

    Returns ``(lon, lat)`` arrays in degrees.  Raises TrackError if the line is absent,
    branches or has gaps."""
    path = Path(path)
    lines, _ = read_geojson_lines(path)
    coords, _, _, _ = _select_line(path, lines, name)
    return coords[:, 0].copy(), coords[:, 1].copy()


def load_geojson(
    path, *, ds: float, smoothing_length=None, line_name: str | None = None, top=None
) -> Track:
    """Track from a GeoJSON LineString (or the OSM ways named ``line_name``), curvature
    estimated."""
    path = Path(path)
    lines, top = read_geojson_lines(path, top)
    coords, name, n_ways, parts = _select_line(path, lines, line_name)
    x, y = project_lonlat(coords[:, 0], coords[:, 1])
    chained = line_name is not None or n_ways > 1
    what = f"line {name!r} ({n_ways} ways chained)" if chained else f"LineString {name!r}"
    osm = "openstreetmap" in str(top.get("copyright", "")).lower()
    credit = " (c) OpenStreetMap contributors, ODbL" if osm else ""
    track = track_from_polyline(
        x,
        y,
        name=name,
        ds=ds,
        smoothing_length=smoothing_length,
        source=str(path),
        description=f"{what} from {path.name}{credit}",
        point_label=lambda i: f"point {i + 1} (lon {coords[i, 0]:.7f}, lat {coords[i, 1]:.7f})",
    )
    starts = np.cumsum([0] + [len(f.coords) - 1 for f, _ in parts[:-1]])
    limit, note = osm_speed_limits(parts, starts, x, y, track.station)
    return dataclasses.replace(
        track,
        lonlat=np.array(coords, dtype=float),
        speed_limit=limit,
        speed_limit_source=note,
    )


# ---------------------------------------------------------------------- OSM speed limits
def osm_speed_limits(
    parts: list[tuple[LineFeature, bool]], starts, x, y, station
) -> tuple[np.ndarray | None, str]:
    """``(speed_limit, source)`` of a chained polyline: each way's ``maxspeed`` for its
    direction of travel (:func:`railslosh.track.osm_tags.way_maxspeed`), in m/s, on the
    stations along that way (NaN where none is known); ``starts[j]``: the index of way j's
    first point in the polyline (x, y in m). None when no way has a maxspeed tag."""
    from railslosh.track.osm_tags import way_maxspeed

    tagged = [
        any(k in f.props for k in ("maxspeed", "maxspeed:forward", "maxspeed:backward"))
        for f, _ in parts
    ]
    if not any(tagged):
        return None, ""
    found = [way_maxspeed(f.props, fwd) for f, fwd in parts]
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))
    bounds = arc[np.asarray(starts, dtype=int)]
    way = np.clip(np.searchsorted(bounds, station, side="right") - 1, 0, len(parts) - 1)
    kmh = np.array([np.nan if v is None else v for v, _, _ in found])
    limit = kmh[way] / 3.6
    return limit, speed_limit_note(found)


def speed_limit_note(found: list[tuple[float | None, str, str]]) -> str:
    """'OSM maxspeed on 60 of 65 ways (...); 5 without a limit: 4 missing, 1 'signals''."""
    n = len(found)
    have = [(r, tag) for v, r, tag in found if v is not None]
    why = Counter(r for v, r, _ in found if v is None)
    directional = sum(tag != "maxspeed" for _, tag in have)
    units = Counter(r for r, _ in have if r != "km/h")
    text = f"OSM maxspeed on {len(have)} of {n} ways"
    extra = []
    if directional:
        extra.append(f"{directional} by maxspeed:forward/backward for the direction of travel")
    extra += [f"{k} {r}" for r, k in sorted(units.items())]
    if extra:
        text += f" ({'; '.join(extra)})"
    if why:
        shown = ", ".join(f"{k} {r}" for r, k in sorted(why.items(), key=lambda kv: -kv[1]))
        text += f"; {sum(why.values())} without a limit (NaN): {shown}"
    return text


def load_network_track(
    path, network, *, ds: float, smoothing_length=None, name: str | None = None, top=None
) -> Track:
    """The track of one chain of an OSM network (:mod:`railslosh.track.network`):
    ``network`` is its entry (``line``, ``number``, ``chain`` of ``[feature index, OSM id,
    forward]``), the ways joined in that order and direction, curvature estimated, speed
    limits from ``maxspeed``."""
    path = Path(path)
    if top is None:
        top = read_json(path)
    features = top.get("features") if isinstance(top, dict) else None
    if not isinstance(features, list):
        raise TrackError(f"{path}: not a GeoJSON FeatureCollection (a network needs one)")
    line, number, chain = network["line"], network["number"], network["chain"]
    parts: list[tuple[LineFeature, bool]] = []
    for index, ident, forward in chain:
        feat = features[index] if 0 <= index < len(features) else None
        props = (feat or {}).get("properties") or {}
        got = str(props.get("@id") or (feat or {}).get("id") or f"feature {index + 1}")
        geom = (feat or {}).get("geometry") or {}
        if got != ident or geom.get("type") != "LineString":
            raise TrackError(
                f"{path}: feature {index + 1} is {got}, not {ident}: the file changed since "
                "the network was expanded; rebuild the DAG (rerun snakemake)"
            )
        coords = _coords(geom.get("coordinates"), f"{path}: feature {index + 1} ({ident})")
        parts.append((LineFeature(index + 1, props.get("name"), ident, coords, props), forward))
    points: list = []
    starts = []
    for j, (f, forward) in enumerate(parts):
        c = f.coords if forward else f.coords[::-1]
        starts.append(max(len(points) - 1, 0))
        for p in c if j == 0 else c[1:]:
            if not points or p[0] != points[-1][0] or p[1] != points[-1][1]:
                points.append(p)  # a repeated node (OSM: one position twice) dropped
    coords = np.array(points, dtype=float)
    x, y = project_lonlat(coords[:, 0], coords[:, 1])
    osm = "openstreetmap" in str(top.get("copyright", "")).lower()
    credit = " (c) OpenStreetMap contributors, ODbL" if osm else ""
    named = [f.ident + ("" if fwd else " (reversed)") for f, fwd in parts]
    if len(named) > 8:  # the whole chain is the entry's (track.nc's track_options)
        named = [*named[:4], f"... {len(named) - 6} more ...", *named[-2:]]
    ways = ", ".join(named)
    track = track_from_polyline(
        x,
        y,
        name=name or f"{line} {number}",
        ds=ds,
        smoothing_length=smoothing_length,
        source=str(path),
        description=(
            f"line {line!r}, track {number} of the network {path.name}{credit}: "
            f"{len(parts)} ways chained ({ways})"
        ),
        point_label=lambda i: f"point {i + 1} (lon {coords[i, 0]:.7f}, lat {coords[i, 1]:.7f})",
    )
    limit, note = osm_speed_limits(parts, starts, x, y, track.station)
    return dataclasses.replace(
        track,
        lonlat=coords,
        speed_limit=limit,
        speed_limit_source=note,
    )


def track_stats(track: Track) -> dict:
    """The numbers a network's accounting shows for one of its tracks: ``length_m``,
    ``curves``, ``min_radius_m``, ``limits_kmh`` ((low, high) or None) and
    ``no_limit_share`` (the share of stations without a limit; 1 without limits)."""
    lim = track.speed_limit
    known = np.asarray([] if lim is None else lim[np.isfinite(lim)])
    return {
        "length_m": float(track.length),
        "curves": int(track.n_curves),
        "min_radius_m": float(track.min_radius),
        "limits_kmh": None if not known.size else (known.min() * 3.6, known.max() * 3.6),
        "no_limit_share": 1.0 if lim is None else float(np.mean(~np.isfinite(lim))),
    }


def network_stats(net, *, ds: float = DEFAULT_DS, smoothing_length=None) -> dict[str, dict]:
    """track name -> :func:`track_stats` of every track of a network
    (:class:`railslosh.track.network.Network`), each built from its chain."""
    top = read_json(Path(net.path))
    return {
        t.name: track_stats(
            load_network_track(
                net.path, t.entry(), ds=ds, smoothing_length=smoothing_length, top=top
            )
        )
        for t in net.tracks
    }
