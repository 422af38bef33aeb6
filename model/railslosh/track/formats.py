"""The track formats: one registry entry each, the one place that says which files are
tracks, how each is recognised and which function reads it.

Plain data and standard library only: the configuration check reads it when Snakemake builds
the DAG (the suffixes, the geographic formats, the error message), without numpy.

A format is a :class:`Format`: its ``name``, the file ``suffixes`` it claims, a ``describe``
text for messages, whether it is ``geographic`` (WGS84 lon/lat: the track keeps its source
polyline and gets a GeoJSON of its segments), ``can_open(path, data)`` for formats that share
a suffix (``data`` is the parsed JSON for ``.json``, else None) and ``reader``, the
``"module:function"`` that reads it, imported only when a file of the format is read:
``read(path, *, ds, smoothing_length, line_name, data) -> Track`` (the options a format does
not use are ignored).

Adding a format: write its reader (``railslosh/track/<name>.py``) and add one ``Format`` to
:data:`FORMATS` (docs/architecture.md).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path

from railslosh.errors import TrackError

#: the ``type`` of a GeoJSON object (RFC 7946)
GEOJSON_TYPES = (
    "FeatureCollection",
    "Feature",
    "LineString",
    "MultiLineString",
    "GeometryCollection",
    "Point",
    "MultiPoint",
    "Polygon",
    "MultiPolygon",
)


@dataclass(frozen=True)
class Format:
    name: str
    suffixes: tuple[str, ...]
    describe: str
    reader: str
    geographic: bool = False
    can_open: Callable | None = None  # (path, data) -> bool; None: the suffix is enough
    hint: str = ""  # what a file of a shared suffix lacks when can_open says no

    def read(self, path, **options):
        module, function = self.reader.split(":")
        return getattr(import_module(module), function)(Path(path), **options)


def _is_ttobench(path, data) -> bool:
    return isinstance(data, dict) and "curvatures" in data


def _is_geojson(path, data) -> bool:
    return Path(path).suffix.lower() == ".geojson" or (
        isinstance(data, dict) and data.get("type") in GEOJSON_TYPES
    )


FORMATS: dict[str, Format] = {
    f.name: f
    for f in (
        Format(
            "csv",
            (".csv",),
            ".csv (points, design elements or x/y)",
            "railslosh.track.readers:read_csv",
        ),
        Format(
            "yaml",
            (".yaml", ".yml"),
            ".yaml/.yml (design elements)",
            "railslosh.track.readers:read_yaml",
        ),
        Format(
            "ttobench",
            (".json",),
            ".json (TTOBench)",
            "railslosh.track.readers:read_ttobench",
            can_open=_is_ttobench,
            hint="a TTOBench track (no 'curvatures' key)",
        ),
        Format(
            "geojson",
            (".geojson", ".json"),
            ".geojson (GeoJSON/OpenStreetMap lon/lat)",
            "railslosh.track.readers:read_geojson",
            geographic=True,
            can_open=_is_geojson,
            hint="GeoJSON (no 'type' key)",
        ),
    )
}


def suffixes() -> tuple[str, ...]:
    """Every suffix a track file may have, in registry order."""
    out: list[str] = []
    for f in FORMATS.values():
        out += [s for s in f.suffixes if s not in out]
    return tuple(out)


def is_geographic(path) -> bool:
    """Whether the track file is in WGS84 lon/lat (a geographic format), without numpy and
    without parsing it whole: by suffix, and for a suffix that a geographic and a local
    format share (``.json``) by the first 4 KiB (a GeoJSON ``type``, no TTOBench
    ``curvatures``)."""
    path = Path(path)
    ext = path.suffix.lower()
    formats = [f for f in FORMATS.values() if ext in f.suffixes]
    if not any(f.geographic for f in formats):
        return False
    if all(f.geographic for f in formats):
        return True
    try:
        with open(path, encoding="utf-8-sig", errors="replace") as fh:
            head = fh.read(4096)
    except OSError:
        return False
    types = "|".join(GEOJSON_TYPES)
    return bool(re.search(rf'"type"\s*:\s*"({types})"', head)) and '"curvatures"' not in head


def allowed() -> str:
    """The formats for a message: '.csv (...), .yaml/.yml (...), ...'."""
    return ", ".join(f.describe for f in FORMATS.values())


def needs_json(suffix: str) -> bool:
    return suffix == ".json"


def format_of(path, data=None) -> Format:
    """The format of ``path`` (by suffix, then each candidate's ``can_open``): TrackError
    naming the file and what is allowed if none claims it."""
    path = Path(path)
    ext = path.suffix.lower()
    candidates = [f for f in FORMATS.values() if ext in f.suffixes]
    if not candidates:
        raise TrackError(
            f"{path}: unknown track format {ext or '(no extension)'!r}; allowed: {allowed()}"
        )
    for f in candidates:
        if len(candidates) == 1 and f.can_open is None:
            return f
        if f.can_open is None or f.can_open(path, data):
            return f
    names = " nor ".join(f.hint or f.describe for f in candidates)
    raise TrackError(f"{path}: {ext[1:].upper()} file is neither {names}")
