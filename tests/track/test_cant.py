"""Cant where the data has none: the design rule against hand calculations, and the cant
deficiency and excess outputs on a hand-computed case (docs/tracks.md)."""

import numpy as np
import pytest
from railslosh.errors import TrackError
from railslosh.quantities import outputs
from railslosh.track import cant as tc
from railslosh.track.geometry import track_from_arrays

G = 9.80665  # m/s^2, standard gravity


def _curve(radius=300.0, ramp=80.0, arc=200.0, cant=None, ds=0.5, sign=1.0):
    s = np.array([0.0, 100.0, 100.0 + ramp, 100.0 + ramp + arc, 100.0 + 2 * ramp + arc])
    s = np.append(s, s[-1] + 100.0)
    k = sign * np.array([0.0, 0.0, 1 / radius, 1 / radius, 0.0, 0.0])
    u = None if cant is None else sign * np.array([0.0, 0.0, cant, cant, 0.0, 0.0])
    return track_from_arrays(s, k, u, name="curve", ds=ds)


def test_design_rule_cant_of_r300_at_80_kmh_by_hand():
    # equilibrium cant over the reference distance 1.5 m: 1.5 v^2 / (g R), v = 80 / 3.6 m/s
    v = 80.0 / 3.6
    u_eq = 1.5 * v**2 / (G * 300.0)  # = 0.25178 m
    hand = u_eq - 0.100  # less the design cant deficiency of 100 mm: 0.15178 m < 160 mm
    assert hand == pytest.approx(0.15178, abs=1e-5)
    for sign in (1.0, -1.0):
        trk = tc.apply_cant_option(_curve(sign=sign), "design_rule", 80.0)
        st = trk.station
        arc = (st >= 180.0) & (st <= 380.0)
        np.testing.assert_allclose(trk.cant[arc], sign * hand, rtol=1e-12)
        # linear along the 80 m transition: half at its middle, zero at its start
        assert trk.cant[st == 140.0][0] == pytest.approx(sign * hand / 2, rel=1e-12)
        assert trk.cant[st == 100.0][0] == 0.0 and np.all(trk.cant[st <= 100.0] == 0.0)
        assert trk.cant_source == "design_rule at 80 km/h"


def test_design_rule_caps_and_ramps_a_curve_without_transition():
    # R 200 m at 80 km/h: 1.5 v^2/(g R) - 0.1 = 0.2777 m, capped at 0.160 m
    v = 80.0 / 3.6
    assert 1.5 * v**2 / (G * 200.0) - 0.1 > 0.160
    trk = tc.apply_cant_option(_curve(radius=200.0, ramp=0.5), "design_rule", 80.0)
    st = trk.station
    assert np.max(trk.cant) == pytest.approx(0.160, rel=1e-12)
    # no transition to speak of (0.5 m): the ramp is laid at 2.25 mm/m, full cant at the
    # tangent point (100.5 m), 0.160 / 0.00225 = 71.1 m on the straight before it
    start = 100.5 - 0.160 / 2.25e-3
    assert trk.cant[np.argmin(np.abs(st - (start + 20.0)))] == pytest.approx(
        20.0 * 2.25e-3, abs=2e-3
    )
    assert np.all(trk.cant[st < start - 0.5] == 0.0)
    assert np.max(np.abs(np.diff(trk.cant))) <= 2.25e-3 * trk.ds * (1 + 1e-9)
    # a curve too gentle for the deficiency gets none: 1.5 v^2 / (g 2000) = 0.0378 < 0.1
    flat = tc.apply_cant_option(_curve(radius=2000.0), "design_rule", 80.0)
    assert np.all(flat.cant == 0.0)


def test_cant_options_and_errors():
    trk = _curve(cant=0.1)
    assert tc.apply_cant_option(trk, "from_file") is trk
    none = tc.apply_cant_option(trk, "none")
    assert np.all(none.cant == 0.0) and none.cant_source == "none"
    with pytest.raises(TrackError, match="design_speed_kmh"):
        tc.apply_cant_option(trk, "design_rule")
    with pytest.raises(TrackError, match="not one of"):
        tc.apply_cant_option(trk, "designed", 80.0)
    with pytest.raises(TrackError, match=r"\(0, 400\]"):
        tc.apply_cant_option(trk, "design_rule", -5)


def test_cant_deficiency_and_excess_by_hand():
    """R 300 m with 80 m ramps (curvature and cant linear together), 0.15 m cant, ds 0.5 m;
    d = 1.5 v^2 / (g R) - u in the arc, linear from 0 over each ramp."""
    trk = _curve(cant=0.15)
    n = trk.n_stations  # 561 stations over 560 m
    v = np.array([50.0, 100.0]) / 3.6
    d_arc = 1.5 * v**2 / (G * 300.0) - 0.15  # -0.0517 (excess), +0.2434 (deficiency) m
    st = tc.imbalance_statistics(trk.curvature, trk.cant, v)
    np.testing.assert_allclose(st["cant_excess_max"], [-d_arc[0], 0.0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(st["cant_deficiency_max"], [0.0, d_arc[1]], rtol=1e-12, atol=1e-15)
    # excess 0.0517 < 0.110 m: no share; deficiency above 0.130 m in the arc (401 stations of
    # 180 .. 380 m) and on the part of each ramp where d = d_arc (s / 80) > 0.130
    assert st["cant_excess_share"][0] == 0.0 and st["cant_deficiency_share"][0] == 0.0
    ramp_part = 80.0 * (1 - 0.130 / d_arc[1])  # m of each ramp above the limit
    hand = (401 + 2 * ramp_part / 0.5) / n
    assert st["cant_deficiency_share"][1] == pytest.approx(hand, abs=2.0 / n)
    # the registry's outputs compute them from the context
    ctx = outputs.MeasureContext(
        np.ones((2, 2, 3)),
        np.ones(2),
        np.ones((2, 2)),
        np.ones((2, 2)),
        np.arange(3.0),
        curvature=trk.curvature,
        cant=trk.cant,
        speed=v,
    )
    for name in (
        "cant_deficiency_max",
        "cant_excess_max",
        "cant_deficiency_share",
        "cant_excess_share",
    ):
        spec = outputs.OUTPUTS[name]
        assert not spec.per_rail
        np.testing.assert_array_equal(spec.compute(ctx), st[name])
