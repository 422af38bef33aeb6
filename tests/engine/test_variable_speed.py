"""The engine at a variable speed profile against an independent time-axis solver.

A run starts from a stop, accelerates at 0.5 m/s^2 through a clothoid (with a linear cant
ramp to 100 mm) into an R = 300 m curve and brakes at 0.6 m/s^2 on the way out into a lower
limit (40.02 km/h).  The reference integrates the 2-DOF equations of docs/model.md, written
here from the text (Table 1 at half fill, the paper's pendulum; the frozen cargo with the
liquid's centroidal inertia), in coordinates relative to the track plane, with
``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10) on the time axis: a(t) = v(t)^2 kappa(s(t))
- g u(s(t)) / e and psi''(t) = (v^2 u'' + v' u') / e, kappa and u the analytic piecewise-linear
functions of s, s(t) and v(t) analytic from the constant accelerations; the Dirac parts of
u'' at the ramp ends as jumps of the rates, M dq' = E_psi v du' / e.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from railslosh.damage.layout import axle_layout
from railslosh.damage.segments import SegmentPlan
from railslosh.simulation import profile as sp
from railslosh.simulation.setup import prepare_batch
from railslosh.track.geometry import track_from_arrays
from scipy.integrate import solve_ivp

G = 9.80665
# Table 1 (docs/model.md), half fill, the paper's pendulum
b = 1.49
L_OC, L, c = 0.7, 2.52, 0.23
k_s, c_s, SW = 5.0e6, 1.2e4, 2.0
m_B, I_p, r, V, rho, fill, C_liq = 8000.0, 5000.0, 1.54, 113.55, 780.0, 0.5, 3000.0
K_th = 4 * k_s * (SW / 2) ** 2
C_th = 4 * c_s * (SW / 2) ** 2
m = rho * V * fill
l = 4 * r / (3 * math.pi)  # noqa: E741 (the pendulum length l of docs/model.md, r_d at half fill)
h_c, h_a, H = c + L_OC, c + L, c + L - l
W = (m_B + m) * G
I_cg = I_p - m_B * L_OC**2
J0 = I_cg + m_B * h_c**2 + m * H**2
dI = rho * V / (math.pi * r**2) * (math.pi * r**4 / 4) - m * l**2  # rigid liquid, frozen

# the line: straight, clothoid + cant ramp, arc R 300 m with 100 mm, ramp out, straight
KNOTS = np.array([0.0, 40.0, 100.0, 250.0, 310.0, 420.0])
KAPPA = np.array([0.0, 0.0, 1 / 300, 1 / 300, 0.0, 0.0])
CANT = np.array([0.0, 0.0, 0.1, 0.1, 0.0, 0.0])
A1, A2 = 0.5, 0.6  # m/s^2: traction from the stop, braking into the lower limit
S1, S2 = 264.0, 381.0  # end of traction (v^2 = 2 A1 S1), end of braking
V1 = math.sqrt(2 * A1 * S1)
V2 = math.sqrt(V1**2 - 2 * A2 * (S2 - S1))  # 11.118 m/s, 40.02 km/h
T1 = V1 / A1
T2 = T1 + (V1 - V2) / A2
T_END = T2 + (KNOTS[-1] - S2) / V2


def kinematics(t):
    """s, v, v' at time(s) t (analytic)."""
    t = np.asarray(t, dtype=float)
    t1 = np.clip(t, 0.0, T1)
    tau = np.clip(t - T1, 0.0, T2 - T1)
    t3 = np.maximum(t - T2, 0.0)
    s = np.where(
        t <= T1,
        0.5 * A1 * t1 * t1,
        np.where(t <= T2, S1 + V1 * tau - 0.5 * A2 * tau * tau, S2 + V2 * t3),
    )
    v = np.where(t <= T1, A1 * t1, np.where(t <= T2, V1 - A2 * tau, V2))
    vd = np.where(t <= T1, A1, np.where(t <= T2, -A2, 0.0))
    return s, v, vd


def time_at(s):
    if s <= S1:
        return math.sqrt(2 * s / A1)
    if s <= S2:  # V1 tau - A2 tau^2 / 2 = s - S1
        return T1 + (V1 - math.sqrt(V1 * V1 - 2 * A2 * (s - S1))) / A2
    return T2 + (s - S2) / V2


def speed_at_stations(station):
    v2 = np.where(
        station <= S1,
        2 * A1 * station,
        np.where(station <= S2, V1**2 - 2 * A2 * (station - S1), V2**2),
    )
    return np.sqrt(v2)


def piece(s, values):
    return np.interp(s, KNOTS, values)


def slope(s, values):
    i = np.clip(np.searchsorted(KNOTS, s, side="right") - 1, 0, KNOTS.size - 2)
    return (values[i + 1] - values[i]) / (KNOTS[i + 1] - KNOTS[i])


