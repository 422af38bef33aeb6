"""Design elements (straight, arc, transition with radii and cant) to a Track, from YAML
or CSV rows, and the number parsing shared by the text readers."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railslosh.errors import TrackError
from railslosh.track.geometry import MAX_CANT, Track, track_from_arrays
from railslosh.track.plausibility import check_grid

ELEMENT_KINDS = ("straight", "arc", "transition")
_ELEMENT_KEYS = (
    "kind",
    "length",
    "radius",
    "radius_start",
    "radius_end",
    "cant",
    "cant_start",
    "cant_end",
    "label",
    "speed_limit_kmh",
)
_YAML_KEYS = ("name", "description", "source", "notes", "elements")

_INF_WORDS = {"inf", "+inf", "infinity", "+infinity"}


def _number(text, where: str, what: str, *, allow_inf: bool = False) -> float:
    """Parse a finite number (or +-inf if allowed) from a CSV cell or YAML/JSON value."""
    if isinstance(text, bool):
        raise TrackError(f"{where}: {what} is {text!r}, not a number")
    if isinstance(text, int | float):
        value = float(text)
    elif isinstance(text, str):
        word = text.strip().lower()
        if allow_inf and word in _INF_WORDS:
            return math.inf
        if allow_inf and word in ("-inf", "-infinity"):
            return -math.inf
        try:
            value = float(word)
        except ValueError:
            raise TrackError(f"{where}: {what} is {text.strip()!r}, not a number") from None
    else:
        raise TrackError(f"{where}: {what} is {text!r}, not a number")
    if math.isnan(value):
        raise TrackError(f"{where}: {what} is NaN; a number is required")
    if math.isinf(value) and not allow_inf:
        raise TrackError(f"{where}: {what} is infinite; a finite number is required")
    return value


def _curvature_of_radius(radius: float, where: str, what: str = "radius") -> float:
    if radius == 0:
        raise TrackError(
            f"{where}: {what} is 0; a radius must be non-zero (a straight has radius inf)"
        )
    return 0.0 if math.isinf(radius) else 1.0 / radius


def _check_cant(cant: float, where: str, what: str = "cant") -> float:
    if abs(cant) > MAX_CANT:
        raise TrackError(f"{where}: {what} {cant:g} m is too large; allowed |cant| <= {MAX_CANT} m")
    return cant


def element_knots(el: dict, where: str) -> tuple[float, float, float, float, float]:
    """One design element -> (length, kappa_start, kappa_end, cant_start, cant_end).

    ``el`` maps keys of ``_ELEMENT_KEYS`` to values (missing = not given)."""
    if not isinstance(el, dict):
        raise TrackError(
            f"{where}: an element must be a mapping with kind, length, ...; got {el!r}"
        )
    unknown = [k for k in el if k not in _ELEMENT_KEYS]
    if unknown:
        raise TrackError(
            f"{where}: unknown key {unknown[0]!r}; allowed keys: {', '.join(_ELEMENT_KEYS)}"
        )
    kind = el.get("kind")
    if kind is None:
        raise TrackError(f"{where}: 'kind' missing; allowed kinds: {', '.join(ELEMENT_KINDS)}")
    kind = str(kind).strip().lower()
    if kind not in ELEMENT_KINDS:
        raise TrackError(
            f"{where}: unknown element kind {el['kind']!r}; allowed: {', '.join(ELEMENT_KINDS)}"
        )
    where = f"{where} ({kind})"
    if "length" not in el:
        raise TrackError(f"{where}: 'length' (m) missing")
    length = _number(el["length"], where, "length")
    if length <= 0:
        raise TrackError(f"{where}: length {length:g} m; an element length must be > 0 m")
    if kind == "straight":
        extra = [k for k in ("radius", "radius_start", "radius_end") if k in el]
        if extra:
            raise TrackError(f"{where}: a straight takes no {extra[0]!r}")
        k0 = k1 = 0.0
    elif kind == "arc":
        extra = [k for k in ("radius_start", "radius_end") if k in el]
        if extra:
            raise TrackError(
                f"{where}: an arc takes 'radius', not {extra[0]!r} (that is for transitions)"
            )
        if "radius" not in el:
            raise TrackError(f"{where}: 'radius' (m, + = left-hand) missing")
        r = _number(el["radius"], where, "radius", allow_inf=True)
        if math.isinf(r):
            raise TrackError(f"{where}: radius is infinite; use kind 'straight' for a straight")
        k0 = k1 = _curvature_of_radius(r, where)
    else:
        if "radius" in el:
            raise TrackError(
                f"{where}: a transition takes 'radius_start' and 'radius_end', not 'radius'"
            )
        missing = [k for k in ("radius_start", "radius_end") if k not in el]
        if missing:
            raise TrackError(
                f"{where}: {' and '.join(repr(m) for m in missing)} missing; a transition needs "
                "radius_start and radius_end (m, + = left-hand; inf for the straight end)"
            )
        k0 = _curvature_of_radius(
            _number(el["radius_start"], where, "radius_start", allow_inf=True),
            where,
            "radius_start",
        )
        k1 = _curvature_of_radius(
            _number(el["radius_end"], where, "radius_end", allow_inf=True), where, "radius_end"
        )
    has_ramp = [k for k in ("cant_start", "cant_end") if k in el]
    if "cant" in el and has_ramp:
        raise TrackError(
            f"{where}: give either 'cant' (constant) or 'cant_start' and 'cant_end', not both"
        )
    if has_ramp and len(has_ramp) == 1:
        raise TrackError(
            f"{where}: {has_ramp[0]!r} given alone; give both cant_start and cant_end (m)"
        )
    if has_ramp:
        u0 = _check_cant(_number(el["cant_start"], where, "cant_start"), where, "cant_start")
        u1 = _check_cant(_number(el["cant_end"], where, "cant_end"), where, "cant_end")
    elif "cant" in el:
        u0 = u1 = _check_cant(_number(el["cant"], where, "cant"), where)
    else:
        u0 = u1 = 0.0
    return length, k0, k1, u0, u1


def element_limit(el: dict, where: str) -> float | None:
    """The element's ``speed_limit_kmh`` (km/h; None: not given, the previous element's
    limit goes on)."""
    from railslosh.track.speed import check_limit_kmh

    if not isinstance(el, dict) or el.get("speed_limit_kmh") in (None, ""):
        return None
    return check_limit_kmh(_number(el["speed_limit_kmh"], where, "speed_limit_kmh"), where)


def track_from_elements(
    elements: list[tuple[float, float, float, float, float]],
    *,
    name: str,
    ds: float,
    source: str,
    description: str = "",
    limits_kmh: list[float | None] | None = None,
) -> Track:
    """Exact knots of a design-element list (steps allowed at joints), resampled;
    ``limits_kmh``: each element's speed limit (None: the previous one goes on; before the
    first one given, no limit), stepping at the element boundaries."""
    lengths = np.array([e[0] for e in elements])
    ends = np.cumsum(lengths)
    # each element starts where the previous one ends (ends - lengths can round below it)
    starts = np.concatenate(([0.0], ends[:-1]))
    check_grid(lengths, starts, ds, source)
    s = np.column_stack((starts, ends)).ravel()
    k = np.array([(e[1], e[2]) for e in elements]).ravel()
    u = np.array([(e[3], e[4]) for e in elements]).ravel()
    track = track_from_arrays(s, k, u, name=name, ds=ds, source=source, description=description)
    if not limits_kmh or all(v is None for v in limits_kmh):
        return track
    from railslosh.track.speed import KMH, with_limits

    current, values = math.nan, []
    for v in limits_kmh:
        current = current if v is None else v
        values.append(current * KMH)
    return with_limits(
        track, starts, values, source=f"speed_limit_kmh of the design elements of {source}"
    )


def _read_yaml(path: Path, ds: float) -> Track:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8-sig"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise TrackError(
            f"{path}: not valid YAML{at}: {getattr(exc, 'problem', None) or exc}"
        ) from None
    except UnicodeDecodeError:
        raise TrackError(f"{path}: not a UTF-8 text file") from None
    if not isinstance(data, dict):
        raise TrackError(f"{path}: expected a YAML mapping with keys {', '.join(_YAML_KEYS)}")
    unknown = [k for k in data if k not in _YAML_KEYS]
    if unknown:
        raise TrackError(
            f"{path}: unknown top-level key {unknown[0]!r}; allowed: {', '.join(_YAML_KEYS)}"
        )
    elements = data.get("elements")
    if not isinstance(elements, list) or not elements:
        raise TrackError(f"{path}: 'elements' must be a non-empty list of design elements")
    knots = [element_knots(el, f"{path}: element {i}") for i, el in enumerate(elements, start=1)]
    limits = [element_limit(el, f"{path}: element {i}") for i, el in enumerate(elements, start=1)]
    return track_from_elements(
        knots,
        name=str(data.get("name") or path.stem),
        ds=ds,
        source=str(path),
        description=" ".join(str(data.get("description") or "").split()),
        limits_kmh=limits,
    )
