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

A mapping also takes its own track options, which override the study's ``track_options``
for that track: ``line_name``, ``ds``, ``cant`` (``from_file | design_rule | none``),
``design_speed_kmh`` (the line's speed for the design rule; km/h), ``smoothing_length``,
``allow_reverse_cant``, ``speed_limits`` (``from_file | none | <km/h> | [[from_m, limit_kmh],
...]``, docs/speed.md) (docs/workflow.md).  They are all checked here, before any job runs:
a GeoJSON file with several lines needs a ``line_name`` that names one of them, the design
rule a design speed.  A track with speed limits runs each run's speed profile; a study that
samples or fixes ``speed_kmh`` is refused for it (:func:`check_speed_rule`).

An entry ``{network: FILE.geojson, select: {lines, usage, service, min_length_m}}`` is an
OpenStreetMap network: it expands into one track per running track of each selected line
(:mod:`railslosh.track.network`, numpy-free and memoised: the DAG reads it), named after
the line (``westbahn-1``, ``kremser-bahn``), each carrying its chain of ways under
``network``; its track options and ``irregularity`` apply to every track of it.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

from railslosh.errors import TrackError
from railslosh.track import formats as track_formats

#: suffixes of the track readers (docs/tracks.md)
TRACK_SUFFIXES = track_formats.suffixes()
#: a track's name becomes a folder and a wildcard value
TRACK_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
#: names of the study's own files and folders beside the tracks' folders in
#: <results_dir>/<study>/ (a track of that name would collide with them)
RESERVED_TRACK_NAMES = ("logs", "design", "levels", "samples.nc")
#: the defaults of an irregularity section (the schema's, checked by the tests)
IRREGULARITY_DEFAULTS = {"band": [3, 150], "seed": 1, "pool": 8}
#: the track options (the study's ``track_options`` and a mapping's own), as load_track takes
TRACK_OPTIONS = (
    "ds",
    "smoothing_length",
    "line_name",
    "allow_reverse_cant",
    "cant",
    "design_speed_kmh",
    "speed_limits",
)
#: the run quantities of the speed profile (docs/speed.md)
PROFILE_QUANTITIES = ("speed_factor", "max_speed_kmh", "acceleration", "braking")


def _label(irr: Mapping) -> str:
    level = irr.get("class", irr.get("level", ""))
    level = f"{level:g}" if isinstance(level, (int, float)) else str(level)
    return f"{irr['spectrum']}{level}" if irr["spectrum"] == "fra" else f"erri-{level}"


def track_entries(cfg: Mapping) -> list[dict]:
    """One ``{name, file, irregularity, options, origin, network, entry}`` per track, in the
    order of ``tracks`` (a network entry gives several); ``irregularity`` is the entry's own
    (defaults filled in), the study's, or None for smooth track; ``options`` the study's
    ``track_options`` with the entry's own on top; ``network`` the track's line, number and
    chain of ways in a network (None for a track file); ``entry`` the index in ``tracks``.

    A network entry that cannot be expanded raises TrackError naming ``tracks[i]...``."""
    study_irr = cfg.get("irregularity")
    study_opts = dict(cfg.get("track_options") or {})
    out = []
    for i, entry in enumerate(cfg["tracks"]):
        own = {k: entry[k] for k in TRACK_OPTIONS if isinstance(entry, Mapping) and k in entry}
        if isinstance(entry, Mapping) and "network" in entry:
            out += _network_entries(entry, i, study_irr, {**study_opts, **own})
            continue
        if isinstance(entry, Mapping) and "file" not in entry:
            raise TrackError(
                f"tracks[{i}]: missing key 'file' (a track file) or 'network' (an "
                "OpenStreetMap network export, docs/workflow.md)"
            )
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
        origin = entry.get("origin") if isinstance(entry, Mapping) else None
        out.append(
            {
                "name": name,
                "file": path,
                "irregularity": irr,
                "options": {**study_opts, **own},
                "origin": None if origin is None else {"bearing_deg": 0.0, **origin},
                "network": None,
                "entry": i,
            }
        )
    return out


#: keys of a file entry that a network entry does not take, and why
_NOT_NETWORK = {
    "file": "give either file (one track) or network (an OSM export), not both",
    "name": "a network's tracks are named after their lines",
    "line_name": "a network entry chooses its lines with select.lines",
    "origin": "a network is in lon/lat already",
}


def _network_entries(entry: Mapping, i: int, study_irr, options: dict) -> list[dict]:
    """The tracks of a ``{network: FILE, select: {...}}`` entry."""
    from railslosh.track.network import check_select, read_network

    where = f"tracks[{i}]"
    for key, why in _NOT_NETWORK.items():
        if key in entry:
            raise TrackError(f"{where}.{key}: not taken by a network entry ({why})")
    path = str(entry["network"])
    if not Path(path).is_file():
        raise TrackError(f"{where}.network: file '{path}' does not exist")
    sel = check_select(entry.get("select"), f"{where}.select")
    try:
        net = read_network(path, sel, reserved=RESERVED_TRACK_NAMES)
    except TrackError as exc:
        raise TrackError(f"{where}.network: {exc}") from None
    check_select(sel, f"{where}.select", lines=net.lines)
    if not net.tracks:
        why = ", ".join(f"{n} {r}" for r, n in net.reasons().most_common(4))
        raise TrackError(
            f"{where}: the selection keeps no track of the {net.n_ways} ways of {path} ({why}); "
            "widen select (lines, usage, service, min_length_m; docs/workflow.md)"
        )
    if "irregularity" in entry:
        irr = entry["irregularity"]
        irr = None if irr is None else {**IRREGULARITY_DEFAULTS, **irr}
        suffix = f"-{_label(irr)}" if irr else ""
    else:
        irr, suffix = study_irr, ""
    return [
        {
            "name": t.name + suffix,
            "file": path,
            "irregularity": irr,
            # (in the options, which prepare_track passes to load_track: a file's tracks keep
            # their params, and Snakemake its record of them)
            "options": {**options, "network": t.entry()},
            "origin": None,
            "network": t.entry(),
            "entry": i,
        }
        for t in net.tracks
    ]


def track_options(cfg: Mapping) -> dict[str, dict]:
    """name -> the track options of that track (for load_track)."""
    return {e["name"]: e["options"] for e in track_entries(cfg)}


def track_networks(cfg: Mapping) -> dict[str, dict | None]:
    """name -> the track's line, number and chain of ways in its network (None: a file)."""
    return {e["name"]: e["network"] for e in track_entries(cfg)}


def track_lines(cfg: Mapping) -> dict[str, str]:
    """name -> the line the track belongs to: its network line, else its ``line_name``, else
    the track's own name (the network outputs' ``line`` column, docs/network.md)."""
    out = {}
    for e in track_entries(cfg):
        net = e.get("network")
        line = net.get("line") if net else e["options"].get("line_name")
        out[e["name"]] = str(line) if line else e["name"]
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
    for entry in track_entries(cfg):
        where = f"tracks[{entry['entry']}]"  # (a network entry gives several tracks)
        path, name = entry["file"], entry["name"]
        p = Path(path)
        if not p.exists():
            fail(f"{where}: file '{path}' does not exist")
        if not p.is_file():
            fail(f"{where}: '{path}' is not a file")
        if p.suffix.lower() not in TRACK_SUFFIXES:
            fail(
                f"{where}: '{path}' has an unknown track format '{p.suffix or '(none)'}'; "
                f"allowed: {track_formats.allowed()}"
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
            how = (
                "select other lines in one network entry (select.lines), or give it an "
                "irregularity of its own"
                if entry.get("network")
                else "rename one file, or give the entry a name: (tracks: - {file: ..., name: ...})"
            )
            fail(f"{where}: two tracks named '{name}' ({names[name]} and {path}); {how}")
        names[name] = path
        _check_options(cfg, entry, where, fail)


def _check_options(cfg: Mapping, entry: dict, where: str, fail) -> None:
    """A track's options: ds (positive, at most MAX_DS, dividing the segment length), cant
    and its design speed, and the line of a GeoJSON file."""
    import math

    from railslosh.errors import TrackError

    opts, path = entry["options"], entry["file"]
    ds = opts.get("ds", 0.5)
    if ds == (cfg.get("track_options") or {}).get("ds"):
        ds = None  # the study's own step: checked with track_options
    elif isinstance(ds, bool) or not isinstance(ds, (int, float)) or not (0 < ds < math.inf):
        fail(f"{where}.ds: {ds!r}; the station step must be a positive number of metres")
    from railslosh.study.config.checks import MAX_DS  # (checks imports this module)

    if ds is not None and ds > MAX_DS:
        fail(f"{where}.ds = {ds:g} m: the station step must be at most {MAX_DS:g} m")
    seg = (cfg.get("model") or {}).get("segment_length")
    if seg is not None and ds is not None:
        steps = float(seg) / float(ds)
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps) or round(steps) < 1:
            fail(
                f"{where}.ds = {ds:g} m: model.segment_length = {float(seg):g} m must be a "
                "whole multiple of it"
            )
    from railslosh.track.cant import CANT_OPTIONS, check_design_speed

    cant, speed = opts.get("cant", "from_file"), opts.get("design_speed_kmh")
    if cant not in CANT_OPTIONS:
        fail(f"{where}.cant: {cant!r} is not one of: {', '.join(CANT_OPTIONS)}")
    if cant == "design_rule" and not (speed is None and has_speed_limits(entry)):
        try:  # (without a design speed, a track with limits: each curve at its limit)
            check_design_speed(speed)
        except TrackError as exc:
            fail(f"{where} ({path}): {exc}")
    elif speed is not None:
        fail(f"{where}.design_speed_kmh: only used with cant: design_rule (cant is {cant!r})")
    from railslosh.track.speed_option import check_speed_limits_option

    try:
        check_speed_limits_option(opts.get("speed_limits"), f"{where}.speed_limits")
    except TrackError as exc:
        fail(str(exc))
    if (
        entry.get("network") is None
        and Path(path).suffix.lower() == ".geojson"
        and Path(path).is_file()
    ):
        from railslosh.track.polyline import check_line_choice

        try:
            check_line_choice(path, opts.get("line_name"))
        except TrackError as exc:
            fail(f"{where}: {exc}")


def geographic_tracks(cfg: Mapping) -> list[str]:
    """The study's tracks with a place on the Earth: a file in lon/lat (GeoJSON/OSM) or an
    entry with an ``origin`` (a local track georeferenced): the tracks that get an RFC 7946
    ``segments.geojson``."""
    return [
        e["name"] for e in track_entries(cfg) if e["origin"] is not None or _geographic(e["file"])
    ]


def track_origins(cfg: Mapping) -> dict[str, dict | None]:
    """name -> the georeference of a local track (``origin``), or None."""
    return {e["name"]: e["origin"] for e in track_entries(cfg)}


def _geographic(file) -> bool:
    return track_formats.is_geographic(file)


def scenario_pairs(cfg: Mapping) -> list[tuple[str, str]]:
    """(smooth track, irregular scenario) name pairs that run the same file with the same
    track options, in order."""
    entries = track_entries(cfg)

    def key(e):
        chain = None if e.get("network") is None else repr(e["network"]["chain"])
        return (e["file"], chain, tuple(sorted((k, repr(v)) for k, v in e["options"].items())))

    smooth: dict[tuple, str] = {}
    for e in entries:
        if not e["irregularity"]:
            smooth.setdefault(key(e), e["name"])
    return [(smooth[key(e)], e["name"]) for e in entries if e["irregularity"] and key(e) in smooth]


def has_speed_limits(entry: Mapping) -> bool:
    """Whether a track entry runs a speed profile: its ``speed_limits`` option gives limits,
    or it is ``from_file`` (the default) and the file has limits (:func:`file_has_limits`)."""
    option = entry["options"].get("speed_limits")
    if option == "none":
        return False
    if option not in (None, "from_file"):
        return True
    return file_has_limits(entry["file"])


def file_has_limits(path) -> bool:
    """Whether a track file gives speed limits, read without numpy: TTOBench ``speed limits``,
    a CSV's ``speed_limit_kmh`` column, ``speed_limit_kmh`` on a YAML design element.  A
    GeoJSON/OSM file: any ``maxspeed`` tag (its reader keeps them as the limits).  An
    unreadable file: False (its reader says what is wrong)."""
    import json

    p = Path(path)
    suffix = p.suffix.lower()
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError):
        return False
    if suffix == ".geojson":
        return '"maxspeed' in text
    if suffix == ".json":
        try:
            data = json.loads(text)
        except ValueError:
            return False
        if isinstance(data, dict) and "speed limits" in data:
            return True
        return '"maxspeed' in text  # a GeoJSON in a .json file
    if suffix in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError:
            return False
        elements = data.get("elements") if isinstance(data, dict) else None
        return isinstance(elements, list) and any(
            isinstance(e, dict) and e.get("speed_limit_kmh") not in (None, "") for e in elements
        )
    if suffix == ".csv":
        from railslosh.io.csvtable import split_table

        _, header, _, rows = split_table(text)
        if not header or "speed_limit_kmh" not in header:
            return False
        col = header.index("speed_limit_kmh")
        return any(len(c) > col and c[col].strip() for _, c in rows)
    return False


