"""An OpenStreetMap railway network as a source of tracks (numpy-free: read when the DAG is
built).

:func:`read_network` reads a GeoJSON export of OSM ways once and returns the
:class:`Network`: its ways grouped into lines, each line's kept ways chained into through
paths (one :class:`NetworkTrack` per running track), and every way of the file accounted
for (in exactly one track, or skipped with a reason). The rules (docs/tracks.md, "Networks"):

1. **Exclusions**, in this order, the first that applies being the way's reason: not a
   LineString; ``railway`` other than ``rail``; ``service`` (yard, siding, crossover,
   spur) unless the selection lists it; a way without ``service`` whose ``usage`` is not
   selected (default main and branch; an untagged ``usage`` is the value ``none``);
   neither ``name`` nor ``ref`` (unnamed); a line not in ``select.lines``.
2. **Grouping** by ``name``, else ``ref``.
3. **Chaining**: the ways of a line meet at shared end nodes (positions equal to 1e-7 deg,
   OSM's resolution). At each node the way ends are paired into through routes, the pair
   with the smallest change of heading first (headings over the first
   :data:`HEADING_BASE` m of each way), never two ends that turn by more than
   :data:`MAX_TURN_DEG` (a reversal), never a way with itself; an end left unpaired ends its
   path. The paths are then walked from their free ends in the ways' order (their OSM
   ids, :func:`way_order`, which is the file order of an overpass export: the result does
   not depend on the order of the file); a path keeps the direction of its first way in
   that order; the paths of a line are numbered by it, the lines ordered by it. Pieces
   separated by a gap are separate paths by construction.
4. **Minimum length**: a path shorter than ``min_length_m`` (default 2000 m) is dropped,
   its ways skipped as "shorter than min_length_m".
5. **Names**: the line's name transliterated to ASCII (ä -> ae, ö -> oe, ü -> ue, ß -> ss,
   other accents dropped), lower case, runs of other characters as ``-``
   (``Güterzugumfahrung St. Pölten`` -> ``gueterzugumfahrung-st-poelten``), with ``-1``,
   ``-2``, ... when the line has several tracks; a name taken by another line, or one of
   the study's reserved names, gets a further ``-b``, ``-c``, ...

A network of 1779 ways (St. Pölten, 2.2 MB) is read, chained and accounted in ~0.1 s; the
result is memoised per process by the file's path, size, mtime and the selection (the DAG
asks for it several times).
"""

from __future__ import annotations

import json
import math
import re
import unicodedata
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from railslosh.errors import TrackError

#: service values left out unless selected (OSM: railway=rail + service=*)
SERVICES = ("yard", "siding", "crossover", "spur")
#: the default selection (the tracks: entry's select, docs/workflow.md)
SELECT_DEFAULTS = {
    "lines": None,
    "usage": ["main", "branch"],
    "service": [],
    "min_length_m": 2000.0,
}
#: m along a way over which its heading at an end is taken (a few OSM nodes)
HEADING_BASE = 20.0
#: largest change of heading (deg) that still continues a through route at a node
MAX_TURN_DEG = 45.0
#: the WGS84 ellipsoid (semi-major axis m, first eccentricity squared): the lengths here
#: are per chord with the meridian and prime-vertical radii of curvature at its mid-latitude
#: (within ~1e-4 of the projected track's length; a sphere would be 0.3 % short at 48 deg N)
WGS84_A, WGS84_E2 = 6378137.0, 6.69437999014e-3
#: names a track must not take (study files beside the tracks' folders)
RESERVED = ("logs", "design", "levels", "samples.nc")
_TRANSLIT = {"ä": "ae", "ö": "oe", "ü": "ue", "Ä": "Ae", "Ö": "Oe", "Ü": "Ue", "ß": "ss"}


