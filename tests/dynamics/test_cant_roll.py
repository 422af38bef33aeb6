"""The cant rolls the car: the library's response to a canted curve with linear ramps
against an independent solution in absolute coordinates (docs/model.md, "The cant rolls the
car").

The reference is the car of tests/dynamics/test_track_roll.py in absolute (inertial)
coordinates, now in the time domain: the track plane rolls by alpha = -psi = -u(s)/e (the
theta sense), the suspension acts on Theta - alpha (spring and damper), the roll centre is
carried sideways by c alpha, the centrifugal acceleration v^2 kappa is horizontal and
gravity vertical.  A linear ramp makes alpha piecewise linear: between the ramp ends
alpha'' = 0, and at each ramp end the roll centre's velocity jumps by c (alpha'_+ - alpha'_-),
an impulse that changes the absolute rates by M dQ' = -c E (alpha'_+ - alpha'_-).  The
reference integrates each piece with solve_ivp (rtol 1e-10) and applies the jumps; the wheel
force is the moment balance about the moving left contact point with absolute accelerations
(its Dirac part at the ramp ends is not a value at any instant and is left out, as in the
library; at a ramp end the two one-sided limits are averaged, docs/model.md).
"""

import numpy as np
import pytest
from railslosh import dynamics
from railslosh.constants import GRAVITY as G
from railslosh.constants import KMH
from railslosh.simulation.response import simulate
from railslosh.track.geometry import track_from_arrays
from railslosh.vehicle.parameters import derive, resolve
from scipy.integrate import solve_ivp

R, CANT, RAMP, ARC, V_KMH, DS = 300.0, 0.120, 80.0, 200.0, 50.0, 0.5
#: knots of the left-hand curve: straight 50 m, ramp, arc, ramp, straight 100 m
KNOTS = np.array([0.0, 50.0, 50.0 + RAMP, 50.0 + RAMP + ARC, 50.0 + 2 * RAMP + ARC])
KNOTS = np.append(KNOTS, KNOTS[-1] + 100.0)


def _track():
    k = np.array([0.0, 0.0, 1 / R, 1 / R, 0.0, 0.0])
    u = np.array([0.0, 0.0, CANT, CANT, 0.0, 0.0])
    return track_from_arrays(KNOTS, k, u, name="canted", ds=DS)


def _params():
    p, _ = resolve(None)
    return {k: float(np.asarray(v).ravel()[0]) for k, v in p.items()}


