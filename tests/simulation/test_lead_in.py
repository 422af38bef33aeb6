"""The lead-in for tracks that start inside a curve (docs/model.md, "Initial state")."""

from pathlib import Path

import numpy as np
import pytest
from railslosh import dynamics
from railslosh.engine.history import history
from railslosh.simulation.setup import prepare_batch

ROOT = Path(__file__).resolve().parents[2]
SGW = ROOT.parent / "shared" / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"
DS = 0.5


def in_curve(radius=400.0, length=800.0):
    station = np.arange(0.0, length + DS / 2, DS)
    return station, np.full(station.size, 1.0 / radius)


def _forces(track, params, cargo, lead_in):
    bt = prepare_batch(track, params, speed_kmh=60.0, cargo=cargo, lead_in=lead_in)
    return bt, history(bt.system, bt.disc, bt.x0, bt.excitation)[:, 0]


def test_without_lead_in_the_car_starts_in_the_curve_equilibrium():
    bt, f = _forces(in_curve(), {}, "sloshing", 0.0)
    np.testing.assert_allclose(bt.x0, dynamics.equilibrium(bt.system, bt.excitation.at(0)))
    assert np.ptp(f) < 1e-9 * f.mean()  # it stays there


def test_a_straight_track_has_no_lead_in():
    station = np.arange(0.0, 200.0, DS)
    bt = prepare_batch((station, np.zeros(station.size)), {}, speed_kmh=60.0, lead_in=100.0)
    assert np.all(bt.x0 == 0)


def test_lead_in_arrives_near_the_curve_equilibrium_and_settles_to_it():
    """After a 100 m ramp the light liquid has followed (residual sloshing only), and the
    same quasi-static force is reached far into the curve."""
    bt, f = _forces(in_curve(length=3000.0), {"liquid_damping": 5e4}, "sloshing", 100.0)
    _, f_eq = _forces(in_curve(length=3000.0), {"liquid_damping": 5e4}, "sloshing", 0.0)
    assert abs(f[0, -1] - f_eq[0, -1]) < 1e-3 * (f_eq[0, -1] - bt.system.total_weight[0] / 2)
    assert abs(f[0, 0] - f_eq[0, 0]) < 0.2 * (f_eq[0, 0] - bt.system.total_weight[0] / 2)


def test_heavily_damped_liquid_does_not_shift_during_the_lead_in():
    """With c -> infinity the liquid cannot follow the ramp: the damped cargo arrives with
    its liquid locked to the tank, as the frozen cargo does (not in the curve equilibrium)."""
    bt, _ = _forces(in_curve(), {"damped_liquid_damping": 2e11}, "damped", 100.0)
    shift = bt.x0[0, 0] + bt.x0[0, 2]  # phi + theta: the liquid's turn relative to the tank
    eq = dynamics.equilibrium(bt.system, bt.excitation.at(0))[0]
    eq_shift = eq[0] + eq[2]  # in the curve equilibrium the liquid hangs at phi = a/g
    assert abs(eq_shift) > 0.05
    # in 6 s of lead-in it shifts by ~ t g m r_d / c = 1e-5 of that
    assert abs(shift) < 1e-4 * abs(eq_shift)


@pytest.mark.slow  # a whole real line (../shared)
@pytest.mark.skipif(not SGW.exists(), reason="../shared/tracks (St. Gallen-Wil) not present")
def test_damped_tends_to_the_locked_pendulum_on_st_gallen_wil(monkeypatch):
    """St. Gallen-Wil starts in a curve.  With the lead-in, the damped cargo at 2e11 N m s/rad
    and the frozen cargo without the liquid's centroidal inertia (the locked pendulum) agree
    within 0.1 % of the force range; without it they differed by ~15 %."""
    import railslosh.vehicle.parameters as vp
    from railslosh.track.readers import load_track

    track = load_track(SGW, ds=DS)
    assert track.curvature[0] != 0
    damped = _forces(track, {"damped_liquid_damping": 2e11}, "damped", 100.0)[1][0]
    no_lead = _forces(track, {"damped_liquid_damping": 2e11}, "damped", 0.0)[1][0]
    monkeypatch.setattr(
        vp, "segment_polar_moment", lambda f, r: vp.centroid_distance(f, r) ** 2 * np.pi * r**2 * f
    )
    locked = _forces(track, {}, "frozen", 100.0)[1][0]
    rng = np.ptp(locked)
    assert np.max(np.abs(damped - locked)) < 1e-3 * rng
    assert np.max(np.abs(no_lead - locked)) > 0.05 * rng