@dataclass(frozen=True)
class NetworkTrack:
    """One through path of a line: its ways in running order, each with its direction."""

    name: str  #: safe as a wildcard and folder name
    line: str  #: the line's name (OSM name or ref)
    number: int  #: 1, 2, ... within the line (by its first way, :func:`way_order`)
    chain: tuple[tuple[int, str, bool], ...]  #: (feature index 0-based, OSM id, forward)
    length_m: float  #: sum of the ways' lengths (m, on the sphere)

    @property
    def ids(self) -> list[str]:
        return [ident for _, ident, _ in self.chain]

    def entry(self) -> dict:
        """The JSON-able form carried by a study's track entry (``network``)."""
        return {
            "line": self.line,
            "number": self.number,
            "chain": [[i, ident, fwd] for i, ident, fwd in self.chain],
            "length_m": round(self.length_m, 3),
        }


@dataclass
class Network:
    """A read network: its tracks and the reason of every way left out."""

    path: str
    n_ways: int  #: features in the file
    select: dict
    tracks: list[NetworkTrack]
    #: feature index (0-based) -> (OSM id, line or None, reason)
    skipped: dict[int, tuple[str, str | None, str]] = field(default_factory=dict)
    #: every line name met (after the tag exclusions), in file order
    lines: list[str] = field(default_factory=list)

    def by_line(self) -> dict[str, list[NetworkTrack]]:
        out: dict[str, list[NetworkTrack]] = {}
        for t in self.tracks:
            out.setdefault(t.line, []).append(t)
        return out

    def reasons(self) -> Counter:
        """reason -> number of ways skipped for it."""
        return Counter(r for _, _, r in self.skipped.values())

    @property
    def n_in_tracks(self) -> int:
        return sum(len(t.chain) for t in self.tracks)


# ---------------------------------------------------------------------- selection
def check_select(select, where: str = "select", lines=None) -> dict:
    """The selection with its defaults; a TrackError naming ``where.<key>`` for a bad key or
    value (``lines``: names of the file's lines, checked if given)."""
    if select is None:
        select = {}
    if not isinstance(select, Mapping):
        raise TrackError(f"{where}: a mapping of {', '.join(SELECT_DEFAULTS)}; got {select!r}")
    unknown = [k for k in select if k not in SELECT_DEFAULTS]
    if unknown:
        raise TrackError(
            f"{where}.{unknown[0]}: unknown key; allowed: {', '.join(SELECT_DEFAULTS)}"
        )
    out = {**SELECT_DEFAULTS, **select}
    for key in ("lines", "usage", "service"):
        v = out[key]
        if v is None and key == "lines":
            continue
        if isinstance(v, str):
            v = [v]
        if not isinstance(v, list | tuple) or not all(isinstance(x, str) for x in v):
            raise TrackError(f"{where}.{key}: a list of names (text); got {v!r}")
        out[key] = list(v)
    bad = [s for s in out["service"] if s not in SERVICES]
    if bad:
        raise TrackError(
            f"{where}.service: {bad[0]!r} is not one of {', '.join(SERVICES)} (the service "
            "values a selection can take in)"
        )
    m = out["min_length_m"]
    if isinstance(m, bool) or not isinstance(m, int | float) or not (0 <= m < math.inf):
        raise TrackError(f"{where}.min_length_m: a length in m >= 0; got {m!r}")
    out["min_length_m"] = float(m)
    if lines is not None and out["lines"] is not None:
        missing = [x for x in out["lines"] if x not in lines]
        if missing:
            shown = ", ".join(repr(x) for x in lines[:12]) + (", ..." if len(lines) > 12 else "")
            raise TrackError(
                f"{where}.lines: {missing[0]!r} is not a line of the network (after the tag "
                f"exclusions); its lines: {shown}"
            )
    return out


# ---------------------------------------------------------------------- geometry (pure Python)
def _key(p) -> tuple[int, int]:
    return (round(p[0] * 1e7), round(p[1] * 1e7))


def _chord(a, b) -> float:
    lat = math.radians(0.5 * (a[1] + b[1]))
    w = 1.0 - WGS84_E2 * math.sin(lat) ** 2
    n = WGS84_A / math.sqrt(w)  # prime vertical
    m = WGS84_A * (1.0 - WGS84_E2) / w**1.5  # meridian
    return math.hypot(math.radians(b[0] - a[0]) * math.cos(lat) * n, math.radians(b[1] - a[1]) * m)


