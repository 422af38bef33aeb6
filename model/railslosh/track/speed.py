"""Line speed limits on the station grid, and the speed profile v(s) a train runs on them.

Two steps (docs/speed.md):

* :func:`limits_on_grid`: a step function of the line's limits (a limit from each position
  on) to one limit per station, NaN where the source gives none.  A station takes the
  LOWEST limit in force anywhere on ``[s_k, s_k + ds)`` and, on a step, on both sides of
  it: a lower limit is then in force at the last station before its start, so the
  profile (v^2 linear between stations) never exceeds a limit between stations.
* :func:`speed_profile`: the running-time calculation of each run, vectorised over runs:
  the ceiling ``min(speed_factor x limit, max_speed)`` (a higher limit only once the
  train's whole length has passed its start), a forward pass at constant traction
  acceleration and a backward pass at constant braking deceleration (v^2 linear in s in
  each phase: ``v_k+1^2 = v_k^2 + 2 a ds``), with v = 0 at the stops when they are
  honoured.

SI units throughout (m, m/s, m/s^2); km/h only in the readers and the user-facing text.
"""

from __future__ import annotations

import math

import numpy as np

from railslosh.constants import KMH
from railslosh.errors import ParameterError, TrackError
from railslosh.track.speed_option import (  # noqa: F401  (the option, numpy-free)
    MAX_LIMIT_KMH,
    SPEED_LIMITS_ALLOWED,
    SPEED_LIMITS_WORDS,
    _real,
    check_speed_limits_option,
)

#: default train length (m) behind the front: a higher limit applies once the rear has
#: passed its start.  500 m is a long European freight train (the TSI's standard
#: maximum is 740 m; block trains of tank cars are typically 400-600 m): docs/speed.md
TRAIN_LENGTH = 500.0
#: the stations of a stop within this fraction of ds snap to the nearest station
_SNAP = 1e-9


def limits_on_grid(positions, limits, n_stations: int, ds: float) -> np.ndarray:
    """(n_stations,) limits (the unit of ``limits``) of the step function that takes the
    value ``limits[j]`` from ``positions[j]`` (m, ascending) to the next position (the last
    one to the end of the line); NaN before the first position and where a limit is NaN.

    Each station takes the lowest limit that is in force on ``[s_k, s_k + ds)`` or on
    either side of a step at ``s_k`` (see the module's docstring)."""
    p = np.asarray(positions, dtype=float)
    v = np.asarray(limits, dtype=float)
    if p.ndim != 1 or p.shape != v.shape:
        raise TrackError("speed limits: positions and limits must be 1-D of the same length")
    if p.size and np.any(np.diff(p) <= 0):
        raise TrackError("speed limits: positions must be strictly increasing")
    out = np.full(n_stations, np.inf)
    ends = np.append(p[1:], math.inf) if p.size else p
    for start, end, lim in zip(p, ends, v, strict=True):
        if not math.isfinite(lim):
            continue
        lo = max(0, math.floor(start / ds + _SNAP))
        hi = (
            n_stations - 1 if math.isinf(end) else min(n_stations - 1, math.floor(end / ds + _SNAP))
        )
        if hi >= lo:
            np.minimum(out[lo : hi + 1], lim, out=out[lo : hi + 1])
    out[np.isinf(out)] = np.nan
    return out


def limit_steps(station_limit, station) -> list[tuple[float, float]]:
    """The station limits as steps ``(from station m, limit)``, one per run of equal values
    (NaN runs included), for ``track info`` and the report."""
    lim = np.asarray(station_limit, dtype=float)
    s = np.asarray(station, dtype=float)
    same = (lim[1:] == lim[:-1]) | (np.isnan(lim[1:]) & np.isnan(lim[:-1]))
    starts = np.concatenate(([0], np.flatnonzero(~same) + 1))
    return [(float(s[i]), float(lim[i])) for i in starts]


