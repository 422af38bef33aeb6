"""Hot spots by curve: the segments of a track grouped into the curves and straights they
belong to, one row per element and rail (docs/field.md, "Hot spots by curve").

An element is a maximal stretch of the track's station grid where the curvature keeps one
state: a curve where |curvature| > ``CURVE_THRESHOLD`` with one sign (its transitions
included: they belong to the curve they lead into), a straight elsewhere.  A segment belongs
to the element that holds its centre station.  Per element and rail:

* ``p_hot_spot``: the probability that the rail's most damaged segment lies in the element
  (the sum of its segments' ``p_hot_spot``, which sum to 1 over the rail);
* the relative damage (segment damage over static) of the element's worst segment: the
  segment with the largest 95 % quantile over runs, its km and its quantiles;
* ``radius_m``: the smallest radius of a curve (1 / max |curvature|); ``side``: ``left`` for
  a left-hand curve (curvature > 0), ``right`` for a right-hand one.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr

from railslosh.errors import StudyError
from railslosh.track.curves import element_of, track_elements  # noqa: F401 (re-exported)
from railslosh.track.planview import is_lonlat


def hot_spots_by_curve(field: xr.Dataset, rails=None) -> pd.DataFrame:
    """One row per element (curve or straight) and rail with a chance of holding the rail's
    hot spot (``p_hot_spot`` > 0), the most likely first.  ``field`` is a study track's
    ``field.nc`` (its hot-spot statistics, ``curvature`` on ``station``, the segments)."""
    for need in ("p_hot_spot", "relative_damage_quantile", "curvature"):
        if need not in field:
            raise StudyError(f"hot spots by curve: the field has no '{need}'")
    elements = track_elements(field["station"].values, field["curvature"].values)
    centre = field["segment_centre"].values
    which = element_of(elements, centre)
    q = [float(v) for v in field["quantile"].values]
    iq = {name: q.index(v) for name, v in (("p50", 0.5), ("p95", 0.95)) if v in q}
    geo = is_lonlat(field.attrs.get("crs", "local")) and "x" in field.coords
    rails = [str(r) for r in field["rail"].values] if rails is None else list(rails)
    rows = []
    for rail in rails:
        f = field.sel(rail=rail)
        p = f["p_hot_spot"].values
        rel = f["relative_damage_quantile"].transpose("quantile", "segment").values
        rank = rel[iq["p95"]] if "p95" in iq else f["relative_damage_mean"].values
        for e in np.unique(which):
            seg = np.flatnonzero(which == e)
            p_e = float(p[seg].sum())
            if p_e <= 0:
                continue
            worst = seg[np.lexsort((p[seg], rank[seg]))[-1]]  # by p95, ties by p_hot_spot
            el = elements.iloc[e]
            row = {
                "rail": rail,
                "kind": el["kind"],
                "side": el["side"],
                "radius_m": el["radius_m"],
                "km_start": el["start"] / 1000.0,
                "km_end": el["end"] / 1000.0,
                "km_worst": float(centre[worst]) / 1000.0,
                "p_hot_spot": p_e,
            }
            for name, i in iq.items():
                row[f"relative_damage_{name}"] = float(rel[i, worst])
            if "p_exceed" in f:
                row["p_exceed"] = float(f["p_exceed"].values[worst])
            if "dominant_parameter" in f:
                row["dominant_parameter"] = str(f["dominant_parameter"].values[worst])
            if geo:
                row["lon"] = float(field["x"].values[worst])
                row["lat"] = float(field["y"].values[worst])
            rows.append(row)
    df = pd.DataFrame(rows)
    if df.empty:
        return df
    return df.sort_values(["p_hot_spot", "km_worst"], ascending=[False, True]).reset_index(
        drop=True
    )


def curve_table(field: xr.Dataset, k: int = 10, rails=None) -> list[list[str]]:
    """The ``k`` most likely hot-spot elements as the report's table (header first): km to
    3 decimals, radius, side, rail, probabilities, relative damage, lon/lat to 5 decimals
    where the track is geographic."""
    df = hot_spots_by_curve(field, rails).head(k)
    geo = "lon" in df.columns
    head = ["km (worst segment)", "element", "radius (m)", "side", "rail", "P(hot spot)"]
    head += ["relative damage p50", "p95", "dominant parameter"]
    if geo:
        head += ["lon", "lat"]
    body = []
    for _, r in df.iterrows():
        element = (
            f"curve {r.km_start:.3f}-{r.km_end:.3f}"
            if r.kind == "curve"
            else f"straight {r.km_start:.3f}-{r.km_end:.3f}"
        )
        cells = [
            f"{r.km_worst:.3f}",
            element,
            "–" if not np.isfinite(r.radius_m) else f"{r.radius_m:.0f}",
            r.side or "–",
            r.rail,
            f"{r.p_hot_spot:.3f}",
            f"{r.get('relative_damage_p50', np.nan):.2f}",
            f"{r.get('relative_damage_p95', np.nan):.2f}",
            r.get("dominant_parameter", "") or "–",
        ]
        if geo:
            cells += [f"{r.lon:.5f}", f"{r.lat:.5f}"]
        body.append(cells)
    return [head, *body]
