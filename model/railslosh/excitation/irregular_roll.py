"""Excitation channel ``irregularity_roll``: the irregularity of :mod:`.irregular` with its
cross-level rolling the track plane by angle and rate, like the design cant
(:mod:`.cant_roll`): psi = c / e on ``track_roll`` and psi' = v c' / e on ``track_roll_rate``
instead of psi'' = v^2 c'' / e on ``track_roll_acceleration``.  The in-plane gravity
-g c / e and the alignment's v^2 y'' stay on the lateral acceleration.

So design cant and random cross-level are one rail-height difference u + c with one
formulation (docs/model.md), and a track with both has three system inputs, not four.
The cross-level is interpolated linearly between stations by the first-order hold (the
channel ``irregularity`` interpolates c'' instead): both are accurate to O((Omega ds)^2)
against the smooth realisation; its slope c' is the central difference on the grid, like
the cant's (relative error (Omega ds)^2 / 6, in the outputs only).
"""

from __future__ import annotations

import numpy as np

from railslosh.constants import GRAVITY
from railslosh.excitation import irregular
from railslosh.excitation.cant_roll import slope

NAME = "irregularity_roll"
#: the system inputs this channel drives
INPUTS = ("lateral_acceleration", "track_roll", "track_roll_rate")
#: the track signals it reads (from the irregularity attached to the track)
SIGNALS = ("cross_level", "cross_level_slope", "alignment_d2")


def signals(track) -> dict[str, np.ndarray]:
    sig = irregular.signals(track)
    c = sig["cross_level"]
    return {
        "cross_level": c,
        "cross_level_slope": slope(c, track.ds),
        "alignment_d2": sig["alignment_d2"],
    }


def gains(p: dict[str, np.ndarray], v: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """Per-run gains (N,): a += -(g/e) c + v^2 y'', psi = c / e, psi' = v c' / e."""
    e = p["contact_arm"]
    s = p.get("irregularity_scale", 1.0)
    return {
        ("lateral_acceleration", "cross_level"): -(GRAVITY / e) * s,
        ("track_roll", "cross_level"): s / e,
        ("track_roll_rate", "cross_level_slope"): v / e * s,
        ("lateral_acceleration", "alignment_d2"): v**2 * s,
    }


def profile_signals(track) -> dict[str, tuple[np.ndarray, str]]:
    """At variable speed: c linear, its slope on the interval (exact for c linear between
    stations; psi' enters the outputs only), y'' linear, and the alignment's slope y' (central
    differences, linear: it enters the state) for the v' y' term."""
    from railslosh.excitation.cant_roll import interval_slope

    irr = irregular.irregularity_of(track)
    sig = irregular.signals(track)
    return {
        "cross_level": (sig["cross_level"], "linear"),
        "cross_level_slope": (interval_slope(sig["cross_level"], track.ds), "interval"),
        "alignment_d2": (sig["alignment_d2"], "linear"),
        "alignment_slope": (slope(irr.alignment, track.ds), "linear"),
    }


def speed_terms(p: dict[str, np.ndarray]) -> dict[tuple[str, str], tuple]:
    """c0 + c1 v + c2 v^2 + c3 v': a += -(g/e) c + v^2 y'' + v' y', psi = c / e,
    psi' = v c' / e (the v' c' / e of psi'' is in the shifted state, as for the cant)."""
    e = p["contact_arm"]
    s = p.get("irregularity_scale", 1.0)
    return {
        ("lateral_acceleration", "cross_level"): (-(GRAVITY / e) * s, 0.0, 0.0, 0.0),
        ("track_roll", "cross_level"): (s / e, 0.0, 0.0, 0.0),
        ("track_roll_rate", "cross_level_slope"): (0.0, s / e, 0.0, 0.0),
        ("track_roll_acceleration_feedthrough", "cross_level_slope"): (0.0, 0.0, 0.0, s / e),
        ("lateral_acceleration", "alignment_d2"): (0.0, 0.0, s, 0.0),
        ("lateral_acceleration", "alignment_slope"): (0.0, 0.0, 0.0, s),
    }
