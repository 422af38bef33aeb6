"""The curves and straights of a track: the elements by which hot spots and the extra damage
of sloshing are reported (docs/field.md, "Hot spots by curve").

An element is a maximal stretch of the station grid where the curvature keeps one state: a
curve where |curvature| > ``CURVE_THRESHOLD`` with one sign (its transitions included: they
belong to the curve they lead into), a straight elsewhere.  A segment belongs to the element
that holds its centre station (:func:`element_of`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from railslosh.errors import StudyError
from railslosh.track.geometry import CURVE_THRESHOLD


def track_elements(station, curvature, threshold: float = CURVE_THRESHOLD) -> pd.DataFrame:
    """The curves and straights of a curvature signal on a station grid: one row each with
    ``kind`` (curve/straight), ``start``, ``end`` (m; an element ends where the next one
    starts, the last at the last station), ``side`` and ``radius_m`` (NaN on a straight)."""
    s = np.asarray(station, dtype=float)
    k = np.asarray(curvature, dtype=float)
    if s.ndim != 1 or s.shape != k.shape or s.size < 2:
        raise StudyError("hot spots by curve: station and curvature must be 1-D of one length")
    state = np.where(np.abs(k) > threshold, np.sign(k), 0.0)
    starts = np.flatnonzero(np.r_[True, state[1:] != state[:-1]])
    stops = np.r_[starts[1:], s.size]
    rows = []
    for a, b in zip(starts, stops, strict=True):
        st = state[a]
        kmax = float(np.max(np.abs(k[a:b])))
        rows.append(
            {
                "kind": "straight" if st == 0 else "curve",
                "start": float(s[a]),
                "end": float(s[b] if b < s.size else s[-1]),
                "side": "" if st == 0 else ("left" if st > 0 else "right"),
                "radius_m": np.nan if st == 0 else 1.0 / kmax,
            }
        )
    return pd.DataFrame(rows)


def element_of(elements: pd.DataFrame, centre) -> np.ndarray:
    """(n,) int: the element (row of :func:`track_elements`) holding each position ``centre``
    (m), a segment's centre station."""
    which = np.searchsorted(elements["start"].values, np.asarray(centre, dtype=float), "right")
    return np.clip(which - 1, 0, len(elements) - 1)
