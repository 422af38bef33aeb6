"""GeoJSON files: written atomically as strict JSON (no NaN)."""

from __future__ import annotations

import json

from railslosh.io.atomic import atomic_write_text


def write_geojson(fc: dict, path):
    """Write a FeatureCollection atomically (strict JSON: NaN and inf are refused)."""
    return atomic_write_text(path, json.dumps(fc, allow_nan=False, separators=(",", ":")) + "\n")