def train_ceiling(station_limit, ds: float, train_length: float = TRAIN_LENGTH) -> np.ndarray:
    """The limit the train's front must keep at each station: the lowest station limit
    over the train, from the front back ``train_length`` m (a lower limit applies when the
    front reaches it, a higher one once the rear has passed its start).  NaN stays NaN
    where the whole train is on stations without a limit (NaN counts as no limit)."""
    lim = np.asarray(station_limit, dtype=float)
    if not (math.isfinite(train_length) and train_length >= 0):
        raise ParameterError(f"train_length must be >= 0 m, got {train_length!r}")
    back = math.floor(train_length / ds + _SNAP)
    if back == 0:
        return lim.copy()
    out = np.full(lim.size, np.inf)
    known = np.where(np.isnan(lim), np.inf, lim)
    for start, value in _runs(known):
        stop = start[1] + back
        np.minimum(out[start[0] : stop + 1], value, out=out[start[0] : stop + 1])
    out[np.isinf(out)] = np.nan
    return out


def _runs(values: np.ndarray):
    """((first, last) station, value) of each run of equal values."""
    change = np.flatnonzero(values[1:] != values[:-1]) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change - 1, [values.size - 1]))
    for a, b in zip(starts, ends, strict=True):
        yield (int(a), int(b)), float(values[a])


def _per_run(value, name: str, *, low: float, low_open: bool = True) -> np.ndarray:
    v = np.atleast_1d(np.asarray(value, dtype=float))
    if v.ndim != 1:
        raise ParameterError(f"{name} must be a scalar or a 1-D array of runs, got {v.shape}")
    bad = ~np.isfinite(v) | ((v <= low) if low_open else (v < low))
    if np.any(bad):
        raise ParameterError(
            f"{name} = {v[np.flatnonzero(bad)[0]]!r} (run {int(np.flatnonzero(bad)[0])}): "
            f"must be finite and {'>' if low_open else '>='} {low:g}"
        )
    return v


def speed_profile(
    track,
    *,
    speed_factor=1.0,
    max_speed,
    acceleration,
    braking,
    stops=None,
    honour_stops: bool = True,
    start_speed=None,
    train_length: float = TRAIN_LENGTH,
    fallback_limit=None,
    block: int = 256,
) -> np.ndarray:
    """(N, n_stations) speeds in m/s at the stations: each run's running-time calculation.

    ``track``: a :class:`~railslosh.track.geometry.Track` with ``speed_limit`` (m/s per
    station, NaN where unknown), or a pair ``(station, limit)`` of (n,) arrays on a uniform
    grid.  ``speed_factor`` (1), ``max_speed`` (m/s), ``acceleration`` and ``braking``
    (m/s^2, > 0): scalars or (N,) arrays of the runs (broadcast together).  ``stops``
    (stations in m; None: the track's) are stations of v = 0 when ``honour_stops``; the run
    starts at ``start_speed`` (m/s; None: from rest when a stop is at s = 0 and stops are
    honoured, else at the ceiling).  ``fallback_limit`` (m/s, scalar or per run; None: the
    run's ``max_speed``) stands for the limit where it is unknown (NaN).

    The ceiling is ``min(speed_factor x limit, max_speed)`` with the limit of
    :func:`train_ceiling`; the forward pass ``w_k = min(c_k, w_k-1 + 2 a ds)`` and the
    backward pass ``w_k = min(w_k, w_k+1 + 2 b ds)`` on w = v^2 are evaluated in closed form
    (each station's w from the station its phase began at: ``w_j + 2 a (s_k - s_j)``, to
    rounding; a station on its ceiling keeps ``c_k^2`` exactly), in blocks of ``block`` runs
    to bound the memory."""
    if isinstance(track, tuple):
        station, limit = (np.asarray(a, dtype=float) for a in track)
        track_stops = ()
    else:
        station = track.station
        limit = track.speed_limit
        track_stops = track.stops
        if limit is None:
            raise ParameterError(
                f"track {track.name!r} has no speed limits: it runs at a constant speed_kmh"
            )
    limit = np.asarray(limit, dtype=float)
    n = station.size
    if n < 2 or limit.shape != (n,):
        raise ParameterError(f"speed limits: {limit.shape} values for {n} stations")
    ds = float(station[1] - station[0])
    f = _per_run(speed_factor, "speed_factor", low=0.0)
    vmax = _per_run(max_speed, "max_speed (m/s)", low=0.0)
    a = _per_run(acceleration, "acceleration (m/s^2)", low=0.0)
    b = _per_run(braking, "braking (m/s^2)", low=0.0)
    fb = vmax if fallback_limit is None else _per_run(fallback_limit, "fallback_limit", low=0.0)
    try:
        f, vmax, a, b, fb = np.broadcast_arrays(f, vmax, a, b, fb)
    except ValueError:
        raise ParameterError("speed_profile: the per-run arrays have different lengths") from None
    runs = f.size
    ceiling = train_ceiling(limit, ds, train_length)
    stop_k = _stop_stations(track_stops if stops is None else stops, ds, n) if honour_stops else []
    if start_speed is None:
        v0 = np.zeros(runs) if 0 in stop_k else None
    else:
        v0 = np.broadcast_to(_per_run(start_speed, "start_speed", low=0.0, low_open=False), (runs,))
    segments = _segments(ceiling, stop_k)
    out = np.empty((runs, n))
    for lo in range(0, runs, block):
        sl = slice(lo, min(runs, lo + block))
        _block(out[sl], segments, f[sl], vmax[sl], fb[sl], 2 * a[sl] * ds, 2 * b[sl] * ds,
               None if v0 is None else v0[sl])  # fmt: skip
    return out


