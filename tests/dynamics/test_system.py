"""Physics of the 2-DOF tank-car model against independent solvers and closed forms."""

from types import SimpleNamespace

import numpy as np
import pytest
from railslosh import dynamics, excitation
from railslosh.engine import stream as engine
from railslosh.errors import ParameterError
from railslosh.simulation.response import free_response, natural_modes, prepare, simulate
from railslosh.vehicle.parameters import (
    GRAVITY,
    centroid_distance,
    defaults,
    derive,
    resolve,
    segment_half_angle,
)
from scipy.integrate import solve_ivp

G = GRAVITY
P0 = defaults()


def ramp_track(ds=0.5, straight=100.0, ramp=60.0, arc=200.0, radius=300.0):
    """Knots of straight - clothoid - arc - clothoid - straight (curvature piecewise linear)."""
    s_knots = np.cumsum([0, straight, ramp, arc, ramp, straight])
    k_knots = np.array([0, 0, 1 / radius, 1 / radius, 0, 0])
    station = np.arange(0.0, s_knots[-1] + ds / 2, ds)
    return station, np.interp(station, s_knots, k_knots), s_knots, k_knots


# --- geometry ---------------------------------------------------------------------------


def test_half_fill_geometry_matches_paper():
    assert segment_half_angle(0.5) == pytest.approx(np.pi / 2, abs=1e-13)
    r = P0["tank_radius"]
    assert centroid_distance(0.5, r) == pytest.approx(4 * r / (3 * np.pi), rel=1e-13)
    p, _ = resolve()
    d = derive(p)
    assert float(d.liquid_mass) == pytest.approx(44284, abs=1.0)  # Table 1: 44 284 kg
    assert float(d.roll_stiffness) == pytest.approx(2.0e7)  # Table 1: 20 000 000 N m/rad


def test_fill_level_limits_and_round_trip():
    f = np.linspace(0.001, 0.999, 500)
    a = segment_half_angle(f)
    assert np.allclose((2 * a - np.sin(2 * a)) / (2 * np.pi), f, atol=1e-13, rtol=0)
    r_d = centroid_distance(f, 1.0)
    assert np.all(np.diff(r_d) < 0)  # centroid approaches the axis as the tank fills
    assert centroid_distance(0.99999, 1.0) < 1e-4
    assert centroid_distance(1e-6, 1.0) == pytest.approx(1.0, abs=1e-3)  # a thin layer at the wall


# --- against an independent integrator ---------------------------------------------------


def _rhs_second_order(p, cargo, a_of_t):
    """Build M q'' + C q' + K q = E a directly from the matrices (no state space, no expm)."""
    M, C, K, E, Gq, Ga, Gacc, d = dynamics.second_order(p, cargo)
    M, C, K, E = M[0], C[0], K[0], E[0, :, 0]  # one input: the lateral acceleration
    Minv = np.linalg.inv(M)
    dof = E.size

    def rhs(t, y):
        q, qd = y[:dof], y[dof:]
        qdd = Minv @ (E * a_of_t(t) - C @ qd - K @ q)
        return np.concatenate([qd, qdd])

    def force(t, y):
        q, qd = y[:dof], y[dof:]
        a = a_of_t(t)
        qdd = Minv @ (E * a - C @ qd - K @ q)
        b = p["contact_arm"][0]
        return d.total_weight[0] / 2 + (Gq[0] @ q + Ga[0, 0] * a + Gacc[0] @ qdd) / b

    return rhs, force, dof


@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])
def test_first_order_hold_matches_solve_ivp(cargo):
    speed_kmh = 54.0
    v = speed_kmh / 3.6
    station, kappa, s_knots, k_knots = ramp_track()
    res = simulate((station, kappa), {}, speed_kmh=speed_kmh, cargo=cargo, hold="foh", ds=0.5)
    p, *_ = prepare({}, speed_kmh, cargo)

    def a_of_t(t):
        return v**2 * np.interp(v * t, s_knots, k_knots)

    rhs, force, dof = _rhs_second_order(p, cargo, a_of_t)
    t_eval = station / v
    ys = np.empty((t_eval.size, 2 * dof))
    y = np.zeros(2 * dof)  # starts at rest on the straight
    kinks = s_knots / v  # integrate piecewise so the integrator sees smooth input
    for t0, t1 in zip(kinks[:-1], kinks[1:], strict=True):
        sol = solve_ivp(
            rhs, (t0, t1), y, dense_output=True, rtol=1e-10, atol=1e-14, method="DOP853"
        )
        sel = (t_eval >= t0 - 1e-12) & (t_eval <= t1 + 1e-12)
        ys[sel] = sol.sol(t_eval[sel]).T
        y = sol.y[:, -1]
    f_ivp = np.array([force(t, yy) for t, yy in zip(t_eval, ys, strict=True)])
    theta_ivp = ys[:, dof - 1] if cargo == "sloshing" else ys[:, 0]
    scale_f = np.max(np.abs(f_ivp - f_ivp[0]))
    assert np.max(np.abs(res["force_right"].values - f_ivp)) < 1e-6 * scale_f
    scale_t = np.max(np.abs(theta_ivp))
    assert np.max(np.abs(res["roll"].values - theta_ivp)) < 1e-6 * scale_t
    if cargo == "sloshing":
        scale_p = np.max(np.abs(ys[:, 0]))
        assert np.max(np.abs(res["slosh"].values - ys[:, 0])) < 1e-6 * scale_p


