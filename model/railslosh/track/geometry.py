"""Track geometry: curvature and cant along the station, on a uniform grid.

A :class:`Track` holds the horizontal curvature ``kappa(s)`` (1/m, positive for a
left-hand curve in the running direction) and the cant ``u(s)`` (m, height of
the outer rail over the inner rail, signed like ``kappa``) on the uniform station
grid ``s = 0, ds, 2 ds, ..., floor(L/ds) ds``.  The vehicle model integrates the
lateral acceleration :meth:`Track.lateral_acceleration` with a first-order hold
between grid samples.

Inputs are piecewise linear in ``s`` between knots (design elements give exact
knots); :func:`track_from_arrays` samples them onto the grid, see
:func:`sample_knots` for the rule at curvature steps.  File readers live in
:mod:`railslosh.track.readers`; the plan-view curvature estimator in
:mod:`railslosh.track.polyline`.  See ``docs/tracks.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from railslosh.errors import ParameterError, TrackError
from railslosh.memory import BYTES_PER_STATION, check_fits

#: Standard gravity (m/s^2) used in the cant term of the lateral acceleration.
G = 9.80665
#: Largest |cant| (m) accepted anywhere.
MAX_CANT = 0.2
#: |kappa| (1/m) above which a station counts as "in a curve" (R < 10 km).
CURVE_THRESHOLD = 1.0e-4
#: Default station step (m).
DEFAULT_DS = 0.5


class Curve(NamedTuple):
    """One maximal run of stations with ``|kappa| > CURVE_THRESHOLD`` and one sign."""

    start: float  #: m, first station of the run
    end: float  #: m, last station of the run
    direction: int  #: +1 left-hand, -1 right-hand
    min_radius: float  #: m, smallest |R| in the run


@dataclass(frozen=True, eq=False)
class Track:
    """Immutable track geometry on a uniform station grid (SI units).

    The arrays are stored read-only.  Derived views (``radius``, ``heading``,
    ``x``, ``y``, ``curves``, ...) are computed on first use and cached.
    """

    name: str
    station: np.ndarray  # m, exactly uniform: arange(n) * ds
    curvature: np.ndarray  # 1/m, + = left-hand curve
    cant: np.ndarray  # m, signed like curvature
    ds: float  # m
    source: str = ""
    description: str = ""
    estimated: bool = False  # True if curvature was estimated from plan-view points
    #: (n, 2) WGS84 lon/lat of the source polyline (GeoJSON/OSM input), for maps; else None
    lonlat: np.ndarray | None = None
    #: which cant the track carries: "from_file", "none" or "design_rule at V km/h"
    #: (the per-track option ``cant``, :mod:`railslosh.track.cant`)
    cant_source: str = "from_file"
    #: (n_stations,) line speed limit in m/s at each station, NaN where the source gives
    #: none (its fallback is the study's, :mod:`railslosh.track.speed`); None: the source has
    #: no limits at all (the paper's case: one constant speed per run)
    speed_limit: np.ndarray | None = None
    #: stations (m, ascending, within the track) where the source has a scheduled stop
    stops: tuple[float, ...] = ()
    #: where the limits came from and their fallbacks, for ``track info`` and the report
    speed_limit_source: str = ""

    def __post_init__(self) -> None:
        ds = float(self.ds)
        if not (math.isfinite(ds) and ds > 0):
            raise TrackError(
                f"track {self.name!r}: ds must be a positive number of metres, got {self.ds!r}"
            )
        arrays = {}
        for key in ("station", "curvature", "cant"):
            a = np.array(getattr(self, key), dtype=float)  # a private copy
            if a.ndim != 1:
                raise TrackError(f"track {self.name!r}: {key} must be 1-D, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise TrackError(f"track {self.name!r}: {key} contains NaN or infinite values")
            a.setflags(write=False)
            arrays[key] = a
        n = arrays["station"].size
        if n < 2:
            raise TrackError(f"track {self.name!r}: needs at least 2 stations, got {n}")
        for key in ("curvature", "cant"):
            if arrays[key].size != n:
                raise TrackError(
                    f"track {self.name!r}: {key} has {arrays[key].size} values for {n} stations"
                )
        grid = np.arange(n) * ds
        if np.max(np.abs(arrays["station"] - grid)) > 1e-9 * max(1.0, grid[-1]):
            raise TrackError(
                f"track {self.name!r}: station must be the uniform grid 0, ds, 2 ds, ..."
            )
        worst = float(np.max(np.abs(arrays["cant"])))
        if worst > MAX_CANT:
            raise TrackError(
                f"track {self.name!r}: |cant| reaches {worst:.4g} m; "
                f"allowed is at most {MAX_CANT} m"
            )
        if self.speed_limit is not None:
            lim = np.array(self.speed_limit, dtype=float)
            if lim.shape != (n,):
                raise TrackError(
                    f"track {self.name!r}: speed_limit has shape {lim.shape} for {n} stations"
                )
            known = lim[np.isfinite(lim)]
            if np.any(known <= 0) or np.any(np.isinf(lim)):
                raise TrackError(
                    f"track {self.name!r}: speed_limit must be positive m/s (NaN where unknown)"
                )
            lim.setflags(write=False)
            object.__setattr__(self, "speed_limit", lim)
        stops = tuple(float(x) for x in self.stops)
        if any(not (0.0 <= x <= grid[-1]) for x in stops) or list(stops) != sorted(stops):
            raise TrackError(
                f"track {self.name!r}: stops must be ascending stations within 0..{grid[-1]:g} m"
            )
        object.__setattr__(self, "stops", stops)
        object.__setattr__(self, "ds", ds)
        object.__setattr__(self, "estimated", bool(self.estimated))
        for key, a in arrays.items():
            object.__setattr__(self, key, a)

    # ------------------------------------------------------------------ input to the vehicle model
    def lateral_acceleration(self, speed, contact_arm) -> np.ndarray:
        """Unbalanced lateral acceleration a(s) = v^2 kappa(s) - g u(s)/e in m/s^2,
        +y toward the right rail.

        ``speed`` in m/s (scalar or 1-D array of N speeds); ``contact_arm`` = e, the
        distance between the rail contact points in m.  Returns shape
        ``(n_stations,)`` for a scalar speed and ``(N, n_stations)`` for an array.
        """
        v = np.asarray(speed, dtype=float)
        if v.ndim > 1:
            raise ParameterError(f"speed must be a scalar or a 1-D array, got shape {v.shape}")
        if not np.all(np.isfinite(v)) or np.any(v < 0):
            raise ParameterError(f"speed must be finite and >= 0 m/s, got {speed!r}")
        e = float(contact_arm)
        if not (math.isfinite(e) and e > 0):
            raise ParameterError(f"contact_arm must be a positive length in m, got {contact_arm!r}")
        return np.multiply.outer(v * v, self.curvature) - (G / e) * self.cant

    # ------------------------------------------------------------------ derived views
    @property
    def length(self) -> float:
        """Length in m covered by the grid (= station[-1])."""
        return float(self.station[-1])

    @property
    def n_stations(self) -> int:
        return int(self.station.size)

    @cached_property
    def radius(self) -> np.ndarray:
        """Signed radius 1/kappa in m (+ = left), ``np.inf`` where kappa == 0."""
        with np.errstate(divide="ignore"):
            r = np.where(self.curvature == 0.0, np.inf, 1.0 / self.curvature)
        r.setflags(write=False)
        return r

    @cached_property
    def heading(self) -> np.ndarray:
        """Heading in rad (0 at s = 0, counter-clockwise positive): trapezoidal integral of kappa.

        Exact for curvature linear between grid points (the first-order hold)."""
        h = np.concatenate(
            ([0.0], np.cumsum(0.5 * self.ds * (self.curvature[1:] + self.curvature[:-1])))
        )
        h.setflags(write=False)
        return h

    @cached_property
    def _xy(self) -> tuple[np.ndarray, np.ndarray]:
        # Each grid step is replaced by the circular arc with the same heading change:
        # chord length ds * sin(d/2)/(d/2) in direction heading_i + d/2 (exact for arcs and
        # straights).
        th = self.heading
        d = np.diff(th)
        chord = self.ds * np.sinc(d / (2.0 * np.pi))
        mid = th[:-1] + 0.5 * d
        x = np.concatenate(([0.0], np.cumsum(chord * np.cos(mid))))
        y = np.concatenate(([0.0], np.cumsum(chord * np.sin(mid))))
        x.setflags(write=False)
        y.setflags(write=False)
        return x, y

    @property
    def x(self) -> np.ndarray:
        """Plan view x in m: starts at the origin heading along +x (integrated from kappa)."""
        return self._xy[0]

    @property
    def y(self) -> np.ndarray:
        """Plan view y in m (+y to the left of the start direction)."""
        return self._xy[1]

    @cached_property
    def curves(self) -> tuple[Curve, ...]:
        """Maximal runs of stations with |kappa| > CURVE_THRESHOLD and constant sign."""
        k = self.curvature
        sign = np.where(k > CURVE_THRESHOLD, 1, np.where(k < -CURVE_THRESHOLD, -1, 0))
        change = np.flatnonzero(np.diff(sign)) + 1
        starts = np.concatenate(([0], change))
        ends = np.concatenate((change, [sign.size]))
        out = []
        for a, b in zip(starts, ends, strict=True):
            if sign[a] != 0:
                peak = float(np.max(np.abs(k[a:b])))
                out.append(
                    Curve(
                        float(self.station[a]), float(self.station[b - 1]), int(sign[a]), 1.0 / peak
                    )
                )
        return tuple(out)

    @property
    def n_curves(self) -> int:
        """Number of curves: maximal runs with |kappa| > CURVE_THRESHOLD (1e-4 1/m) and one sign."""
        return len(self.curves)

    @property
    def min_radius(self) -> float:
        """Smallest |R| in m (``inf`` for a straight track)."""
        peak = float(np.max(np.abs(self.curvature)))
        return math.inf if peak == 0.0 else 1.0 / peak

    @property
    def max_cant(self) -> float:
        """Largest |cant| in m."""
        return float(np.max(np.abs(self.cant)))

    def summary(self) -> dict:
        """Plain numbers for logs and reports (used by workflow/scripts/prepare_track.py)."""
        return {
            "name": self.name,
            "length": self.length,
            "n_curves": self.n_curves,
            "min_radius": self.min_radius,
            "max_cant": self.max_cant,
            "ds": self.ds,
            "estimated": self.estimated,
            "cant_source": self.cant_source,
        }

    def __repr__(self) -> str:
        return (
            f"Track(name={self.name!r}, length={self.length:g} m, ds={self.ds:g} m, "
            f"n_curves={self.n_curves}, min_radius={self.min_radius:.6g} m, "
            f"max_cant={self.max_cant:g} m, estimated={self.estimated})"
        )


# ---------------------------------------------------------------------- resampling
def station_grid(length: float, ds: float) -> np.ndarray:
    """The uniform grid 0, ds, ..., floor(length/ds) ds (a 1e-9 relative slack absorbs rounding)."""
    n = int(math.floor(length / ds + 1e-9)) + 1
    return np.arange(n) * ds


def sample_knots(s: np.ndarray, v: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Sample the piecewise-linear function through knots ``(s, v)`` at ``grid``.

    ``s`` is non-decreasing; repeated stations mark a step (the value jumps from
    the knot before to the knot after).  Between knots the value is linear in s,
    evaluated as ``v_a (1 - t) + v_b t`` so knot values are reproduced exactly.
    At a grid point that falls exactly on a step the sample is the MEAN of the
    left and right limits; at the first (last) grid point only the right (left)
    limit is used.  Grid points beyond the last knot take the last value.
    """
    s = np.asarray(s, dtype=float)
    v = np.asarray(v, dtype=float)
    g = np.clip(np.asarray(grid, dtype=float), s[0], s[-1])
    n = s.size

    def interp(a: np.ndarray) -> np.ndarray:
        sa, sb, va, vb = s[a], s[a + 1], v[a], v[a + 1]
        t = (g - sa) / (sb - sa)
        return np.where(va == vb, va, va * (1.0 - t) + vb * t)  # constants stay bit-exact

    with np.errstate(invalid="ignore", divide="ignore"):
        # right limit: segment [s[j], s[j+1]) with s[j] <= g < s[j+1]
        j = np.clip(np.searchsorted(s, g, side="right") - 1, 0, n - 2)
        right = np.where(g >= s[-1], v[-1], interp(j))
        # left limit: segment (s[i-1], s[i]] with s[i-1] < g <= s[i]
        i = np.clip(np.searchsorted(s, g, side="left"), 1, n - 1)
        left = np.where(g <= s[0], v[0], interp(i - 1))
    out = 0.5 * (left + right)
    out = np.where(g <= s[0], right, out)
    out = np.where(g >= s[-1], left, out)
    return out