def _absolute(cargo, stations):
    """(F_R - W/2, theta, phi) at the stations from the absolute-coordinate model."""
    p = _params()
    d = derive({k: np.array([v]) for k, v in p.items()}, "paper")
    f = lambda x: float(np.asarray(x).ravel()[0])  # noqa: E731
    mB, rc, Ip = p["sprung_mass"], p["roll_arm"], p["roll_inertia"]
    L, c, b = p["tank_centre_height"], p["roll_centre_height"], p["contact_arm"]
    m, mp, m0, ell = (
        f(x) for x in (d.liquid_mass, d.pendulum_mass, d.fixed_liquid_mass, d.pendulum_length)
    )
    k_th, c_th = f(d.roll_stiffness), f(d.roll_damping)
    cl = p["damped_liquid_damping"] if cargo == "damped" else p["liquid_damping"]
    Icg = Ip - mB * rc**2
    hc, ha, H = c + rc, c + L, c + L - ell
    s_mom, Mtot = mB * rc + m * L, mB + m
    v = V_KMH * KMH
    kap = np.array([0.0, 0.0, 1 / R, 1 / R, 0.0, 0.0])
    alp = -np.array([0.0, 0.0, CANT, CANT, 0.0, 0.0]) / b  # the plane's roll, theta sense
    tk = KNOTS / v

    def piece(t):  # index of the piece holding t (left-continuous at the knots)
        return min(max(np.searchsorted(tk, t, side="right") - 1, 0), tk.size - 2)

    def inputs(t, i):  # a_c, alpha, alpha' on piece i (linear)
        w = (t - tk[i]) / (tk[i + 1] - tk[i])
        ac = v**2 * (kap[i] + w * (kap[i + 1] - kap[i]))
        rate = (alp[i + 1] - alp[i]) / (tk[i + 1] - tk[i])
        return ac, alp[i] + w * (alp[i + 1] - alp[i]), rate

    if cargo == "frozen":
        dI = f(d.liquid_axis_inertia) - mp * ell**2
        M = np.array([[Ip + m0 * L**2 + mp * (L - ell) ** 2 + dI]])
        C = np.array([[c_th]])
        K = np.array([[k_th - G * s_mom + G * mp * ell]])
        Ea = np.array([s_mom - mp * ell])
        Es = np.array([1.0])  # the suspension's row
    else:
        M = np.array([[mp * ell**2, mp * L * ell], [mp * L * ell, Ip + m * L**2]])
        C = np.array([[cl, cl], [cl, cl + c_th]])
        K = np.array([[mp * G * ell, 0.0], [0.0, k_th - G * s_mom]])
        Ea = np.array([mp * ell, s_mom])
        Es = np.array([0.0, 1.0])
    Minv = np.linalg.inv(M)
    nq = M.shape[0]

    def qdd(t, Q, Qd, i):
        ac, a, ad = inputs(t, i)
        rhs = Ea * ac + Es * (k_th * a + c_th * ad) - C @ Qd - K @ Q
        return Minv @ rhs

    def force(t, y, i):
        Q, Qd = y[:nq], y[nq:]
        ac, a, _ = inputs(t, i)
        Qa = qdd(t, Q, Qd, i)  # alpha'' = 0 inside a piece
        if cargo == "frozen":
            Th, Ph, Tha, Pha = Q[0], -Q[0], Qa[0], -Qa[0]
            lat_p = (L - ell) * Tha
            rot = (Icg + dI) * Tha
        else:
            Ph, Th, Pha, Tha = Q[0], Q[1], Qa[0], Qa[1]
            lat_p = L * Tha + ell * Pha
            rot = Icg * Tha
        bF = (
            G * (s_mom * Th + mp * ell * Ph + Mtot * c * a)
            + ac * (mB * hc + m0 * ha + mp * H)
            - (mB * hc * rc * Tha + m0 * ha * L * Tha + mp * H * lat_p)
            - rot
        )
        return np.array([bF / b, Th - a, Ph + a])

    def rhs(t, y, i):
        return np.concatenate([y[nq:], qdd(t, y[:nq], y[nq:], i)])

    ts = stations / v
    out = np.full((3, ts.size), np.nan)
    y = np.zeros(2 * nq)
    for i in range(tk.size - 1):
        if i > 0:  # the roll centre's velocity jumps by c dalpha' at the knot: an impulse
            d_rate = inputs(tk[i], i)[2] - inputs(tk[i], i - 1)[2]
            y = y.copy()
            y[nq:] -= c * d_rate * (Minv @ Ea)
        sel = np.flatnonzero((ts >= tk[i] - 1e-9) & (ts <= tk[i + 1] + 1e-9))
        sol = solve_ivp(
            rhs,
            (tk[i], tk[i + 1]),
            y,
            args=(i,),
            t_eval=ts[sel],
            method="DOP853",
            rtol=1e-10,
            atol=1e-14,
            dense_output=True,
        )
        for j, k in enumerate(sel):
            val = force(ts[k], sol.y[:, j], i)
            # at a knot: the mean of the one-sided limits (the library's central slope)
            out[:, k] = val if np.isnan(out[0, k]) else 0.5 * (out[:, k] + val)
        y = sol.sol(tk[i + 1])
    return out


@pytest.mark.parametrize("cargo", ["sloshing", "frozen", "damped"])
def test_cant_roll_against_absolute_coordinates(cargo):
    trk = _track()
    res = simulate(trk, speed_kmh=V_KMH, cargo=cargo)
    got = np.stack(
        [
            res["force_right"].values - res["total_weight"].values / 2,
            res["roll"].values,
            res["slosh"].values,
        ]
    )
    ref = _absolute(cargo, trk.station)
    rng = np.ptp(ref[0])
    print(cargo, "F_R - W/2 [kN]", ref[0].min() / 1e3, ref[0].max() / 1e3)
    assert np.max(np.abs(got[0] - ref[0])) < 1e-6 * rng
    for r in (1, 2):
        assert np.max(np.abs(got[r] - ref[r])) < 1e-6 * np.ptp(ref[r])


def test_switched_off_is_the_computation_of_before():
    """cant_roll=False (the paper's assumption) is the one-input system with the lateral
    channel alone, the computation of before: the same arrays."""
    from railslosh import excitation
    from railslosh.engine.history import history
    from railslosh.simulation.setup import prepare_batch

    trk = _track()
    for cargo in ("sloshing", "frozen"):
        off = prepare_batch(trk, None, speed_kmh=V_KMH, cargo=cargo, cant_roll=False)
        assert off.system.inputs == ("lateral_acceleration",)
        assert off.excitation.signal_names == ("curvature", "cant")
        ref = prepare_batch(trk, None, speed_kmh=V_KMH, cargo=cargo, channels=("lateral",))
        z_off = history(off.system, off.disc, off.x0, off.excitation)
        z_ref = history(ref.system, ref.disc, ref.x0, ref.excitation)
        np.testing.assert_array_equal(z_off, z_ref)
        on = prepare_batch(trk, None, speed_kmh=V_KMH, cargo=cargo)
        assert on.system.inputs == ("lateral_acceleration", "track_roll", "track_roll_rate")
        assert excitation.default_channels(trk) == ("lateral", "cant_roll")
        # the lateral column of the three-input system is the one-input system's
        np.testing.assert_array_equal(on.system.B[..., 0], off.system.B[..., 0])
        np.testing.assert_array_equal(on.system.Dz[..., 0], off.system.Dz[..., 0])