def matrices(cargo):
    M = np.array([[m * l * l, m * L * l], [m * L * l, I_p + m * L * L]])
    C = np.array([[C_liq, C_liq], [C_liq, C_th + C_liq]])
    K = np.array([[m * G * l, 0.0], [0.0, K_th - m_B * G * L_OC - m * G * L]])
    E = np.array([m * l, m_B * L_OC + m * L])
    Epsi = np.array([m * l * H, I_p + m_B * L_OC * c + m * H * L])
    if cargo == "frozen":
        T = np.array([[-1.0], [1.0]])
        return (
            T.T @ M @ T + dI,
            T.T @ C @ T,
            T.T @ K @ T,
            T.T @ E,
            T.T @ Epsi + dI,
        )
    return M, C, K, E, Epsi


def inputs(t):
    s, v, vd = kinematics(t)
    a = v * v * piece(s, KAPPA) - G * piece(s, CANT) / b
    psi2 = vd * slope(s, CANT) / b  # the regular part (u'' = 0 between the kinks)
    return a, psi2


def force(cargo, q, qd, t):
    """F_R of docs/model.md (moments about the left contact point), the regular part of
    psi'' included; q, qd (d, n) at times t (n,)."""
    M, C, K, E, Epsi = matrices(cargo)
    a, psi2 = inputs(t)
    qdd = np.linalg.solve(M, np.outer(E, a) + np.outer(Epsi, psi2) - C @ qd - K @ q)
    if cargo == "frozen":
        th, thdd = q[0], qdd[0]
        ph, phdd = -th, -thdd
        extra = -dI * thdd + (J0 + dI) * psi2
    else:
        ph, th = q
        phdd, thdd = qdd
        extra = J0 * psi2
    bF = (
        W * b / 2
        + G * (m_B * L_OC * th + m * L * th + m * l * ph)
        + a * (m_B * h_c + m * H)
        - (I_p + m_B * L_OC * c) * thdd
        - m * H * (L * thdd + l * phdd)
        + extra
    )
    return bF / b


def reference(cargo):
    """Dense solution pieces [(t0, t1, sol)] between the kinks and the speed changes."""
    M, C, K, E, Epsi = matrices(cargo)
    d = M.shape[0]
    Minv = np.linalg.inv(M)

    def rhs(t, y):
        a, psi2 = inputs(t)
        q, qd = y[:d], y[d:]
        return np.r_[qd, Minv @ (E * float(a) + Epsi * float(psi2) - C @ qd - K @ q)]

    events = sorted({time_at(s) for s in KNOTS[1:-1]} | {T1, T2})
    bounds = [0.0, *events, T_END]
    y = np.zeros(2 * d)
    out = []
    for t0, t1 in zip(bounds[:-1], bounds[1:], strict=True):
        s0 = kinematics(t0)[0]
        if any(abs(s0 - k) < 1e-9 for k in KNOTS[1:-1]):  # a ramp end: psi' jumps
            i = int(np.argmin(abs(KNOTS - s0)))
            du = (CANT[i + 1] - CANT[i]) / (KNOTS[i + 1] - KNOTS[i]) - (CANT[i] - CANT[i - 1]) / (
                KNOTS[i] - KNOTS[i - 1]
            )
            y = y.copy()
            y[d:] += Minv @ Epsi * kinematics(t0)[1] * du / b
        sol = solve_ivp(
            rhs, (t0, t1), y, method="DOP853", rtol=1e-10, atol=1e-13, dense_output=True
        )
        out.append((t0, t1, sol.sol))
        y = sol.y[:, -1]
    return out, d


def reference_force(cargo, times):
    pieces, d = reference(cargo)
    return dense_force(cargo, times, pieces, d), pieces, d


def dense_force(cargo, times, pieces, d):
    """The reference force at ``times`` from the dense pieces."""
    tt = np.minimum(times, T_END)
    F = np.full(tt.size, np.nan)
    for t0, t1, sol in pieces:
        sel = (tt >= t0) & (tt <= t1)
        if sel.any():
            Y = sol(tt[sel])
            F[sel] = force(cargo, Y[:d], Y[d:], tt[sel])
    assert np.isfinite(F).all()
    return F


def track(ds):
    return track_from_arrays(KNOTS, KAPPA, CANT, ds=ds, name="accelerate-curve-brake")


def library(cargo, ds):
    trk = track(ds)
    prof = speed_at_stations(trk.station)
    bt = prepare_batch(trk, {"fill_level": 0.5}, speed_profile=prof, cargo=cargo, lead_in=0)
    h = sp.time_history(bt)
    live = np.isfinite(h["time"][0])
    return bt, h["time"][0, live], h["force_right"][0, live], h["station"][0, live]


