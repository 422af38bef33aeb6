"""The kink criterion for smooth signals (docs/engine.md, "The kink criterion"): on a track
whose curvature was estimated (``Track.estimated``: the samples of a smooth function), the
engine at variable speed corrects only the genuine kinks, and is as accurate against the
SMOOTH input as with every slope change corrected.

The reference: the continuous-time system of the batch (x' = A x + B u, F = Cz x + Dz u + z0,
the library's own matrices: what is tested is the engine's time discretisation) integrated
by ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10) on the time axis with the analytic
input u(t) = v(t)^2 kappa(s(t)): kappa a raised-cosine curve (C1, no kink of its own), s(t)
and v(t) of a start from rest at a constant acceleration to a constant speed.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from railslosh.engine import profile as ep
from railslosh.engine.profile_constants import KINK_REL_SMOOTH
from railslosh.simulation import profile as sp
from railslosh.simulation.setup import prepare_batch
from railslosh.track.geometry import track_from_arrays
from scipy.integrate import solve_ivp

K0, S0, LB, LENGTH = 1.0 / 400.0, 120.0, 150.0, 400.0  # the curve: 1/m, m, m, m
A1, S1 = 0.6, 200.0  # traction from rest to s = S1 (m/s^2, m), then constant speed
V1 = math.sqrt(2 * A1 * S1)
T1 = V1 / A1
T_END = T1 + (LENGTH - S1) / V1


def kappa(s):
    s = np.asarray(s, dtype=float)
    x = np.clip((s - S0) / LB, 0.0, 1.0)
    return K0 * 0.5 * (1.0 - np.cos(2.0 * np.pi * x))


def kinematics(t):
    t = np.asarray(t, dtype=float)
    t1 = np.minimum(t, T1)
    s = np.where(t <= T1, 0.5 * A1 * t1 * t1, S1 + V1 * (t - T1))
    v = np.where(t <= T1, A1 * t1, V1)
    return s, v


def smooth_track(ds):
    s = np.arange(0.0, LENGTH + 0.5 * ds, ds)
    return track_from_arrays(s, kappa(s), np.zeros_like(s), ds=ds, name="smooth", estimated=True)


def batch(ds, cargo):
    trk = smooth_track(ds)
    prof = np.sqrt(np.where(trk.station <= S1, 2 * A1 * trk.station, V1 * V1))
    return prepare_batch(trk, {"fill_level": 0.5}, speed_profile=prof, cargo=cargo, lead_in=0)


def every_kink(bt):
    """The batch with its signals taken as piecewise linear (every slope change corrected)."""
    pr = bt.profile
    return replace(bt, profile=replace(pr, excitation=replace(pr.excitation, smooth=False)))


def engine_forces(bt):
    h = sp.time_history(bt)
    live = np.isfinite(h["time"][0])
    return h["time"][0, live], h["force_right"][0, live]


def reference_forces(bt, times):
    """solve_ivp of the batch's continuous system with the analytic input."""
    sy = bt.system
    A, B = sy.A[0], sy.B[0]
    Cz, Dz, z0 = sy.Cz[0], sy.Dz[0], sy.z0[0]
    pexc = bt.profile.excitation
    q = pexc.inputs.index("lateral_acceleration")
    # the engine's sign and scale of the curvature's input, read off its excitation at one
    # station (the same for every station: a speed term times the signal)
    j = int(round(0.5 * (S0 + S0 + LB) / bt.track.ds))
    u1 = pexc.at(np.array([float(j)]), np.array([10.0]), np.array([0.0]))[0]
    c = u1[q] / (100.0 * float(kappa(j * bt.track.ds)))
    assert abs(abs(c) - 1.0) < 1e-9 and np.allclose(np.delete(u1, q), 0.0)

    def u_of(t):
        s, v = kinematics(t)
        u = np.zeros((B.shape[1], np.size(t)))  # the system's inputs, pexc's first
        u[q] = c * v * v * kappa(s)
        return u

    def rhs(t, x):
        return A @ x + B @ u_of(np.array([t]))[:, 0]

    x0 = bt.x0[0]
    assert np.allclose(x0, 0.0, atol=1e-12)  # at rest on a straight
    pieces = []
    for t0, t1 in ((0.0, T1), (T1, T_END)):  # the change of acceleration: its own piece
        sol = solve_ivp(rhs, (t0, t1), x0, method="DOP853", rtol=1e-10, atol=1e-13,
                        dense_output=True)  # fmt: skip
        pieces.append((t0, t1, sol.sol))
        x0 = sol.y[:, -1]
    tt = np.minimum(times, T_END)
    F = np.full(tt.size, np.nan)
    for t0, t1, sol in pieces:
        sel = (tt >= t0) & (tt <= t1)
        X = sol(tt[sel])
        F[sel] = Cz[0] @ X + Dz[0] @ u_of(tt[sel]) + z0[0]
    assert np.isfinite(F).all()
    return F


@pytest.fixture(scope="module", params=["sloshing", "frozen"])
def errors(request):
    cargo = request.param
    out = {}
    for ds in (0.5, 0.25):
        bt = batch(ds, cargo)
        assert bt.profile.excitation.smooth  # an estimated track: smooth signals
        kinked = ep.kinked_stations(bt.profile.excitation, ds)
        every = ep.kinked_stations(every_kink(bt).profile.excitation, ds)
        res = {"kinked": kinked.mean(), "every": every.mean()}
        for name, b in (("smooth", bt), ("all", every_kink(bt))):
            t, F = engine_forces(b)
            Fref = reference_forces(b, t)
            res[name] = np.max(np.abs(F - Fref)) / (Fref.max() - Fref.min())
        out[ds] = res
    return out


def test_only_the_genuine_kinks_of_a_smooth_signal_are_corrected(errors):
    # the raised cosine's slope changes by ~2 pi ds / LB of its amplitude per station: below
    # KINK_REL_SMOOTH but near its slope's zeros (the curve's ends and its apex)
    assert 2 * math.pi * 0.5 / LB < KINK_REL_SMOOTH
    for ds in (0.5, 0.25):
        assert errors[ds]["every"] > 0.3  # the curve's stations (150 m of 400)
        assert errors[ds]["kinked"] < 0.2 * errors[ds]["every"]


def test_a_smooth_signal_is_solved_as_accurately_as_with_every_kink_corrected(errors):
    """Against the smooth input both are second-order schemes: within 1e-4 of the force range
    at ds 0.5 m (the accuracy of the scheme on a design track, tests/engine/
    test_variable_speed.py), converging at second order."""
    for name in ("smooth", "all"):
        assert errors[0.5][name] < 1e-4, errors
        assert errors[0.5][name] / errors[0.25][name] >= 3.0, errors