def test_zero_order_hold_is_the_paper_discretisation():
    """ZOH: the state after one step equals the exact response to a constant input."""
    p, v_kmh, n, system = prepare({}, 50.0)
    disc = dynamics.discretise(system, 0.01, "zoh")
    rhs, _, dof = _rhs_second_order(p, "sloshing", lambda t: 1.0)
    y0 = np.array([0.01, 0.02, -0.003, 0.004])  # [phi, theta, phi', theta']
    sol = solve_ivp(rhs, (0, 0.01), y0, rtol=1e-12, atol=1e-15, method="DOP853")
    x0 = y0[[0, 2, 1, 3]]  # interleave to [phi, phi', theta, theta']
    x1 = disc.Phi[0] @ x0 + disc.G0[0, :, 0] * 1.0
    assert np.allclose(x1, sol.y[[0, 2, 1, 3], -1], rtol=1e-9, atol=1e-13)


# --- quasi-static limits -----------------------------------------------------------------


def test_quasi_static_load_transfer_closed_form():
    """A very long constant curve: phi -> a/g, theta -> closed form, F_R -> closed form."""
    radius, speed_kmh = 400.0, 60.0
    v = speed_kmh / 3.6
    a = v**2 / radius
    station = np.arange(0, 3000.5, 0.5)
    kappa = np.interp(station, [0, 100, 200, 3000], [0, 0, 1 / radius, 1 / radius])
    res = simulate((station, kappa), {}, speed_kmh=speed_kmh, ds=0.5)
    mB, rc, L, c, b = (
        P0[k]
        for k in (
            "sprung_mass",
            "roll_arm",
            "tank_centre_height",
            "roll_centre_height",
            "contact_arm",
        )
    )
    m = P0["liquid_density"] * P0["tank_capacity"] * 0.5
    r_d = 4 * P0["tank_radius"] / (3 * np.pi)
    k_theta = 4 * P0["spring_stiffness"] * (P0["spring_track"] / 2) ** 2
    theta = (mB * rc + m * L) * a / (k_theta - mB * G * rc - m * G * L)
    phi = a / G
    W = (mB + m) * G
    H = c + L - r_d
    f_r = (
        W / 2
        + (G * (mB * rc * theta + m * (L * theta + r_d * phi)) + a * (mB * (c + rc) + m * H)) / b
    )
    end = res.isel(station=-1)
    assert float(end["slosh"]) == pytest.approx(phi, rel=1e-6)
    assert float(end["roll"]) == pytest.approx(theta, rel=1e-6)
    # (the slosh transient has decayed to ~1e-7 of the load transfer after 3 km)
    assert float(end["force_right"]) - W / 2 == pytest.approx(f_r - W / 2, rel=1e-6)
    # the liquid's lateral force acts through the tank axis: the load transfer equals
    # a m (c + L) + a m_B h_c + g (...) -- the paper's pendulum is exact quasi-statically
    assert float(end["force_right"] + end["force_left"]) == pytest.approx(W, rel=1e-12)
    start = res.isel(station=0)
    assert float(start["force_right"]) == pytest.approx(W / 2, rel=1e-12)
    assert float(start["force_left"]) == pytest.approx(W / 2, rel=1e-12)