def _stop_stations(stops, ds: float, n: int) -> list[int]:
    ks = sorted({int(round(float(x) / ds)) for x in stops})
    bad = [k for k in ks if not 0 <= k < n]
    if bad:
        raise ParameterError(
            f"stop at {bad[0] * ds:g} m lies outside the track 0..{(n - 1) * ds:g} m"
        )
    return ks


def _segments(ceiling: np.ndarray, stop_k: list[int]) -> list[tuple[int, int, float]]:
    """(first, last station, limit) of each run of one limit of the train's ceiling (NaN:
    unknown), a stop a segment of its own with limit 0."""
    lim = ceiling.copy()
    key = np.where(np.isnan(lim), -1.0, lim)  # NaN runs compare equal
    cut = np.zeros(lim.size, dtype=bool)
    cut[0] = True
    cut[1:] = key[1:] != key[:-1]
    for k in stop_k:
        lim[k] = 0.0
        cut[k] = True
        if k + 1 < lim.size:
            cut[k + 1] = True
    starts = np.flatnonzero(cut)
    ends = np.append(starts[1:] - 1, lim.size - 1)
    return [(int(p), int(q), float(lim[p])) for p, q in zip(starts, ends, strict=True)]


def _block(out, segments, f, vmax, fb, step_a, step_b, v0) -> None:
    """The profiles of one block of runs into ``out`` (runs, n), segment by segment of one
    ceiling C (a limit's run, or a stop: C = 0).  In a segment from station p to q the
    forward pass is w_k = min(C, A + step_a (k - p)), A = w_p-1 + step_a from the segment
    before (the start: v0^2, or no bound), and the backward pass u_k = min(w_k, B + step_b
    (q - k)), B = u_q+1 + step_b from the segment after (w is non-decreasing inside a
    segment, so these are the recursions' values: tested against them).  A station on its
    ceiling keeps C exactly; a phase is its closed form."""
    inf = np.full(f.size, np.inf)
    ceil2, entry = [], []
    a_in = inf if v0 is None else v0 * v0  # A of the first segment
    for p, q, lim in segments:
        c = np.minimum(f * (fb if math.isnan(lim) else lim), vmax)
        c2 = c * c
        ceil2.append(c2)
        entry.append(a_in)
        end = np.minimum(c2, a_in + step_a * (q - p))
        a_in = end + step_a
    b_in = inf
    exits = [inf] * len(segments)
    for r in range(len(segments) - 1, -1, -1):
        p, q, _ = segments[r]
        exits[r] = b_in
        w_p = np.minimum(ceil2[r], entry[r])
        b_in = np.minimum(w_p, b_in + step_b * (q - p)) + step_b
    for r, (p, q, _) in enumerate(segments):
        k = np.arange(q - p + 1, dtype=float)
        w = entry[r][:, None] + step_a[:, None] * k[None, :]
        np.minimum(w, ceil2[r][:, None], out=w)
        u = exits[r][:, None] + step_b[:, None] * k[None, ::-1]
        np.minimum(w, u, out=w)
        np.sqrt(w, out=out[:, p : q + 1])


