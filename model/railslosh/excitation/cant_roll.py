"""Excitation channel ``cant_roll``: the design cant rolls the car (docs/model.md, "The cant
rolls the car").

The cant u(s) (m, + raises the right rail) rolls the track plane by psi = u / e about the
rail-level centre line, exactly as the random cross-level does: one rail-height difference,
one formulation.  Its in-plane gravity -g u / e stays on the lateral acceleration (channel
``lateral``); this channel adds the plane's roll.  At constant speed psi'' = v^2 u'' / e, and
on a linear cant ramp u'' is a Dirac impulse at each ramp end, which no sampled input can
carry.  So the roll enters by angle and rate, the system inputs ``track_roll`` psi = u / e and
``track_roll_rate`` psi' = v u' / e, in the shifted state of
:func:`railslosh.dynamics.build_system`: psi is piecewise linear between stations (the
track's cant is, docs/tracks.md), which the first-order hold integrates exactly, and psi'
only enters the outputs.  The slope u' at a station is the central difference (the mean of
the slopes on either side: at a ramp end the mean of the two one-sided limits of the
outputs), one-sided at the track's ends.
"""

from __future__ import annotations

import numpy as np

NAME = "cant_roll"
#: the system inputs this channel drives
INPUTS = ("track_roll", "track_roll_rate")
#: the track signals it reads: the cant and its slope du/ds (1)
SIGNALS = ("cant", "cant_slope")


def slope(values: np.ndarray, ds: float) -> np.ndarray:
    """d/ds of a signal that is linear between stations, at the stations: the central
    difference (the mean of the two one-sided slopes), one-sided at the ends."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return np.zeros_like(v)
    return np.gradient(v, float(ds))


def wheel_average(values, ds: float, offsets) -> np.ndarray:
    """The mean of a signal linear between stations at s + d_j over the wheel offsets d_j
    (m; the end value held beyond either end): the cant the car body rests on, whose
    bogies roll with the track under their wheelsets (docs/model.md, "The cant rolls the
    car")."""
    v = np.asarray(values, dtype=float)
    s = float(ds) * np.arange(v.size)
    return np.mean([np.interp(s + float(d), s, v) for d in offsets], axis=0)


def signals(track) -> dict[str, np.ndarray]:
    u = np.asarray(track.cant, dtype=float)
    return {"cant": u, "cant_slope": slope(u, track.ds)}


def gains(p: dict[str, np.ndarray], v: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """Per-run gains (N,): psi = u / e, psi' = v u' / e (v in m/s, e = contact_arm)."""
    e = p["contact_arm"]
    return {
        ("track_roll", "cant"): 1.0 / e,
        ("track_roll_rate", "cant_slope"): v / e,
    }


def interval_slope(values, ds: float) -> np.ndarray:
    """The slope of a signal linear between stations on each interval [s_j, s_j+1] (the exact
    derivative there), at index j; the last value repeats the last interval's."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return np.zeros_like(v)
    d = np.diff(v) / float(ds)
    return np.r_[d, d[-1]]


def profile_signals(track) -> dict[str, tuple[np.ndarray, str]]:
    """At variable speed the slope u' is taken on the interval the car is in (the exact
    derivative of the piecewise-linear cant, ``"interval"``), not interpolated between the
    stations' central differences: the time samples fall between stations."""
    u = np.asarray(track.cant, dtype=float)
    return {"cant": (u, "linear"), "cant_slope": (interval_slope(u, track.ds), "interval")}


def speed_terms(p: dict[str, np.ndarray]) -> dict[tuple[str, str], tuple]:
    """c0 + c1 v + c2 v^2 + c3 v': psi = u / e, psi' = v u' / e.  The v' term of
    psi'' = (v^2 u'' + v' u') / e needs no state input of its own: the shifted state of
    :func:`railslosh.dynamics.build_system` is exact for any psi(t) with psi' = d psi / dt;
    only its force feedthrough (the regular part v' u' / e of psi'', output only) is added
    (``FEEDTHROUGH``; at constant speed psi'' has only the ramp ends' impulses, left out)."""
    e = p["contact_arm"]
    return {
        ("track_roll", "cant"): (1.0 / e, 0.0, 0.0, 0.0),
        ("track_roll_rate", "cant_slope"): (0.0, 1.0 / e, 0.0, 0.0),
        ("track_roll_acceleration_feedthrough", "cant_slope"): (0.0, 0.0, 0.0, 1.0 / e),
    }