def _snap(s: np.ndarray, ds: float) -> np.ndarray:
    """Move knots lying within 1e-9 m of a grid point onto it
    (so steps meant at a grid point hit it)."""
    k = np.round(s / ds)
    return np.where(np.abs(s - k * ds) <= 1e-9, k * ds, s)


def track_from_arrays(
    station,
    curvature,
    cant=None,
    *,
    name: str = "track",
    ds: float = DEFAULT_DS,
    source: str = "arrays",
    description: str = "",
    estimated: bool = False,
) -> Track:
    """Build a :class:`Track` from piecewise-linear knots, resampled onto the uniform grid.

    ``station`` (m) must be non-decreasing; a repeated station marks a step in
    curvature/cant (value before, then value after).  Stations are counted from
    the first knot (a first station of 1200 m becomes 0).  The grid ends at
    ``floor(L/ds) ds`` with ``L = station[-1] - station[0]``.
    """
    where = f"track {name!r}"
    try:
        ds = float(ds)
    except (TypeError, ValueError):
        raise TrackError(f"{where}: ds must be a positive number of metres, got {ds!r}") from None
    if not (math.isfinite(ds) and ds > 0):
        raise TrackError(f"{where}: ds must be a positive number of metres, got {ds!r}")
    s = np.asarray(station, dtype=float)
    k = np.asarray(curvature, dtype=float)
    u = np.zeros_like(s) if cant is None else np.asarray(cant, dtype=float)
    for key, a in (("station", s), ("curvature", k), ("cant", u)):
        if a.ndim != 1:
            raise TrackError(f"{where}: {key} must be 1-D, got shape {a.shape}")
        if a.size != s.size:
            raise TrackError(f"{where}: {key} has {a.size} values for {s.size} stations")
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise TrackError(f"{where}: {key} value {bad[0]} is {a[bad[0]]}; finite numbers only")
    if s.size < 2:
        raise TrackError(f"{where}: needs at least 2 knots, got {s.size}")
    back = np.flatnonzero(np.diff(s) < 0)
    if back.size:
        i = back[0]
        raise TrackError(
            f"{where}: station decreases from {s[i]:g} to {s[i + 1]:g} m at knot {i + 1}"
        )
    big = np.flatnonzero(np.abs(u) > MAX_CANT)
    if big.size:
        raise TrackError(
            f"{where}: cant {u[big[0]]:g} m at station {s[big[0]]:g} m; "
            f"allowed |cant| <= {MAX_CANT} m"
        )
    s = s - s[0]
    length = float(s[-1])
    if length < ds:
        raise TrackError(f"{where}: length {length:g} m is shorter than ds = {ds:g} m")
    stations = length / ds + 1
    check_fits(  # before the grid is allocated
        stations * BYTES_PER_STATION,
        f"{where}: ds = {ds:g} m on its {length:g} m ({stations:.3g} stations)",
        "raise ds (track_options.ds, --ds)",
        error=TrackError,
    )
    s = _snap(s, ds)
    grid = station_grid(length, ds)
    return Track(
        name=name,
        station=grid,
        curvature=sample_knots(s, k, grid),
        cant=sample_knots(s, u, grid),
        ds=ds,
        source=source,
        description=description,
        estimated=estimated,
    )