def way_length(coords) -> float:
    """Length (m) of a lon/lat polyline."""
    return sum(_chord(a, b) for a, b in zip(coords, coords[1:], strict=False))


def _out_heading(coords) -> float:
    """Heading (rad, east = 0, counter-clockwise) leaving coords[0] along the way."""
    a, s = coords[0], 0.0
    b = coords[-1]
    for p, q in zip(coords, coords[1:], strict=False):
        s += _chord(p, q)
        if s >= HEADING_BASE:
            b = q
            break
    lat = math.radians(a[1])
    return math.atan2(math.radians(b[1] - a[1]), math.radians(b[0] - a[0]) * math.cos(lat))


def _valid(coords) -> bool:
    if not isinstance(coords, list) or len(coords) < 2:
        return False
    for p in coords:
        if not (isinstance(p, list) and len(p) >= 2):
            return False
        lon, lat = p[0], p[1]
        if any(isinstance(c, bool) or not isinstance(c, int | float) for c in (lon, lat)):
            return False
        if not (-180 <= lon <= 180 and -90 <= lat <= 90):
            return False
    return True


# ---------------------------------------------------------------------- chaining
def chain_line(ways: list[tuple[int, list]]) -> list[list[tuple[int, bool]]]:
    """The through paths of one line's ways ``[(index, coords), ...]`` (in their order of
    precedence, :func:`way_order`): lists of ``(index, forward)`` in running order, each
    in the direction of its first way in that order, sorted by it (module docstring)."""
    rank = {w: r for r, (w, _) in enumerate(ways)}
    ends: dict[tuple[int, int], list[tuple[int, int, float]]] = {}
    for w, c in ways:
        ends.setdefault(_key(c[0]), []).append((w, 0, _out_heading(c)))
        ends.setdefault(_key(c[-1]), []).append((w, 1, _out_heading(c[::-1])))
    partner: dict[tuple[int, int], tuple[int, int]] = {}
    limit = math.radians(MAX_TURN_DEG)
    for node_ends in ends.values():
        if len(node_ends) < 2:
            continue
        pairs = []
        for i, (w, e, h) in enumerate(node_ends):
            for v, f, g in node_ends[i + 1 :]:
                if v == w:
                    continue
                # through: the two ends leave the node in opposite directions
                d = abs((h - g) % (2 * math.pi) - math.pi)
                if d <= limit:
                    pairs.append((d, rank[w], e, rank[v], f, (w, e), (v, f)))
        pairs.sort()
        for *_, a, b in pairs:
            if a not in partner and b not in partner:
                partner[a], partner[b] = b, a
    used: set[int] = set()

    def walk(w: int, forward: bool) -> list[tuple[int, bool]]:
        path = []
        while w not in used:
            used.add(w)
            path.append((w, forward))
            nxt = partner.get((w, 1 if forward else 0))
            if nxt is None:
                break
            w, forward = nxt[0], nxt[1] == 0
        return path

    paths = []
    for w, _ in ways:  # from the free ends, in order
        if w in used:
            continue
        if (w, 0) not in partner:
            paths.append(walk(w, True))
        elif (w, 1) not in partner:
            paths.append(walk(w, False))
    for w, _ in ways:  # the rest lies on closed rings
        if w not in used:
            paths.append(walk(w, True))
    out = []
    for path in paths:
        first = min(path, key=lambda wf: rank[wf[0]])
        if not first[1]:  # the first way in order keeps its own direction
            path = [(w, not fwd) for w, fwd in reversed(path)]
        out.append(path)
    return sorted(out, key=lambda p: min(rank[w] for w, _ in p))


_OSM_ID = re.compile(r"^(node|way|relation)/(\d+)$")


