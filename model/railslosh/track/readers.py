"""Track file readers and the canonical CSV writer.

Formats (see ``docs/tracks.md``):

1. CSV of points: ``station`` plus ``curvature`` or ``radius``, optional ``cant``
   (also the canonical format written by :func:`write_track_csv`);
2. design elements, as YAML (``elements:`` list) or CSV (column ``kind``);
3. TTOBench track JSON (``curvatures.values``; positive radius = RIGHT turn there);
4. plan-view polylines: GeoJSON LineString (lon/lat) or CSV with ``x``, ``y`` (m),
   handled by :mod:`railslosh.track.polyline` (curvature estimated).

Every malformed input raises :class:`railslosh.errors.TrackError` naming the file,
the line or element, and what is allowed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railslosh.errors import TrackError
from railslosh.io.atomic import atomic_write_text
from railslosh.io.csvtable import separator_problem, split_table
from railslosh.track import formats
from railslosh.track.elements import (
    _ELEMENT_KEYS,
    ELEMENT_KINDS,
    _check_cant,
    _curvature_of_radius,
    _number,
    _read_yaml,
    element_knots,
    element_limit,
    track_from_elements,
)
from railslosh.track.geometry import DEFAULT_DS, Track, check_cant_side, track_from_arrays
from railslosh.track.plausibility import check_grid, check_track
from railslosh.track.polyline import chain_osm_line, load_geojson, read_json, track_from_polyline

__all__ = ["load_track", "write_track_csv", "chain_osm_line", "ELEMENT_KINDS"]

_POINT_COLUMNS = ("station", "curvature", "radius", "cant", "speed_limit_kmh")
_XY_COLUMNS = ("x", "y")


# ---------------------------------------------------------------------- entry point
def load_track(
    path,
    *,
    ds: float = DEFAULT_DS,
    smoothing_length=None,
    line_name: str | None = None,
    allow_reverse_cant: bool = False,
    cant: str = "from_file",
    design_speed_kmh: float | None = None,
    network: dict | None = None,
    speed_limits="from_file",
) -> Track:
    """Read a track file (format chosen by extension and content) onto the grid of step ``ds`` (m).

    An existing :class:`Track` is returned as is.  ``smoothing_length`` (m) applies to
    plan-view polylines only (default 50 m); ``line_name`` picks one line of a GeoJSON
    file (OSM ways with that ``name`` are chained).  Both are ignored for the other
    formats, so one set of options can serve a list of tracks of mixed formats.  Cant on the
    inner rail of a curve is an error naming the station unless ``allow_reverse_cant``.
    ``cant``: ``from_file`` (default), ``design_rule`` (at ``design_speed_kmh``) or ``none``
    (:func:`railslosh.track.cant.apply_cant_option`, docs/tracks.md).  ``speed_limits``:
    ``from_file`` (default), ``none``, a limit in km/h or steps ``[[from_m, limit_kmh], ...]``
    (:func:`railslosh.track.speed.apply_speed_limits_option`, docs/speed.md).  ``network``: one
    track of an OSM network (a study's expanded ``{network: FILE}`` entry, its ``network``
    item: line, number and chain of ways; :mod:`railslosh.track.network`)."""
    from railslosh.track.cant import apply_cant_option
    from railslosh.track.speed import apply_speed_limits_option

    if isinstance(path, Track):
        path = apply_speed_limits_option(path, speed_limits, f"{path.name}: speed_limits")
        return apply_cant_option(path, cant, design_speed_kmh, where=path.name)
    if network is not None:
        from railslosh.track.polyline import load_network_track

        _load_checks(path, ds)
        track = load_network_track(path, network, ds=float(ds), smoothing_length=smoothing_length)
    else:
        track = _load(path, ds, smoothing_length, line_name)
    track = check_cant_side(track, str(path), allow_reverse_cant)
    track = apply_speed_limits_option(track, speed_limits, f"{path}: speed_limits")
    track = apply_cant_option(track, cant, design_speed_kmh, where=str(path))
    check_track(track, str(path))  # warnings: a tight radius, cant on a straight
    return track


def _step(path, ds) -> float:
    """``ds`` as a positive number of metres, else TrackError naming ``path``."""
    try:
        step = float(ds)
    except (TypeError, ValueError):
        step = math.nan
    if not (math.isfinite(step) and step > 0):
        raise TrackError(f"{path}: ds must be a positive number of metres, got {ds!r}")
    return step


def _load_checks(path, ds) -> None:
    path = Path(path)
    _step(path, ds)
    if not path.is_file():
        raise TrackError(f"{path}: no such network file")


def _load(path, ds, smoothing_length, line_name) -> Track:
    path = Path(path)
    ds = _step(path, ds)
    if not path.exists():
        raise TrackError(f"{path}: no such track file")
    if not path.is_file():
        raise TrackError(f"{path}: not a file")
    data = read_json(path) if formats.needs_json(path.suffix.lower()) else None
    fmt = formats.format_of(path, data)
    return fmt.read(path, ds=ds, smoothing_length=smoothing_length, line_name=line_name, data=data)


# ---------------------------------------------------------------------- the formats' readers
# (registered in railslosh.track.formats: read(path, *, ds, smoothing_length, line_name, data))
def read_csv(path: Path, *, ds: float, smoothing_length=None, **_) -> Track:
    return _read_csv(path, ds, smoothing_length)


def read_yaml(path: Path, *, ds: float, **_) -> Track:
    return _read_yaml(path, ds)


def read_ttobench(path: Path, *, ds: float, data=None, **_) -> Track:
    return _read_ttobench(path, ds, read_json(path) if data is None else data)


def read_geojson(path: Path, *, ds: float, smoothing_length=None, line_name=None, data=None, **_):
    return load_geojson(
        path, ds=ds, smoothing_length=smoothing_length, line_name=line_name, top=data
    )


# ---------------------------------------------------------------------- numbers


# ---------------------------------------------------------------------- TTOBench
#: length units a TTOBench file may declare (metres; other units are refused)
LENGTH_UNITS = {"m": 1.0, "km": 1000.0}


def _length_unit(unit, where: str) -> float:
    """The factor to metres of a declared length unit (none declared: metres)."""
    if unit is None:
        return 1.0
    word = str(unit).strip().lower()
    if word not in LENGTH_UNITS:
        raise TrackError(
            f"{where}: unit {unit!r} is not a length unit railslosh reads; allowed: "
            f"{', '.join(LENGTH_UNITS)}"
        )
    return LENGTH_UNITS[word]


def _read_ttobench(path: Path, ds: float, data: dict) -> Track:
    where = f"{path}: curvatures"
    curv = data.get("curvatures")
    values = curv.get("values") if isinstance(curv, dict) else None
    if not isinstance(values, list) or not values:
        raise TrackError(f"{where}: expected an object with a non-empty 'values' list")
    units = curv.get("units") if isinstance(curv.get("units"), dict) else {}
    f_pos = _length_unit(units.get("position"), f"{where}.units.position")
    f_r0 = _length_unit(units.get("radius at start"), f"{where}.units['radius at start']")
    f_r1 = _length_unit(units.get("radius at end"), f"{where}.units['radius at end']")
    pos, k_start, k_end = [], [], []
    for i, row in enumerate(values, start=1):
        at = f"{where}: entry {i}"
        if not isinstance(row, list) or len(row) != 3:
            raise TrackError(
                f"{at}: expected [position (m), radius at start (m), radius at end (m)], "
                f"got {row!r}"
            )
        pos.append(_number(row[0], at, "position") * f_pos)
        # TTOBench: positive radius = RIGHT-hand turn, so kappa = -1/r
        k_start.append(
            -_curvature_of_radius(
                _number(row[1], at, "radius at start", allow_inf=True) * f_r0,
                at,
                "radius at start",
            )
        )
        k_end.append(
            -_curvature_of_radius(
                _number(row[2], at, "radius at end", allow_inf=True) * f_r1,
                at,
                "radius at end",
            )
        )
    if pos[0] != 0:
        raise TrackError(f"{where}: entry 1 starts at {pos[0]:g} m; the first position must be 0")
    for i in range(1, len(pos)):
        if pos[i] <= pos[i - 1]:
            raise TrackError(
                f"{where}: entry {i + 1}: position {pos[i]:g} m is not after {pos[i - 1]:g} m; "
                "positions must be strictly increasing"
            )
    stops = data.get("stops")
    stop_values = stops.get("values") if isinstance(stops, dict) else stops
    if not isinstance(stop_values, list) or not stop_values:
        raise TrackError(f"{path}: 'stops' missing; its last value is the track length")
    f_stop = _length_unit(
        stops.get("unit") if isinstance(stops, dict) else None, f"{path}: stops.unit"
    )
    length = _number(stop_values[-1], f"{path}: stops", "last stop") * f_stop
    if length <= pos[-1]:
        raise TrackError(
            f"{path}: track length (last stop) {length:g} m is not after "
            f"the last curvature position {pos[-1]:g} m"
        )
    ends = pos[1:] + [length]
    check_grid(np.subtract(ends, pos), pos, ds, str(path), what="curvature entry")
    s = np.column_stack((pos, ends)).ravel()
    k = np.column_stack((k_start, k_end)).ravel()
    meta = data.get("metadata") if isinstance(data.get("metadata"), dict) else {}
    ident = str(meta.get("id") or path.stem)
    parts = [f"TTOBench track {ident}"]
    for key in ("description", "created by", "license"):
        if meta.get(key):
            parts.append(f"{key}: {meta[key]}")
    track = track_from_arrays(
        s, k, None, name=ident, ds=ds, source=str(path), description="; ".join(parts)
    )
    stop_m = [_number(x, f"{path}: stops", "stop") * f_stop for x in stop_values]
    return _ttobench_limits(path, data, track, stop_m)


def _ttobench_limits(path: Path, data: dict, track: Track, stops: list[float]) -> Track:
    """TTOBench ``speed limits``: ``{units: {position, velocity}, values: [[position,
    limit], ...]}``, a limit from each position on; and the ``stops``."""
    from railslosh.track.speed import KMH, check_limit_kmh, with_limits

    where = f"{path}: speed limits"
    block = data.get("speed limits")
    if block is None:
        return with_limits(track, [], [], stops=stops)
    values = block.get("values") if isinstance(block, dict) else None
    if not isinstance(values, list) or not values:
        raise TrackError(f"{where}: expected an object with a non-empty 'values' list")
    units = block.get("units") if isinstance(block.get("units"), dict) else {}
    f_pos = _length_unit(units.get("position"), f"{where}.units.position")
    speed_unit = str(units.get("velocity", "km/h")).strip().lower()
    to_kmh = {"km/h": 1.0, "kmh": 1.0, "m/s": 3.6}.get(speed_unit)
    if to_kmh is None:
        raise TrackError(
            f"{where}.units.velocity: {units.get('velocity')!r} is not a speed unit railslosh "
            "reads; allowed: km/h, m/s"
        )
    pos, lim = [], []
    for i, row in enumerate(values, start=1):
        at = f"{where}: entry {i}"
        if not isinstance(row, list) or len(row) != 2:
            raise TrackError(f"{at}: expected [position, speed limit], got {row!r}")
        pos.append(_number(row[0], at, "position") * f_pos)
        lim.append(check_limit_kmh(_number(row[1], at, "speed limit") * to_kmh, at, "limit") * KMH)
        if i > 1 and pos[-1] <= pos[-2]:
            raise TrackError(
                f"{at}: position {pos[-1]:g} m is not after {pos[-2]:g} m; positions must be "
                "strictly increasing"
            )
    return with_limits(track, pos, lim, stops=stops, source=f"TTOBench speed limits of {path}")


# ---------------------------------------------------------------------- CSV
def _read_csv(path: Path, ds: float, smoothing_length) -> Track:
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise TrackError(f"{path}: not a UTF-8 text file") from None
    comments, header, header_line, rows = split_table(text)
    if header is None:
        raise TrackError(f"{path}: empty CSV file (no header line)")
    wrong = separator_problem(header, header_line)
    if wrong:
        raise TrackError(f"{path}: {wrong}")
    meta = _comment_meta(comments)
    dup = [c for c in header if header.count(c) > 1]
    if dup:
        raise TrackError(f"{path}: line {header_line}: column {dup[0]!r} appears twice")
    if not rows:
        raise TrackError(f"{path}: no data rows after the header")
    for lineno, cells in rows:
        if len(cells) != len(header):
            raise TrackError(
                f"{path}: line {lineno}: {len(cells)} values for {len(header)} columns "
                f"({', '.join(header)})"
            )
    table = [
        (lineno, dict(zip(header, (c.strip() for c in cells), strict=True)))
        for lineno, cells in rows
    ]
    name = meta.get("name") or path.stem
    description = meta.get("description", "")
    if "kind" in header:
        return _csv_elements(path, header, header_line, table, name, ds, description)
    if "x" in header or "y" in header:
        _check_columns(
            path, header, header_line, _XY_COLUMNS, required=_XY_COLUMNS, what="plan-view x/y CSV"
        )
        x = np.array([_number(r["x"], f"{path}: line {n}", "x (m)") for n, r in table])
        y = np.array([_number(r["y"], f"{path}: line {n}", "y (m)") for n, r in table])
        lines = [n for n, _ in table]
        return track_from_polyline(
            x,
            y,
            name=name,
            ds=ds,
            smoothing_length=smoothing_length,
            source=str(path),
            description=description,
            where=str(path),
            point_label=lambda i: f"line {lines[i]}",
        )
    if "station" in header:
        return _csv_points(path, header, header_line, table, name, ds, description, meta)
    raise TrackError(
        f"{path}: line {header_line}: unrecognised columns ({', '.join(header)}); expected "
        "station + curvature or radius [+ cant] (points), "
        "kind + length + ... (design elements), or x + y (plan view)"
    )


def _comment_meta(comments: list[str]) -> dict[str, str]:
    """``# name:``, ``# description:``, ``# estimated:`` lines; without a description line,
    the comment lines before the header (joined) are the description."""
    meta: dict[str, str] = {}
    for c in comments:
        key, sep, value = c.partition(":")
        key = key.strip().lower()
        if sep and key in ("name", "description", "estimated"):
            meta.setdefault(key, value.strip())
    if "description" not in meta:
        plain = [c for c in comments if c]
        if plain:
            meta["description"] = " ".join(plain)
    return meta


def _check_columns(path, header, header_line, allowed, *, required, what):
    unknown = [c for c in header if c not in allowed]
    if unknown:
        raise TrackError(
            f"{path}: line {header_line}: unknown column {unknown[0]!r} in a {what}; "
            f"allowed: {', '.join(allowed)}"
        )
    missing = [c for c in required if c not in header]
    if missing:
        raise TrackError(f"{path}: line {header_line}: column {missing[0]!r} missing in a {what}")


def _csv_points(path, header, header_line, table, name, ds, description, meta) -> Track:
    _check_columns(
        path, header, header_line, _POINT_COLUMNS, required=("station",), what="points CSV"
    )
    if ("curvature" in header) == ("radius" in header):
        raise TrackError(
            f"{path}: line {header_line}: a points CSV needs exactly one of the columns "
            "'curvature' (1/m) "
            "or 'radius' (m, signed, blank or inf for straight)"
        )
    s, k, u, lim = [], [], [], []
    for n, r in table:
        where = f"{path}: line {n}"
        lim.append(element_limit(r, where))
        s.append(_number(r["station"], where, "station"))
        if len(s) > 1 and s[-1] <= s[-2]:
            raise TrackError(
                f"{where}: station {s[-1]:g} m is not after {s[-2]:g} m; "
                "stations must be strictly increasing"
            )
        if "curvature" in r:
            k.append(_number(r["curvature"], where, "curvature"))
        else:
            cell = r["radius"]
            k.append(
                0.0
                if cell == ""
                else _curvature_of_radius(_number(cell, where, "radius", allow_inf=True), where)
            )
        u.append(_check_cant(_number(r["cant"], where, "cant"), where) if "cant" in r else 0.0)
    if len(s) < 2:
        raise TrackError(f"{path}: a points CSV needs at least 2 rows, got {len(s)}")
    estimated = meta.get("estimated", "").strip().lower() in ("true", "yes", "1")
    track = track_from_arrays(
        s, k, u, name=name, ds=ds, source=str(path), description=description, estimated=estimated
    )
    if all(v is None for v in lim):
        return track
    from railslosh.track.speed import KMH, with_limits

    current, values = math.nan, []
    for v in lim:  # a blank cell: the row before's limit goes on
        current = current if v is None else v
        values.append(current * KMH)
    return with_limits(
        track,
        np.subtract(s, s[0]),
        values,
        source=f"speed_limit_kmh column of {path} (a limit from its row's station on)",
    )


def _csv_elements(path, header, header_line, table, name, ds, description) -> Track:
    _check_columns(
        path,
        header,
        header_line,
        _ELEMENT_KEYS,
        required=("kind", "length"),
        what="design-element CSV",
    )
    knots = [
        element_knots({k: v for k, v in r.items() if v != ""}, f"{path}: line {n}")
        for n, r in table
    ]
    limits = [element_limit(r, f"{path}: line {n}") for n, r in table]
    return track_from_elements(
        knots, name=name, ds=ds, source=str(path), description=description, limits_kmh=limits
    )


# ---------------------------------------------------------------------- writer
def write_track_csv(track: Track, path, *, converted_from: str | None = None) -> Path:
    """Write ``track`` as canonical CSV (format 1: station, curvature, cant on its grid),
    atomically.

    Values are written with full precision (``repr``) so reading the file back with the
    same ds reproduces the track exactly."""
    path = Path(path)
    origin = converted_from or track.source or "(unknown)"
    desc = track.description or f"{track.name}, converted from {origin}"
    lines = [
        "# railslosh track, format 1: station (m), curvature (1/m, + = left-hand), "
        "cant (m, signed like curvature)",
        f"# name: {track.name}",
        f"# description: {' '.join(desc.split())}",
        f"# converted from: {origin}",
        f"# estimated: {'true' if track.estimated else 'false'}",
        f"# ds: {track.ds!r} m, {track.n_stations} stations, length {track.length!r} m",
        "station,curvature,cant",
    ]
    body = "\n".join(
        f"{s!r},{k!r},{u!r}"
        for s, k, u in zip(
            track.station.tolist(), track.curvature.tolist(), track.cant.tolist(), strict=True
        )
    )
    # a missing folder: OutputError naming it (the caller chose the file, not its folder)
    atomic_write_text(path, "\n".join(lines) + "\n" + body + "\n", make_parents=False)
    return path