@pytest.fixture(scope="module", params=["sloshing", "frozen"])
def solved(request):
    cargo = request.param
    out = {}
    for ds in (0.5, 0.25):
        bt, t, F, s = library(cargo, ds)
        Fref, pieces, d = reference_force(cargo, t)
        out[ds] = dict(bt=bt, t=t, F=F, s=s, Fref=Fref)
    out["cargo"], out["pieces"], out["d"] = cargo, pieces, d
    return out


def test_the_time_grid_and_the_kinematics_are_the_analytic_ones(solved):
    bt, t, s = solved[0.5]["bt"], solved[0.5]["t"], solved[0.5]["s"]
    g = bt.profile.grid
    assert g.running_time[0] == pytest.approx(T_END, rel=1e-12)
    assert t[-1] == pytest.approx(T_END, rel=1e-12)
    assert np.max(np.diff(t)) * np.max(speed_at_stations(bt.track.station)) <= 0.5 * (1 + 1e-12)
    exact = kinematics(t)[0]
    assert np.max(np.abs(s - exact)) < 1e-9
    # the run's mean speed: the line over its running time
    assert bt.v_kmh == pytest.approx(KNOTS[-1] / T_END * 3.6, rel=1e-12)


def test_forces_agree_with_the_time_axis_solver_and_converge(solved):
    err = {}
    for ds in (0.5, 0.25):
        F, Fref = solved[ds]["F"], solved[ds]["Fref"]
        span = Fref.max() - Fref.min()
        err[ds] = np.max(np.abs(F - Fref)) / span
    assert err[0.5] < 1e-4, err
    assert err[0.5] / err[0.25] >= 3.0, err


def test_force_extremes_and_damage_sums_agree(solved):
    """The streaming engine (both backends): its extremes are those of the time samples, its
    segment damage the integral of F^n ds over the segments' cells, from the dense solution."""
    ds = 0.5
    bt, Fref, t = solved[ds]["bt"], solved[ds]["Fref"], solved[ds]["t"]
    span = Fref.max() - Fref.min()
    plan = SegmentPlan(bt.track.n_stations, ds, axle_layout("paper"), 10.0)
    n = 3.0
    # the reference damage of each segment: int F^n ds over [s_first - ds/2, s_last + ds/2)
    pieces, d = solved["pieces"], solved["d"]
    edges = plan.segment_start() - ds / 2
    edges = np.r_[edges, edges[-1] + plan.segment_length]
    tt = np.linspace(0.0, T_END, 400_001)
    ss, vv, _ = kinematics(tt)
    FF = dense_force(solved["cargo"], tt, pieces, d)
    integrand = np.maximum(FF, 0.0) ** n * vv / ds
    cum = np.r_[0.0, np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(tt))]
    at = np.interp(np.clip(edges, 0.0, KNOTS[-1]), ss, cum)
    ref_seg = np.diff(at)
    # the end stations' cells reach half a station beyond the line, the end value held there
    # (as at constant speed, where the first station counts a whole station)
    ref_seg[0] += 0.5 * max(FF[0], 0.0) ** n
    for backend in ("numpy", "numba"):
        seg, fmax, fmin = sp.stream_batch(
            bt,
            n,
            1.0,
            plan.bin_of_step,
            plan.n_bins,
            backend=backend,
            targets=plan.bin_targets,
            n_out=plan.n_segments,
        )
        assert abs(fmax[0, 0] - Fref.max()) < 1e-4 * span
        assert abs(fmin[0, 0] - Fref.min()) < 1e-4 * span
        assert abs(fmax[0, 1] - (W - Fref.min())) < 1e-4 * span
        # the documented rule on the reference forces at the samples: each sample stands for
        # [(s_k-1 + s_k) / 2, (s_k + s_k+1) / 2] (half a station beyond the ends), split
        # between the station cells [s_j - ds/2, s_j + ds/2) -- then the segments' cells
        sig = kinematics(t)[0] / ds
        mid = 0.5 * (sig[1:] + sig[:-1])
        lo, hi = np.r_[sig[0] - 0.5, mid], np.r_[mid, sig[-1] + 0.5]
        cell_sum = np.zeros(bt.track.n_stations + 1)
        power = np.maximum(Fref, 0.0) ** n
        for a, z, p in zip(lo, hi, power, strict=True):
            j = int(np.floor(a + 0.5))
            edge = j + 0.5
            cell_sum[j] += (min(z, edge) - a) * p
            cell_sum[j + 1] += max(z - edge, 0.0) * p
        first = (plan.segment_start() / ds).round().astype(int)
        rule = np.array([cell_sum[f : f + plan.steps_per_segment].sum() for f in first])
        assert np.abs(seg[0, 0] / rule - 1).max() < 1e-4, backend
        # against the integral itself: the quadrature's own O(ds^2) error on top
        rel = np.abs(seg[0, 0] / ref_seg - 1)
        assert rel.max() < 1e-3, (backend, rel.max())
        # and the true extremes of the continuous force, to the sampling
        assert abs(fmax[0, 0] - FF.max()) < 2e-3 * span
