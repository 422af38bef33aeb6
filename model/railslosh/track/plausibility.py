"""Plausibility warnings of a track: values a reader accepts but that are rarely what the
file meant (docs/tracks.md, "Warnings").

Each is a :class:`TrackWarning` (a ``UserWarning``), one line naming the file, the station
and the value: ``railslosh track info`` prints them as ``warning: ...`` lines, the study's
``prepare_track`` job writes them to its log, and the run goes on (they are not errors):

- a radius below :data:`MIN_RADIUS` (50 m; the tightest curves of main lines are ~150 m,
  of sidings and tramways ~25-80 m): a radius in km or a curvature in 1/km?
- cant on a straight (|cant| > 1 mm where the curvature is 0): cant belongs to curves;
- a plan-view path that doubles back on itself (a turn of more than 90 degrees between two
  consecutive segments): points out of order, which the smoothing turns into a tight curve;
- a grid step ``ds`` coarser than the shortest design element: the grid misses its shape.
"""

from __future__ import annotations

import warnings

import numpy as np

#: smallest plausible radius (m) of a railway track
MIN_RADIUS = 50.0
#: cant (m) below which a straight counts as level (rounding of cant ramps)
CANT_TOLERANCE = 1e-3
#: curvature (1/m) below which a station counts as straight
STRAIGHT_CURVATURE = 1e-6
#: turn (degrees) between two consecutive plan-view segments that counts as doubling back
DOUBLING_BACK_DEG = 90.0


class TrackWarning(UserWarning):
    """A track value that is allowed but implausible; the message names file and station."""


def warn(message: str) -> None:
    warnings.warn(message, TrackWarning, stacklevel=3)


def check_track(track, where: str) -> list[str]:
    """Warn (and return the messages) for a tight radius and for cant on a straight."""
    out = []
    k, u, s = np.abs(track.curvature), track.cant, track.station
    tight = np.flatnonzero(k > 1.0 / MIN_RADIUS)
    if tight.size:
        i = int(tight[np.argmax(k[tight])])
        out.append(
            f"{where}: radius {1.0 / k[i]:.3g} m at station {s[i]:g} m is below {MIN_RADIUS:g} m "
            f"({tight.size} stations; the tightest curves of railways are ~50-150 m): is the "
            "unit right (m, not km; curvature in 1/m)?"
        )
    flat = np.flatnonzero((k < STRAIGHT_CURVATURE) & (np.abs(u) > CANT_TOLERANCE))
    if flat.size:
        i = int(flat[np.argmax(np.abs(u[flat]))])
        out.append(
            f"{where}: cant {u[i]:+.3g} m at station {s[i]:g} m on a straight ({flat.size} "
            "stations with cant and no curvature): cant belongs to curves and their transitions"
        )
    for message in out:
        warn(message)
    return out


def check_grid(lengths, starts, ds, where: str, what: str = "element") -> str | None:
    """Warn if ``ds`` is coarser than the shortest design element (lengths and start
    stations in m); an invalid ``ds`` is left to the grid's own check."""
    lengths = np.asarray(lengths, dtype=float)
    try:
        ds = float(ds)
    except (TypeError, ValueError):
        return None
    if lengths.size == 0:
        return None
    i = int(np.argmin(lengths))
    if not ds > lengths[i]:
        return None
    message = (
        f"{where}: ds = {ds:g} m is coarser than the shortest {what} ({lengths[i]:g} m, "
        f"{what} {i + 1} at station {float(starts[i]):g} m): the grid misses its shape; use "
        f"ds <= {lengths[i] / 2:g} m"
    )
    warn(message)
    return message


def check_path(x, y, where: str, point_label=None) -> str | None:
    """Warn if a plan-view path turns by more than 90 degrees between two consecutive
    segments (it doubles back on itself): the first such point, its station and turn."""
    dx, dy = np.diff(np.asarray(x, dtype=float)), np.diff(np.asarray(y, dtype=float))
    step = np.hypot(dx, dy)
    keep = np.flatnonzero(step > 0)
    if keep.size < 2:
        return None
    heading = np.arctan2(dy[keep], dx[keep])
    turn = np.degrees(np.abs(np.angle(np.exp(1j * np.diff(heading)))))
    back = np.flatnonzero(turn > DOUBLING_BACK_DEG)
    if not back.size:
        return None
    j = int(keep[back[0] + 1])  # the point where the path turns back
    station = float(np.sum(step[:j]))
    label = point_label(j) if point_label else f"point {j + 1}"
    message = (
        f"{where}: the path doubles back on itself at {label} (station {station:.1f} m, a "
        f"turn of {turn[back[0]]:.0f} degrees; {back.size} such points): points out of "
        "order? The smoothing turns it into a tight curve"
    )
    warn(message)
    return message