# ---------------------------------------------------------------------- the readers' side


def check_limit_kmh(value: float, where: str, what: str = "speed_limit_kmh") -> float:
    """A limit read from a file (km/h): positive, at most :data:`MAX_LIMIT_KMH`."""
    if not (0.0 < value <= MAX_LIMIT_KMH):
        raise TrackError(
            f"{where}: {what} {value:g} km/h is not a speed limit; allowed: "
            f"(0, {MAX_LIMIT_KMH:g}] km/h"
        )
    return value


def with_limits(track, positions, limits_ms, *, stops=(), source: str = ""):
    """``track`` with the limits of the step function ``(positions m, limits m/s)`` on its
    grid (:func:`limits_on_grid`), its ``stops`` (m, clipped to the track) and their
    ``source``; no finite limit at all: ``speed_limit`` stays None (stops are kept)."""
    import dataclasses

    lim = limits_on_grid(positions, limits_ms, track.n_stations, track.ds)
    known = np.isfinite(lim)
    stops = tuple(sorted({min(max(float(x), 0.0), track.length) for x in stops}))
    if not known.any():
        return dataclasses.replace(track, stops=stops)
    share = 1.0 - known.mean()
    text = source + (f"; {share:.1%} of the line without a limit" if share > 0 else "")
    return dataclasses.replace(track, speed_limit=lim, stops=stops, speed_limit_source=text)


def describe_limits(track, *, fallback: str = "the train's max_speed_kmh") -> list[str]:
    """Lines for ``track info``: the steps (km, km/h), the share without a limit and its
    fallback, the stops."""
    if track.speed_limit is None:
        lines = ["speed limits: none in the file (constant speed_kmh per run)"]
    else:
        steps = limit_steps(track.speed_limit, track.station)
        lim = track.speed_limit[np.isfinite(track.speed_limit)] / KMH
        lines = [
            f"speed limits: {len(steps)} steps, {lim.min():.0f}-{lim.max():.0f} km/h "
            f"({track.speed_limit_source or 'source not recorded'})"
        ]
        for s, v in steps:
            value = "none (fallback)" if np.isnan(v) else f"{v / KMH:.0f} km/h"
            lines.append(f"  from km {s / 1000:.3f}: {value}")
        unknown = float(np.mean(np.isnan(track.speed_limit)))
        if unknown > 0:
            lines.append(f"  without a limit: {unknown:.1%} of the line (fallback: {fallback})")
    if track.stops:
        where = ", ".join(f"km {s / 1000:.3f}" for s in track.stops)
        lines.append(f"stops: {len(track.stops)} ({where})")
    else:
        lines.append("stops: none")
    return lines


# ---------------------------------------------------------------------- the per-track option
#: the words of the per-track option ``speed_limits`` (besides a number and a list of steps)
def apply_speed_limits_option(track, value, where: str):
    """``track`` with the per-track option ``speed_limits`` applied: ``from_file`` (or None)
    keeps the file's, ``none`` removes them (the constant-speed path; the stops are kept for
    ``track info``), a number or a list of steps (km/h) replaces them."""
    import dataclasses

    check_speed_limits_option(value, where)
    if value is None or value == "from_file":
        return track
    if value == "none":
        return dataclasses.replace(
            track, speed_limit=None, speed_limit_source="none (speed_limits: none)"
        )
    steps = [[0.0, value]] if _real(value) else value
    return with_limits(
        track,
        [float(s) for s, _ in steps],
        [float(v) * KMH for _, v in steps],
        stops=track.stops,
        source=f"the study's speed_limits ({len(steps)} steps)",
    )