def test_cant_balances_the_curve():
    """At the balance speed (v^2 kappa = g u / e) the car stays at rest in the curve when the
    cant does not roll it (the paper's assumption); with the roll (the default) the ramp
    rolls the track plane and the car answers, but only while the ramp lasts and after."""
    radius, cant = 500.0, 0.1
    e = P0["contact_arm"]
    v = np.sqrt(G * cant / e * radius)
    station = np.arange(0, 1000.5, 0.5)
    kappa = np.interp(station, [0, 100, 300, 1000], [0, 0, 1 / radius, 1 / radius])
    u = np.interp(station, [0, 100, 300, 1000], [0, 0, cant, cant])
    res = simulate((station, kappa, u), {}, speed_kmh=v * 3.6, ds=0.5, cant_roll=False)
    assert np.max(np.abs(res["lateral_acceleration"].values)) < 1e-12
    W = float(res["total_weight"])
    assert np.max(np.abs(res["force_right"].values - W / 2)) < 1e-6 * W
    rolled = simulate((station, kappa, u), {}, speed_kmh=v * 3.6, ds=0.5)
    before = rolled["force_right"].values[station < 100.0]
    assert np.max(np.abs(before - W / 2)) < 1e-6 * W  # at rest until the ramp begins
    assert np.max(np.abs(rolled["force_right"].values - W / 2)) > 1e-3 * W


# --- free response (paper Figure 3) ------------------------------------------------------


def _energy(params, fr):
    p, *_ = prepare(params, 1.0)
    M, C, K, E, *_ = dynamics.second_order(p, "sloshing")
    q = np.stack([fr["slosh"].values, fr["roll"].values], axis=-1)
    qd = np.gradient(q, fr["time"].values, axis=-2)
    return 0.5 * np.einsum("...ti,...ij,...tj->...t", qd, M, qd) + 0.5 * np.einsum(
        "...ti,...ij,...tj->...t", q, K, q
    )


def test_free_response_amplitudes_and_decay():
    damping = np.array([1000.0, 3000.0, 5000.0])
    fr = free_response({"liquid_damping": damping}, initial_slosh_rate=0.1, duration=60.0, dt=2e-3)
    slosh = np.abs(fr["slosh"]).max("time").values
    roll = np.abs(fr["roll"]).max("time").values
    # roll is a small fraction of slosh (the paper: "around one tenth")
    assert np.all(roll / slosh > 0.03) and np.all(roll / slosh < 0.15)
    # slosh amplitude of an undamped pendulum: phi' / omega; damping only lowers it
    E = _energy({"liquid_damping": damping}, fr)
    E = E[:, 5:-5]
    # energy decays (sampled at the peaks of a one-period window it never rises)
    period = 1 / 0.557
    n = int(period / 2e-3)
    env = np.array([E[:, i : i + n].max(axis=1) for i in range(0, E.shape[1] - n, n)]).T
    assert np.all(np.diff(env, axis=1) < 0)
    # heavier damping decays faster
    assert env[0, -1] > env[1, -1] > env[2, -1]


def test_frozen_free_response_keeps_liquid_locked():
    fr = free_response({}, cargo="frozen", initial_slosh_rate=0.1, duration=2.0, dt=1e-3)
    assert np.allclose(fr["slosh"].values, -fr["roll"].values)


# --- references, batching, stability ------------------------------------------------------


def test_damped_tends_to_frozen(monkeypatch):
    """As the damping grows the pendulum locks to the tank: the 'damped' cargo tends to a
    rigid liquid concentrated at the pendulum, i.e. the frozen cargo without the liquid's
    own inertia about its centroid (which the pendulum model does not carry)."""
    import railslosh.vehicle.parameters as vp

    station, kappa, *_ = ramp_track()
    # frozen without the centroidal inertia: J such that rho L J = m r_d^2 (paper pendulum)
    monkeypatch.setattr(
        vp, "segment_polar_moment", lambda f, r: vp.centroid_distance(f, r) ** 2 * np.pi * r**2 * f
    )
    frozen = simulate((station, kappa), {}, speed_kmh=70, cargo="frozen", ds=0.5)[
        "force_right"
    ].values
    monkeypatch.undo()
    errs = []
    # the damper only slows the liquid (time constant c / (m g r_d), 0.7 s at 2e5), so the
    # 'damped' cargo still shifts quasi-statically; it locks only as c -> infinity
    for c_ref in (2e5, 2e7, 2e9):
        damped = simulate(
            (station, kappa), {"damped_liquid_damping": c_ref}, speed_kmh=70, cargo="damped", ds=0.5
        )["force_right"].values
        errs.append(np.max(np.abs(damped - frozen)))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-3 * np.max(np.abs(frozen - frozen[0]))
    # the centroidal inertia changes the dynamics only: the same quasi-static force
    real = prepare({}, 70.0, "frozen")[3]
    monkeypatch.setattr(
        vp, "segment_polar_moment", lambda f, r: vp.centroid_distance(f, r) ** 2 * np.pi * r**2 * f
    )
    bare = prepare({}, 70.0, "frozen")[3]
    assert real.M[0, 0, 0] - bare.M[0, 0, 0] == pytest.approx(33.6e3, rel=2e-3)
    static = [
        (s.Cz[:, 0] * dynamics.equilibrium(s, 1.0)).sum(-1) + s.Dz[:, 0, 0] for s in (real, bare)
    ]
    np.testing.assert_allclose(static[0], static[1], rtol=1e-12)


