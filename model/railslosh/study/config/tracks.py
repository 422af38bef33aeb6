"""The ``tracks`` of a study configuration: files, scenario names and their irregularities
(part of :func:`railslosh.study.config.validate_study`; imports nothing heavy).

An entry is a track file (its name is the file's stem) or a *scenario* mapping

    - {file: tracks/main-line.yaml, name: main-line-erri, irregularity: {spectrum: erri,
       level: low}}

whose ``irregularity`` replaces the study's own ``irregularity`` section for that track
(``irregularity: null`` makes the track smooth in a study with irregularities).  A mapping
without ``name`` is named after the file's stem (plus the spectrum and level when it has an
irregularity of its own, e.g. ``main-line-fra4``).  The name is a folder of the results and
a wildcard value: letters, digits, ``_ . -``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

#: suffixes of the track readers (docs/tracks.md)
TRACK_SUFFIXES = (".csv", ".yaml", ".yml", ".json", ".geojson")
#: the track formats in WGS84 lon/lat (the readers keep the source polyline)
GEOGRAPHIC_SUFFIXES = (".geojson",)
#: a track's name becomes a folder and a wildcard value
TRACK_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
#: names of the study's own files and folders beside the tracks' folders in
#: <results_dir>/<study>/ (a track of that name would collide with them)
RESERVED_TRACK_NAMES = ("logs", "design", "levels", "samples.nc")
#: the defaults of an irregularity section (the schema's, checked by the tests)
IRREGULARITY_DEFAULTS = {"band": [3, 150], "seed": 1, "pool": 8}


def _label(irr: Mapping) -> str:
    level = irr.get("class", irr.get("level", ""))
    level = f"{level:g}" if isinstance(level, (int, float)) else str(level)
    return f"{irr['spectrum']}{level}" if irr["spectrum"] == "fra" else f"erri-{level}"


def track_entries(cfg: Mapping) -> list[dict]:
    """One ``{name, file, irregularity}`` per entry of ``tracks``, in order; ``irregularity``
    is the entry's own (defaults filled in), the study's, or None for smooth track."""
    study_irr = cfg.get("irregularity")
    out = []
    for entry in cfg["tracks"]:
        if isinstance(entry, Mapping):
            path = str(entry["file"])
            if "irregularity" in entry:
                irr = entry["irregularity"]
                irr = None if irr is None else {**IRREGULARITY_DEFAULTS, **irr}
                default = Path(path).stem + (f"-{_label(irr)}" if irr else "")
            else:
                irr, default = study_irr, Path(path).stem
            name = str(entry.get("name", default))
        else:
            path, irr, name = str(entry), study_irr, Path(str(entry)).stem
        out.append({"name": name, "file": path, "irregularity": irr})
    return out


def track_names(cfg: Mapping) -> dict[str, str]:
    """name -> track file, in the order of ``tracks``."""
    return {e["name"]: e["file"] for e in track_entries(cfg)}


def track_irregularities(cfg: Mapping) -> dict[str, dict | None]:
    """name -> the irregularity spec of that track (None: the smooth design geometry)."""
    return {e["name"]: e["irregularity"] for e in track_entries(cfg)}


def check_tracks(cfg: Mapping, fail) -> None:
    """``fail(message)`` for a missing or unreadable track file, or a name that is not safe
    as a folder and wildcard or is used twice."""
    names: dict[str, str] = {}
    for i, entry in enumerate(track_entries(cfg)):
        where = f"tracks[{i}]"
        path, name = entry["file"], entry["name"]
        p = Path(path)
        if not p.exists():
            fail(f"{where}: file '{path}' does not exist")
        if not p.is_file():
            fail(f"{where}: '{path}' is not a file")
        if p.suffix.lower() not in TRACK_SUFFIXES:
            fail(
                f"{where}: '{path}' has an unknown track format '{p.suffix or '(none)'}'; "
                f"allowed: {', '.join(TRACK_SUFFIXES)}"
            )
        what = "the file's stem" if name == p.stem else "the entry's name"
        if name.lower() in RESERVED_TRACK_NAMES:
            fail(
                f"{where}: the track name '{name}' ({what}) is used in result paths and is that "
                "of a study file or folder in "
                f"<results_dir>/<study>/ (reserved: {', '.join(RESERVED_TRACK_NAMES)}); rename "
                "the file or give the entry a name: (tracks: - {file: ..., name: ...})"
            )
        if not TRACK_NAME.fullmatch(name):
            fail(
                f"{where}: the track name '{name}' ({what}) is used in result paths: it must "
                "start with a letter or digit and contain only letters, digits, '_', '-' and '.'; "
                "rename or copy the file"
            )
        if name in names:
            fail(
                f"{where}: two tracks named '{name}' ({names[name]} and {path}); rename one "
                "file, or give the entry a name: (tracks: - {file: ..., name: ...})"
            )
        names[name] = path


def geographic_tracks(cfg: Mapping) -> list[str]:
    """The study's tracks whose file places them on the Earth (GeoJSON/OSM, lon/lat): the
    tracks that get an RFC 7946 ``segments.geojson``."""
    return [name for name, file in track_names(cfg).items() if _geographic(file)]


def _geographic(file) -> bool:
    return Path(str(file)).suffix.lower() in GEOGRAPHIC_SUFFIXES


def scenario_pairs(cfg: Mapping) -> list[tuple[str, str]]:
    """(smooth track, irregular scenario) name pairs that run the same file, in order."""
    entries = track_entries(cfg)
    smooth: dict[str, str] = {}
    for e in entries:
        if not e["irregularity"]:
            smooth.setdefault(e["file"], e["name"])
    return [
        (smooth[e["file"]], e["name"]) for e in entries if e["irregularity"] and e["file"] in smooth
    ]