def way_order(ident: str, index: int) -> tuple:
    """The precedence of a way: by its OSM id (``way/123``), so that the tracks, their
    directions and names do not depend on the order of the export; a feature without an
    OSM id after them, by its place in the file."""
    m = _OSM_ID.match(ident)
    return (0, m.group(1), int(m.group(2))) if m else (1, "", index)


# ---------------------------------------------------------------------- names
def slug(name: str) -> str:
    """ASCII, lower case, ``-`` between words: safe as a wildcard and a folder name."""
    text = "".join(_TRANSLIT.get(ch, ch) for ch in name)
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode()
    text = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return text or "line"


def _names(lines: list[tuple[str, int]], reserved) -> dict[str, str]:
    """line -> its base name, unique (the order of the lines decides)."""
    taken: set[str] = {r.lower() for r in reserved}
    out = {}
    for line, n in lines:
        base = slug(line)
        cand, k = base, 0
        while True:
            names = [cand] if n == 1 else [f"{cand}-{i}" for i in range(1, n + 1)]
            if not any(x in taken for x in names) and cand not in taken:
                break
            k += 1
            cand = f"{base}-{chr(ord('a') + k)}" if k < 26 else f"{base}-{k}"
        taken.update(names)
        taken.add(cand)
        out[line] = cand
    return out


# ---------------------------------------------------------------------- reading
_MEMO: dict[tuple, Network] = {}


def read_network(path, select=None, *, reserved=RESERVED) -> Network:
    """The network of a GeoJSON export of OSM ways for a selection (module docstring).

    Memoised per process by the file's path, size, mtime and the selection."""
    path = Path(path)
    sel = check_select(select)
    try:
        st = path.stat()
    except OSError:
        raise TrackError(f"{path}: no such network file") from None
    memo = (str(path.resolve()), st.st_size, st.st_mtime_ns, json.dumps(sel, sort_keys=True))
    if memo not in _MEMO:
        _MEMO[memo] = _read(path, sel, reserved)
    return _MEMO[memo]