def check_speed_rule(cfg: Mapping, fail) -> None:
    """The rule of docs/speed.md: a track with speed limits runs each run's speed profile
    (line limit x speed_factor, max_speed_kmh, acceleration, braking), so a study that
    samples or fixes ``speed_kmh`` is refused for it: ``fail(message)`` naming the track and
    the key, before any job runs.  A track without limits keeps the constant speed_kmh."""
    given = [
        f"{key}.speed_kmh" for key in ("parameters", "fixed") if "speed_kmh" in (cfg.get(key) or {})
    ]
    if not given:
        return
    for i, entry in enumerate(track_entries(cfg)):
        if has_speed_limits(entry):
            option = entry["options"].get("speed_limits")
            origin = "its file's limits" if option in (None, "from_file") else "speed_limits"
            fail(
                f"tracks[{i}] ({entry['file']}) has speed limits ({origin}) and the study gives "
                f"{given[0]}: a track with limits runs a speed profile (docs/speed.md). Sample "
                f"or fix speed_factor (a fraction of the limits; also max_speed_kmh, "
                f"acceleration, braking) instead of speed_kmh, or run this track at a constant "
                f"speed with tracks[{i}].speed_limits: none (the entry as a mapping: "
                f"{{file: {entry['file']}, speed_limits: none}})"
            )
