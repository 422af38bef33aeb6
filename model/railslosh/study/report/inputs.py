"""What the input of a track is, in the report's words: its source and licence, how its
geometry was obtained (design elements, or curvature estimated from a plan view), its cant,
its irregularities and the speed the runs were driven at.

The attribution a source's licence asks for is stated with it: OpenStreetMap data
(ODbL 1.0: "© OpenStreetMap contributors"), TTOBench (BSD-2-Clause), and the licence line of a
``PROVENANCE.md`` beside the track file where there is one (as ``../shared/tracks`` has).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import xarray as xr

OSM_ATTRIBUTION = (
    "Map data © OpenStreetMap contributors, available under the Open Database Licence 1.0 "
    "(openstreetmap.org/copyright)"
)
TTOBENCH_ATTRIBUTION = (
    "TTOBench (D. Kouzoupis, I. Pendharkar, F. Corman, Operations Research Forum 4, 67, "
    "2023), BSD 2-Clause licence"
)


def _looks_like_osm(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 20).decode("utf-8", "replace").lower()
    except OSError:
        return False
    return "openstreetmap" in head or '"railway"' in head or '"way/' in head


def _provenance_licence(path: Path) -> str:
    """The licence line of a PROVENANCE.md beside the file ('' if there is none)."""
    prov = path.parent / "PROVENANCE.md"
    try:
        lines = prov.read_text(encoding="utf-8").splitlines()
    except OSError:
        return ""
    for line in lines:
        text = line.strip().lstrip("-* ").strip()
        if text.lower().startswith(("licence", "license")):
            return text.split(":", 1)[-1].strip().rstrip(".")
    return ""


def source_text(file: str) -> str:
    """Where the track comes from, with the attribution its licence asks for."""
    path = Path(file)
    suffix = path.suffix.lower()
    if suffix == ".geojson":
        what = "a plan view in WGS84 lon/lat (GeoJSON)"
        if _looks_like_osm(path):
            what = f"OpenStreetMap ways (GeoJSON). {OSM_ATTRIBUTION}"
    elif suffix == ".json":
        what = f"design elements of TTOBench ({TTOBENCH_ATTRIBUTION})"
    elif suffix in (".yaml", ".yml"):
        what = "design elements (YAML)"
    else:
        what = "a table of stations (CSV)"
    licence = _provenance_licence(path)
    if licence and "openstreetmap" not in what.lower() and licence.lower() not in what.lower():
        what += f"; licence: {licence}"
    return f"`{file}`: {what}."


def geometry_text(track: xr.Dataset | None) -> str:
    """How the curvature was obtained, and the cant."""
    if track is None:
        return ""
    parts = []
    if int(track.attrs.get("estimated", 0)):
        parts.append(
            "Curvature estimated from the plan view's points (not design data: short "
            "curves and transitions are smoothed, see docs/tracks.md)."
        )
    else:
        parts.append("Curvature from the design elements.")
    cant = np.abs(np.asarray(track["cant"].values, dtype=float)) if "cant" in track else None
    source = str(track.attrs.get("cant_source", "")).strip()
    if cant is None or not np.any(cant > 0):
        parts.append(
            "**No cant**: the data has none, so the curves carry their whole centrifugal "
            "acceleration unbalanced; a real line would be canted, and these results overstate "
            "the lateral loads in its curves."
            + (" (`cant: design_rule` gives each curve a designer's cant.)" if not source else "")
        )
    else:
        # cant_source: "from_file", "design_rule at 70 km/h", "design_rule at each curve's ..."
        rule = source.removeprefix("design_rule").strip()
        how = (
            f"set by the design rule{' ' + rule if rule else ''} (docs/tracks.md)"
            if source.startswith("design_rule")
            else "from the file"
        )
        parts.append(f"Cant {how}, up to {1000 * float(cant.max()):.0f} mm.")
    return " ".join(parts)


def _value_text(name: str, parameters: Mapping, fixed: Mapping, unit: str, fmt="g") -> str:
    """A run quantity as the study gives it: sampled (its range), fixed, or the default."""
    from railslosh.quantities.inputs import RUN_QUANTITIES

    spec = parameters.get(name)
    if spec:
        lo, hi = spec.get("low"), spec.get("high")
        if lo is not None and hi is not None:
            return f"{lo:{fmt}}-{hi:{fmt}}{unit} (sampled)"
        return f"sampled ({spec.get('distribution', '')}){unit}"
    value = float(fixed.get(name, RUN_QUANTITIES[name].default))
    return f"{value:{fmt}}{unit}"


def speed_text(
    parameters: Mapping, fixed: Mapping, track: xr.Dataset | None = None, model=None
) -> str:
    """The speed the runs were driven at: the speed profile on a track with limits (the
    limits x speed factor, the train's maximum, acceleration, braking, the stops), else the
    constant speed_kmh."""
    if track is not None and "speed_limit" in track:
        from railslosh.constants import KMH

        lim = np.asarray(track["speed_limit"].values, dtype=float) / KMH
        known = lim[np.isfinite(lim)]
        unknown = 1.0 - known.size / lim.size
        stops = int(track.sizes.get("stop", 0))
        honour = bool((model or {}).get("honour_stops", True))
        stop_text = (
            "no stops in the file"
            if not stops
            else f"{stops} stops {'honoured (v = 0 there)' if honour else 'not honoured'}"
        )
        fallback = (
            f"; {unknown:.0%} of the line without a limit: the train's maximum"
            if (unknown > 0)
            else ""
        )
        return (
            f"Speed profile (docs/speed.md): line limits {known.min():.0f}-{known.max():.0f} "
            f"km/h ({track.attrs.get('speed_limit_source', '')}{fallback}) x speed factor "
            f"{_value_text('speed_factor', parameters, fixed, '')}, max "
            f"{_value_text('max_speed_kmh', parameters, fixed, ' km/h')}, acceleration "
            f"{_value_text('acceleration', parameters, fixed, ' m/s²')}, braking "
            f"{_value_text('braking', parameters, fixed, ' m/s²')}, {stop_text}."
        )
    spec = parameters.get("speed_kmh")
    if spec:
        lo, hi = spec.get("low"), spec.get("high")
        rng = f"{lo:g}-{hi:g} km/h" if lo is not None and hi is not None else "sampled"
        return f"Each run at one constant speed, {rng} ({spec.get('distribution', '')})."
    if "speed_kmh" in fixed:
        return f"Every run at a constant {float(fixed['speed_kmh']):g} km/h."
    return "Every run at the default constant speed."


def input_text(
    file: str,
    track: xr.Dataset | None,
    irregularity: str | None,
    parameters: Mapping,
    fixed: Mapping,
    model: Mapping | None = None,
) -> str:
    """The report's paragraph on a track's input."""
    desc = str(track.attrs.get("description", "")).strip() if track is not None else ""
    parts = [source_text(file)]
    if desc:
        parts.append(desc if desc.endswith(".") else desc + ".")
    parts.append(geometry_text(track))
    parts.append(
        f"Track irregularities: {irregularity}."
        if irregularity
        else "Smooth design geometry (no track irregularities)."
    )
    parts.append(speed_text(parameters, fixed, track, model))
    return " ".join(p for p in parts if p)
