"""Excitation channel ``lateral``: the unbalanced lateral acceleration of the curves.

    a(s) = v^2 kappa(s) - (g / e) u(s)

with track curvature kappa (1/m, + for a left-hand curve), cant u (m, the same sign as
kappa where it is the normal superelevation: + raises the right rail) and contact arm e (m),
positive toward the right rail: the centrifugal acceleration less the component of gravity
in the canted track plane (small angles, u / e).  See docs/tracks.md for the conventions.
Two track signals, curvature and cant, each with a per-run gain on the system input
``lateral_acceleration``.
"""

from __future__ import annotations

import numpy as np

from railslosh.constants import GRAVITY

NAME = "lateral"
#: the system inputs this channel drives
INPUTS = ("lateral_acceleration",)
#: the track signals it reads (attributes of a Track, one value per station)
SIGNALS = ("curvature", "cant")


def signals(track) -> dict[str, np.ndarray]:
    return {
        "curvature": np.asarray(track.curvature, dtype=float),
        "cant": np.asarray(track.cant, dtype=float),
    }


def gains(p: dict[str, np.ndarray], v: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """Per-run gains (N,) of each (input, signal) pair; v in m/s."""
    return {
        ("lateral_acceleration", "curvature"): v**2,
        ("lateral_acceleration", "cant"): -(GRAVITY / p["contact_arm"]),
    }


def profile_signals(track) -> dict[str, tuple[np.ndarray, str]]:
    """The signals at variable speed (:func:`railslosh.excitation.build_profile`): both linear
    between stations."""
    return {k: (v, "linear") for k, v in signals(track).items()}


def speed_terms(p: dict[str, np.ndarray]) -> dict[tuple[str, str], tuple]:
    """The gains as c0 + c1 v + c2 v^2 + c3 v' (v(t), v'(t) of a speed profile): a = v^2 kappa
    - (g / e) u; curvature has no v' term (the centripetal acceleration of a point running
    along the curve is v^2 kappa whatever its tangential acceleration)."""
    return {
        ("lateral_acceleration", "curvature"): (0.0, 0.0, 1.0, 0.0),
        ("lateral_acceleration", "cant"): (-(GRAVITY / p["contact_arm"]), 0.0, 0.0, 0.0),
    }