def _features(path: Path) -> list:
    try:
        top = json.loads(path.read_text(encoding="utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise TrackError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except UnicodeDecodeError:
        raise TrackError(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise TrackError(f"{path}: cannot read the network file ({exc.strerror})") from None
    if not isinstance(top, dict) or top.get("type") != "FeatureCollection":
        raise TrackError(f"{path}: a network is a GeoJSON FeatureCollection of OSM ways")
    features = top.get("features")
    if not isinstance(features, list):
        raise TrackError(f"{path}: FeatureCollection without a 'features' list")
    return features


def _ident(feat, i: int) -> str:
    props = feat.get("properties") if isinstance(feat, dict) else None
    props = props if isinstance(props, dict) else {}
    return str(
        props.get("@id")
        or (feat.get("id") if isinstance(feat, dict) else None)
        or f"feature {i + 1}"
    )


def _exclusion(feat, sel) -> tuple[str | None, str | None, list | None]:
    """(line, reason or None, coords) of one feature."""
    if not isinstance(feat, dict):
        return None, "not a GeoJSON feature", None
    geom = feat.get("geometry") if isinstance(feat.get("geometry"), dict) else {}
    props = feat.get("properties") if isinstance(feat.get("properties"), dict) else {}
    kind = geom.get("type")
    if kind != "LineString":
        return None, f"not a LineString ({kind or 'no geometry'})", None
    coords = geom.get("coordinates")
    if not _valid(coords):
        return None, "bad coordinates (needs >= 2 WGS84 [lon, lat])", None
    railway = props.get("railway")
    if railway is not None and railway != "rail":
        return None, f"railway={railway}", None
    service = props.get("service")
    if service is not None:
        if service not in sel["service"]:
            return None, f"service={service}", None
    else:
        usage = props.get("usage") or "none"
        if usage not in sel["usage"]:
            return None, f"usage={usage} not selected", None
    line = props.get("name") or props.get("ref")
    if not line:
        return None, "unnamed (no name or ref)", None
    line = str(line)
    if sel["lines"] is not None and line not in sel["lines"]:
        return line, "line not selected", None
    return line, None, coords


def _read(path: Path, sel: dict, reserved) -> Network:
    features = _features(path)
    net = Network(path=str(path), n_ways=len(features), select=sel, tracks=[])
    groups: dict[str, list[tuple[int, list]]] = {}
    for i, feat in enumerate(features):
        line, reason, coords = _exclusion(feat, sel)
        if line is not None and line not in net.lines:
            net.lines.append(line)
        if reason is not None:
            net.skipped[i] = (_ident(feat, i), line, reason)
            continue
        groups.setdefault(line, []).append((i, coords))
    kept: list[tuple[str, list[tuple[list, float]]]] = []
    order = {i: way_order(_ident(features[i], i), i) for ways in groups.values() for i, _ in ways}
    for ways in groups.values():
        ways.sort(key=lambda wc: order[wc[0]])
    for line, ways in sorted(groups.items(), key=lambda kv: order[kv[1][0][0]]):
        coords = dict(ways)
        paths = []
        for path_ in chain_line(ways):
            length = sum(way_length(coords[w]) for w, _ in path_)
            if length < sel["min_length_m"]:
                for w, _ in path_:
                    net.skipped[w] = (
                        _ident(features[w], w),
                        line,
                        f"shorter than min_length_m ({sel['min_length_m']:g} m)",
                    )
            else:
                paths.append((path_, length))
        if paths:
            kept.append((line, paths))
    names = _names([(line, len(p)) for line, p in kept], reserved)
    for line, paths in kept:
        for k, (path_, length) in enumerate(paths, start=1):
            name = names[line] if len(paths) == 1 else f"{names[line]}-{k}"
            chain = tuple((w, _ident(features[w], w), fwd) for w, fwd in path_)
            net.tracks.append(NetworkTrack(name, line, k, chain, length))
    return net


# ---------------------------------------------------------------------- accounting
def accounting_markdown(net: Network, stats: Mapping[str, Mapping] | None = None) -> str:
    """The network's accounting as Markdown: a table of its tracks (line, track, km, ways;
    with ``stats[name]`` also curves, min radius and speed limits: keys ``curves``,
    ``min_radius_m``, ``limits_kmh`` (low, high) and ``no_limit_share``), the ways skipped
    by reason, and the totals."""
    stats = stats or {}
    lines = [
        f"Network `{Path(net.path).name}`: {net.n_ways} ways, {len(net.tracks)} tracks "
        f"of {len(net.by_line())} lines, {sum(t.length_m for t in net.tracks) / 1e3:.1f} km.",
        "",
    ]
    extra = bool(stats)
    head = "| line | track | km | ways |"
    rule = "|---|---|---:|---:|"
    if extra:
        head += " curves | min radius m | limits km/h | without limit |"
        rule += "---:|---:|---|---:|"
    lines += [head, rule]
    for t in net.tracks:
        row = f"| {t.line} | `{t.name}` | {t.length_m / 1e3:.2f} | {len(t.chain)} |"
        if extra:
            s = stats.get(t.name, {})
            lim = s.get("limits_kmh")
            lim_txt = "-" if not lim else f"{lim[0]:g}-{lim[1]:g}"
            share = s.get("no_limit_share")
            radius = s.get("min_radius_m")
            r_txt = "-" if radius is None or not math.isfinite(radius) else f"{radius:.0f}"
            row += (
                f" {s.get('curves', '-')} | {r_txt} | {lim_txt} | "
                f"{'-' if share is None else f'{100 * share:.0f} %'} |"
            )
        lines.append(row)
    lines += ["", "| ways skipped because | ways |", "|---|---:|"]
    for reason, n in sorted(net.reasons().items(), key=lambda kv: (-kv[1], kv[0])):
        lines.append(f"| {reason} | {n} |")
    lines += [
        "",
        f"Ways in the file: {net.n_ways} = {net.n_in_tracks} in tracks + "
        f"{len(net.skipped)} skipped.",
    ]
    return "\n".join(lines) + "\n"