def test_batch_equals_loop_of_single_runs():
    station, kappa, *_ = ramp_track()
    fills = np.array([0.3, 0.5, 0.8])
    speeds = np.array([30.0, 50.0, 70.0])
    batch = simulate((station, kappa), {"fill_level": fills}, speed_kmh=speeds, ds=0.5)
    for i in range(3):
        one = simulate((station, kappa), {"fill_level": fills[i]}, speed_kmh=speeds[i], ds=0.5)
        for name in ("force_right", "roll", "slosh"):
            a, b = batch[name].isel(run=i).values, one[name].values
            assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))


def test_unstable_parameters_single_raises_batch_marks():
    station, kappa, *_ = ramp_track()
    with pytest.raises(ParameterError, match="unstable"):
        simulate((station, kappa), {"spring_stiffness": 1e5}, speed_kmh=50, ds=0.5)
    res = simulate(
        (station, kappa), {"spring_stiffness": np.array([5e6, 1e5])}, speed_kmh=50, ds=0.5
    )
    assert res["stable"].values.tolist() == [True, False]
    assert np.all(np.isnan(res["force_right"].isel(run=1)))
    assert np.all(np.isfinite(res["force_right"].isel(run=0)))


def test_modes_table1():
    m = natural_modes({})
    f = m["undamped_frequency"].values
    # the slosh mode sits below the pendulum's own sqrt(g/r_d)/(2 pi) (the roll couples in)
    r_d = 4 * P0["tank_radius"] / (3 * np.pi)
    f_pend = np.sqrt(G / r_d) / (2 * np.pi)
    assert 0.5 * f_pend < f[0] < f_pend
    # frozen: one roll mode, sqrt(K_f / M_f)
    mf = natural_modes({}, cargo="frozen")
    m_l = P0["liquid_density"] * P0["tank_capacity"] * 0.5
    # the rigid liquid's own inertia about its centroid: a half disc of the tank's length,
    # rho L pi r^4 / 4 about the axis, less m r_d^2 (parallel axes): 33.6e3 kg m^2
    r = P0["tank_radius"]
    length = P0["tank_capacity"] / (np.pi * r**2)
    I_c = P0["liquid_density"] * length * np.pi * r**4 / 4 - m_l * r_d**2
    assert I_c == pytest.approx(33.6e3, rel=2e-3)
    Mf = P0["roll_inertia"] + m_l * (P0["tank_centre_height"] - r_d) ** 2 + I_c
    Kf = 2e7 - G * (P0["sprung_mass"] * P0["roll_arm"] + m_l * (P0["tank_centre_height"] - r_d))
    assert float(mf["undamped_frequency"][0]) == pytest.approx(
        np.sqrt(Kf / Mf) / (2 * np.pi), rel=1e-9
    )
    assert float(mf["undamped_frequency"][0]) == pytest.approx(1.59, abs=0.01)


def test_numba_and_numpy_stream_agree():
    station, kappa, *_ = ramp_track()
    p, v_kmh, n, system = prepare({"fill_level": np.array([0.4, 0.6])}, np.array([40.0, 70.0]))
    v = v_kmh / 3.6
    disc = dynamics.discretise(system, 0.5 / v)
    x0 = dynamics.equilibrium(system, 0.0)
    bins_of_step = (np.arange(station.size) // 20).astype(np.int64)
    nb = int(bins_of_step.max()) + 1
    exc = excitation.build(SimpleNamespace(curvature=kappa, cant=np.zeros_like(kappa)), p, v)
    args = (system, disc, x0, exc, np.array([3.3, 4.0]), 1.0, bins_of_step, nb)
    out_np = engine.stream(*args, backend="numpy")
    out_nb = engine.stream(*args, backend="numba")
    for a, b in zip(out_np, out_nb, strict=True):
        assert np.allclose(a, b, rtol=1e-12, atol=0)
