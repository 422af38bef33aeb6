"""OpenStreetMap tags of railway ways: ``maxspeed`` and its direction (numpy-free).

:func:`parse_maxspeed` turns one tag value into km/h (the unit users and OSM write; the
Track stores m/s) or None with the reason, :func:`way_maxspeed` picks the value for a
direction of travel along a way. The rules (docs/tracks.md, "OSM speed limits"):

* a plain number is km/h (the OSM default unit); ``"60 mph"`` (1 mph = 1.609344 km/h,
  exact by the international yard of 1959), ``"10 knots"`` (1 kn = 1.852 km/h, exact),
  ``"60 km/h"``, ``"60 kmh"`` and ``"60 kph"`` are read;
* a list ``"80;100"`` or a range ``"80-100"`` gives the LOWER value: a tank-car train is
  a slow train, and the lower of two posted limits is the one that certainly applies;
* ``signals``, ``none``, ``walk``, ``variable``, an implicit zone such as ``RO:urban`` or
  ``AT:rural`` (a road convention, no number for a railway) and anything unreadable give
  None: no limit known there (NaN in ``Track.speed_limit``);
* ``maxspeed:forward`` holds along the way's own node order, ``maxspeed:backward`` against
  it; where the directional tag is missing or gives no number, ``maxspeed`` is used.
"""

from __future__ import annotations

import math
import re

#: km/h per unit of a maxspeed value (OSM: https://wiki.openstreetmap.org/wiki/Key:maxspeed)
UNITS_KMH = {
    "": 1.0,
    "km/h": 1.0,
    "kmh": 1.0,
    "kph": 1.0,
    "mph": 1.609344,
    "knots": 1.852,
    "kn": 1.852,
}
#: the name a unit is reported by
UNIT_NAMES = {"": "km/h", "kmh": "km/h", "kph": "km/h", "kn": "knots"}
#: words that say "no number here" (their own fallback reason)
WORDS = ("signals", "none", "walk", "variable", "implicit", "unposted")
_NUMBER = re.compile(r"^\s*(\d+(?:[.,]\d+)?)\s*([a-z/]*)\s*$")
_ZONE = re.compile(r"^[A-Za-z]{2}(?:-[A-Za-z0-9]+)?:[A-Za-z_ ]+$")


def _one(text: str) -> tuple[float | None, str]:
    m = _NUMBER.match(text.lower())
    if m:
        unit = m.group(2)
        if unit not in UNITS_KMH:
            return None, f"unknown unit {text.strip()!r}"
        value = float(m.group(1).replace(",", ".")) * UNITS_KMH[unit]
        if not (value > 0 and math.isfinite(value)):
            return None, f"not a positive speed {text.strip()!r}"
        return value, UNIT_NAMES.get(unit, unit)
    word = text.strip().lower()
    if word in WORDS:
        return None, f"'{word}'"
    if _ZONE.match(text.strip()):
        return None, "implicit zone"
    return None, f"unreadable {text.strip()!r}"


def parse_maxspeed(value) -> tuple[float | None, str]:
    """``(km/h, unit)`` of an OSM ``maxspeed`` value, or ``(None, reason)``.

    The reason of a number is its unit (``"km/h"``, ``"mph"``, ``"knots"``), with
    ``", lowest of a list"`` or ``", lowest of a range"`` where one was given; the reason
    of None is ``"missing"`` (no tag), ``"'signals'"``, ``"'none'"``, ``"'walk'"``,
    ``"implicit zone"`` (``RO:urban``), ``"unreadable '...'"`` or ``"unknown unit '...'"``."""
    if value is None:
        return None, "missing"
    if isinstance(value, bool):
        return None, f"unreadable {value!r}"
    if isinstance(value, int | float):
        v = float(value)
        return (v, "km/h") if v > 0 and math.isfinite(v) else (None, f"unreadable {value!r}")
    text = str(value).strip()
    if not text:
        return None, "missing"
    parts, how = [text], ""
    if ";" in text or "|" in text:
        parts, how = [p for p in re.split(r"[;|]", text) if p.strip()], ", lowest of a list"
    elif re.fullmatch(r"\s*\d+(?:[.,]\d+)?\s*-\s*\d+(?:[.,]\d+)?\s*[a-zA-Z/]*\s*", text):
        lo, hi = text.split("-", 1)
        unit = re.sub(r"[\d.,\s]", "", hi)
        parts, how = [f"{lo} {unit}", hi], ", lowest of a range"
    found = [_one(p) for p in parts]
    numbers = [(v, r) for v, r in found if v is not None]
    if not numbers:
        return None, found[0][1]
    v, unit = min(numbers)
    return v, unit + (how if len(parts) > 1 else "")


def way_maxspeed(props, forward: bool) -> tuple[float | None, str, str]:
    """``(km/h or None, reason, tag)`` of a way's properties for travel along (``forward``)
    or against its node order: ``maxspeed:forward``/``maxspeed:backward`` where it gives a
    number, else ``maxspeed``; ``tag`` is the key used (or the one that was tried)."""
    key = "maxspeed:forward" if forward else "maxspeed:backward"
    directional = props.get(key)
    if directional is not None:
        v, why = parse_maxspeed(directional)
        if v is not None:
            return v, why, key
    v, why2 = parse_maxspeed(props.get("maxspeed"))
    if v is not None or directional is None:
        return v, why2, "maxspeed"
    return None, why, key