#: cant below this (m) is not judged for its side (rounding at reversal points)
CANT_SIDE_TOLERANCE = 1e-3


def reverse_cant_stations(track: Track) -> np.ndarray:
    """Stations (m) where the cant lies on the inner rail: |u| > 1 mm with the opposite
    sign of the curvature (normal superelevation raises the outer rail)."""
    bad = (track.cant * track.curvature < 0) & (np.abs(track.cant) > CANT_SIDE_TOLERANCE)
    return track.station[bad]


def check_cant_side(track: Track, where: str, allow_reverse_cant: bool = False) -> Track:
    """TrackError at the first station with reverse cant, unless it is allowed."""
    if allow_reverse_cant:
        return track
    bad = reverse_cant_stations(track)
    if bad.size:
        k = int(round(bad[0] / track.ds))
        raise TrackError(
            f"{where}: cant {track.cant[k]:+.4g} m at station {bad[0]:g} m lies on the inner rail "
            f"(curvature {track.curvature[k]:+.4g} 1/m has the opposite sign; {bad.size} stations "
            "in all). Normal cant raises the outer rail; for real reverse-cant data set "
            "allow_reverse_cant (track_options.allow_reverse_cant: true, or "
            "--allow-reverse-cant)"
        )
    return track


def starts_in_curve(track: Track) -> bool:
    """True if the first station has curvature or cant (the simulation then adds a lead-in)."""
    return bool(track.curvature[0] != 0.0 or track.cant[0] != 0.0)
