"""The damage and the extra damage of sloshing per curve and straight (``damage_element``,
``element_sloshing_effect_<reference>``; docs/network.md): the segment damages summed over
each element, by hand, against the frozen cargo's own segment damage."""

from __future__ import annotations

import numpy as np
import pytest
from railslosh.damage.batch import damage_batch, stream_measures
from railslosh.damage.layout import axle_layout
from railslosh.track.geometry import CURVE_THRESHOLD, track_from_arrays


@pytest.fixture(scope="module")
def result():
    # straight, a left curve R 300 m with its transitions, straight, a right curve R 450 m
    knots = [0.0, 60.0, 120.0, 260.0, 320.0, 420.0, 470.0, 600.0, 650.0, 760.0]
    kappa = [0.0, 0.0, 1 / 300, 1 / 300, 0.0, 0.0, -1 / 450, -1 / 450, 0.0, 0.0]
    cant = [0.0, 0.0, 0.08, 0.08, 0.0, 0.0, 0.05, 0.05, 0.0, 0.0]
    trk = track_from_arrays(knots, kappa, cant, ds=0.5, name="two-curves")
    p = {"fill_level": np.array([0.35, 0.6, 0.9])}
    kw = dict(speed_kmh=np.array([50.0, 70.0, 90.0]), exponent=3.5)
    out = damage_batch(trk, p, references=("frozen",), layout="tank-car", **kw)
    frozen, *_ = stream_measures(trk, p, cargo="frozen", layout=axle_layout("tank-car"), **kw)
    return trk, out, frozen


def test_the_elements_are_the_tracks_curves_and_straights(result):
    trk, out, _ = result
    kinds = list(out["element_kind"].values)
    assert kinds == ["straight", "curve", "straight", "curve", "straight"]
    r = out["element_radius"].values
    assert r[1] == pytest.approx(300.0) and r[3] == pytest.approx(450.0)
    # an element starts at the first station of its state (|kappa| > CURVE_THRESHOLD)
    s, k = trk.station, trk.curvature
    first_in_curve = s[np.flatnonzero(np.abs(k) > CURVE_THRESHOLD)[0]]
    assert out["element_start"].values[1] == first_in_curve
    assert out["element_end"].values[0] == first_in_curve


def test_element_damage_and_effect_by_hand(result):
    _, out, frozen = result
    centre = out["segment_centre"].values
    start = out["element_start"].values
    which = np.clip(np.searchsorted(start, centre, side="right") - 1, 0, start.size - 1)
    D = out["damage_profile"].values.astype(float)
    Df = np.asarray(frozen["damage_profile"], dtype=float)
    for e in range(start.size):
        segs = which == e
        if not segs.any():
            assert np.isnan(out["damage_element"].values[:, :, e]).all()
            continue
        mine = D[:, :, segs].sum(axis=2)
        ref = Df[:, :, segs].sum(axis=2)
        # damage_profile is stored as float32 in files, float64 here
        assert out["damage_element"].values[:, :, e] == pytest.approx(mine, rel=1e-12)
        got = out["element_sloshing_effect_frozen"].values[:, :, e]
        assert got == pytest.approx(100.0 * (mine / ref - 1.0), rel=1e-9, abs=1e-9)
    # the elements' damage adds up to the rail's total
    total = np.nansum(out["damage_element"].values, axis=2)
    assert total == pytest.approx(out["damage_total"].values, rel=1e-12)


def test_the_liquid_loads_the_outer_rail_of_each_curve_more(result):
    """Physics: in a curve run above its balance speed the liquid swings out, so sloshing
    adds damage on the outer rail (right rail in a left-hand curve, left in a right-hand)."""
    _, out, _ = result
    eff = out["element_sloshing_effect_frozen"]
    fast = 2  # 90 km/h: above the balance speed of both curves
    left_curve, right_curve = 1, 3
    assert float(eff.sel(rail="right").values[fast, left_curve]) > float(
        eff.sel(rail="left").values[fast, left_curve]
    )
    assert float(eff.sel(rail="left").values[fast, right_curve]) > float(
        eff.sel(rail="right").values[fast, right_curve]
    )