def test_no_cant_keeps_the_one_input_system():
    k = np.array([0.0, 0.0, 1 / R, 1 / R, 0.0, 0.0])
    flat = track_from_arrays(KNOTS, k, np.zeros(6), name="flat", ds=DS)
    on = simulate(flat, speed_kmh=V_KMH)
    off = simulate(flat, speed_kmh=V_KMH, cant_roll=False)
    np.testing.assert_array_equal(on["force_right"].values, off["force_right"].values)


@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])
def test_constant_cant_has_no_dynamic_roll(cargo):
    """Started in the equilibrium of a canted arc (lead_in=0), the shifted state puts the car
    at rest in the plane: the outputs stay those of the paper's formulation (a constant
    roll of the plane does nothing but tilt gravity)."""
    from railslosh.engine.history import history
    from railslosh.simulation.setup import prepare_batch

    trk = track_from_arrays([0.0, 100.0], [1 / R, 1 / R], [CANT, CANT], name="arc", ds=DS)
    z = {}
    for on in (True, False):
        bt = prepare_batch(trk, None, speed_kmh=V_KMH, cargo=cargo, lead_in=0, cant_roll=on)
        z[on] = history(bt.system, bt.disc, bt.x0, bt.excitation)
    scale = np.abs(z[False]).max(axis=-1, keepdims=True) + 1e-12
    assert np.max(np.abs(z[True] - z[False]) / scale) < 1e-9


def test_system_columns_of_the_plane_roll():
    """psi enters the shifted state through A^2 B_psi, psi' only the outputs; the other
    columns are untouched and the shift is (A B_psi, B_psi)."""
    p = {k: np.array([v]) for k, v in _params().items()}
    both = ("lateral_acceleration", "track_roll_acceleration")
    s2 = dynamics.build_system(p, "sloshing", "paper", both)
    s3 = dynamics.build_system(
        p, "sloshing", "paper", ("lateral_acceleration", *dynamics.system.PLANE_INPUTS)
    )
    Bp = s2.B[0, :, 1]
    A = s2.A[0]
    np.testing.assert_allclose(s3.B[0, :, 1], A @ A @ Bp, rtol=1e-12)
    np.testing.assert_array_equal(s3.B[0, :, 2], 0.0)
    np.testing.assert_allclose(s3.state_shift[0, :, 1], A @ Bp, rtol=1e-12)
    np.testing.assert_array_equal(s3.state_shift[0, :, 2], Bp)
    np.testing.assert_array_equal(s3.B[..., 0], s2.B[..., 0])


def test_tank_car_rests_on_the_mean_cant_under_its_wheels():
    """With the tank-car layout the car body rests on its bogies, which roll with the track
    under their wheelsets: the cant it feels is the mean at the wheel offsets; the paper
    layout (one contact point) feels the cant at its station, the same batch as without."""
    from railslosh.damage.layout import axle_layout
    from railslosh.simulation.setup import prepare_batch

    trk = _track()
    off = axle_layout("tank-car").offsets
    bt = prepare_batch(trk, None, speed_kmh=V_KMH, wheel_offsets=off)
    felt = bt.excitation.signals[bt.excitation.signal_names.index("cant")]
    st = trk.station
    for s0 in (50.0, 60.0, 127.0, 200.0):  # by hand: the ramp's value at s0 + d_j, averaged
        hand = np.mean([np.interp(s0 + d, KNOTS, [0, 0, CANT, CANT, 0, 0]) for d in off])
        assert felt[st == s0][0] == pytest.approx(hand, abs=1e-15)
    assert bt.track.cant is trk.cant  # the track itself (its outputs) keeps its cant
    one = prepare_batch(trk, None, speed_kmh=V_KMH, wheel_offsets=axle_layout("paper").offsets)
    np.testing.assert_array_equal(
        one.excitation.signals, prepare_batch(trk, None, speed_kmh=V_KMH).excitation.signals
    )
