"""The kink criterion of the engine at variable speed (docs/engine.md, "The kink criterion"):
which stations of a linear signal get the kink correction."""

from __future__ import annotations

import numpy as np
from railslosh.engine import kernels_profile, profile, sources
from railslosh.engine.profile_constants import KINK_FLOOR, KINK_REL, KINK_TOL

DS = 0.5


class _Signals:
    """The part of a ProfileExcitation the criterion reads: one linear signal, one input."""

    def __init__(self, s):
        self.signals = np.asarray(s, dtype=float)[None, :]
        self.mode = np.zeros(1, dtype=np.int64)

    def entries(self):
        return np.zeros(1, int), np.zeros(1, int), np.zeros(1, int), np.ones((1, 1))


def _design_and_smooth():
    """A clothoid (curvature 0 -> 1/300 over stations 40..160) into an arc, and a smooth
    ripple 1e-4 sin(2 pi s / 50 m) on the arc (a slope change at every station)."""
    s = np.arange(801) * DS
    kappa = np.clip((s - 20.0) / 60.0, 0.0, 1.0) / 300.0
    kappa = kappa + np.where(s > 200.0, 1e-4 * np.sin(2 * np.pi * (s - 200.0) / 50.0), 0.0)
    return s, kappa


def test_the_default_corrects_every_slope_change_above_rounding():
    assert KINK_REL == 0.0 and KINK_FLOOR == KINK_TOL
    s, kappa = _design_and_smooth()
    k = profile.kinked_stations(_Signals(kappa), DS)
    # the clothoid's ends (s = 20, 80 m: stations 40, 160) and the ripple's stations (all but
    # those next to its inflections, where the second difference is within rounding of 0)
    assert k[40] and k[160]
    assert k[(s > 200.5) & (s < s[-1])].mean() > 0.95
    assert not k[(s > 21) & (s < 79)].any()  # a straight line: no kink (rounding only)
    assert not k[0] and not k[-1]


def test_a_relative_criterion_keeps_only_the_design_ends():
    s, kappa = _design_and_smooth()
    k = profile.kinked_stations(_Signals(kappa), DS, rel=0.25, floor=1e-3)
    # the ripple's slope changes by 2 pi ds / 50 m = 6 % of its amplitude per station: < 25 %,
    # except within 4 stations of its slope's zeros (two a period of 100 stations: ~16 %)
    assert k[40] and k[160]
    assert not k[:40].any() and not k[41:160].any() and not k[161:400].any()
    ripple = k[(s > 200.5) & (s < s[-1])]
    assert 0.05 < ripple.mean() < 0.25


def test_the_kernel_carries_the_hash_of_the_constants_it_inlines():
    assert "profile_constants.py" in kernels_profile.INLINES
    assert kernels_profile.DEPENDS == sources.digest(kernels_profile.INLINES)
