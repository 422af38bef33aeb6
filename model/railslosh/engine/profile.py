"""The engine at a variable speed profile v(s): a uniform time step per run (docs/engine.md,
"Variable speed").

A run's profile gives its speeds v_j (m/s) at the track's stations, with v^2 linear in s
between stations (constant acceleration a_j = (v_j+1^2 - v_j^2) / (2 ds) on interval j, what a
running-time calculation with constant traction and braking gives).  Interval j takes
tau_j = 2 ds / (v_j + v_j+1); the running time is T = sum tau_j.  The run is solved on the
uniform time grid t_k = k dt, k = 0 .. n_steps, with n_steps = ceil(T v_max / ds) and
dt = T / n_steps (<= ds / v_max: no step covers more than ds of track, and the last sample
is the end of the line).  Inside interval j, at tau = t - t_j,

    v = v_j + a_j tau,   s = s_j + v_j tau + a_j tau^2 / 2,   v' = a_j,

closed form.  The system keeps one Phi, G0, G1 per run (``dynamics.discretise`` with dt), so
the recursion is the constant-speed one; the inputs are the signals at s(t_k) and the speed
terms at v(t_k), v'(t_k) (:class:`railslosh.excitation.ProfileExcitation`).

The damage at the rail, the integral of F^n ds, is the sum over the time samples of F_k^n
times the stretch of track the sample stands for, [(s_k-1 + s_k) / 2, (s_k + s_k+1) / 2] (half
a station beyond the ends), split between the station cells [s_j - ds/2, s_j + ds/2) it
overlaps (at most two), in station units; each cell's share goes into its station's bin of the
segment plan.  At constant speed every sample is a station with weight 1: the constant-speed
sums.  Force extremes are over the time samples.

Both backends: the compiled kernel (:mod:`railslosh.engine.kernels_profile`) and the numpy
reference below, which does the same operations in the same order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railslosh.engine.profile_constants import (
    KINK_FLOOR,
    KINK_FLOOR_SMOOTH,
    KINK_REL,
    KINK_REL_SMOOTH,
    KINK_TOL,
)
from railslosh.errors import ParameterError


@dataclass(frozen=True)
class ProfileGrid:
    """The time grids of N runs at speed profiles ``speed`` (N, K) m/s on stations ds apart."""

    speed: np.ndarray  # (N, K) m/s
    ds: float
    running_time: np.ndarray  # (N,) s
    n_steps: np.ndarray  # (N,) int64: time steps (samples: n_steps + 1)
    dt: np.ndarray  # (N,) s

    @property
    def n_runs(self) -> int:
        return self.speed.shape[0]

    @property
    def mean_speed(self) -> np.ndarray:
        """(N,) m/s: the line's length over the running time."""
        return (self.speed.shape[1] - 1) * self.ds / self.running_time

    @property
    def peak_speed(self) -> np.ndarray:
        return self.speed.max(axis=1)

    def take(self, idx) -> ProfileGrid:
        return ProfileGrid(
            self.speed[idx], self.ds, self.running_time[idx], self.n_steps[idx], self.dt[idx]
        )


def check_profile(speed_profile, n_stations: int, n_runs: int | None) -> np.ndarray:
    """The profile as (N, K) float m/s (a (K,) profile for every run), checked: finite, >= 0,
    one value per station, no two consecutive zeros (a train that does not move), not all
    zero.  ParameterError naming what is wrong."""
    v = np.asarray(speed_profile, dtype=float)
    if v.ndim not in (1, 2) or v.shape[-1] != n_stations:
        raise ParameterError(
            f"speed_profile must be (n_runs, n_stations) or (n_stations,) with n_stations = "
            f"{n_stations} (one speed in m/s per station of the track), got shape {v.shape}"
        )
    if v.ndim == 2 and n_runs is not None and v.shape[0] != n_runs:
        raise ParameterError(
            f"speed_profile has {v.shape[0]} rows but the parameters have {n_runs} runs"
        )
    if v.ndim == 2 and v.shape[0] < 1:
        raise ParameterError("speed_profile has no rows")
    bad = ~np.isfinite(v) | (v < 0)
    if bad.any():
        i = np.unravel_index(np.flatnonzero(bad)[0], v.shape)
        raise ParameterError(
            f"speed_profile must be finite and >= 0 m/s, got {v[i]:g} at "
            + (f"run {i[0]}, station index {i[1]}" if v.ndim == 2 else f"station index {i[0]}")
        )
    v2 = np.atleast_2d(v)
    still = (v2[:, 1:] == 0) & (v2[:, :-1] == 0)
    if still.any():
        r, k = np.argwhere(still)[0]
        raise ParameterError(
            f"speed_profile is 0 m/s at two consecutive stations (run {r}, station indices "
            f"{k} and {k + 1}): the train would stand still; 0 is allowed only at isolated "
            "stations (a start from rest or a stop)"
        )
    return v


def grid(speed: np.ndarray, ds: float) -> ProfileGrid:
    """The time grids of the profiles (N, K) (checked by :func:`check_profile`)."""
    v = np.ascontiguousarray(np.atleast_2d(speed), dtype=float)
    dur = 2.0 * ds / (v[:, :-1] + v[:, 1:])
    T = np.cumsum(dur, axis=1)[:, -1]  # sequential, as the kernels accumulate it
    # (1 - 1e-12: a profile within rounding of constant keeps one step per station, its
    # samples on the stations; a step may then exceed ds / v_max by 1e-12 of itself)
    n_steps = np.ceil(T * v.max(axis=1) / ds * (1.0 - 1e-12)).astype(np.int64)
    n_steps = np.maximum(n_steps, 1)
    return ProfileGrid(v, float(ds), T, n_steps, T / n_steps)


def cells(m_lo, m_hi, n_stations):
    """The station cells of the stretch [m_lo, m_hi] (station units, length <= 1): (j_lo,
    w_lo, j_hi, w_hi), the share w of each (j_hi = j_lo + 1, w_hi 0 if it lies in one)."""
    j_lo = np.clip(np.floor(m_lo + 0.5).astype(np.int64), 0, n_stations - 1)
    edge = j_lo + 0.5
    w_lo = np.minimum(m_hi, edge) - m_lo
    w_hi = np.maximum(m_hi - edge, 0.0)
    j_hi = np.minimum(j_lo + 1, n_stations - 1)
    return j_lo, w_lo, j_hi, w_hi


class Kinematics:
    """s(t_k), v(t_k), v'(t_k) of N runs, step by step (the kernel's algorithm, in numpy)."""

    def __init__(self, g: ProfileGrid):
        self.g = g
        v = g.speed
        n = v.shape[0]
        self.r = np.arange(n)
        self.j = np.zeros(n, dtype=np.int64)
        self.ta = np.zeros(n)
        self.tb = 2.0 * g.ds / (v[:, 0] + v[:, 1])
        #: the station crossings of the last step: [(mask, theta, station index)], theta the
        #: crossing's fraction of the step from t_k-1
        self.crossings = []

    def at(self, k: int):
        """(sigma, v, v') (N,) at step k (sigma: fractional station index)."""
        g, v, r = self.g, self.g.speed, self.r
        K = v.shape[1]
        t = k * g.dt
        self.crossings = []
        for _ in range(2):  # dt <= the shortest interval: at most one a step (two: rounding)
            adv = (t > self.tb) & (self.j < K - 2)
            if adv.any():
                self.crossings.append((adv, (self.tb - (k - 1) * g.dt) / g.dt, self.j + 1))
            self.j = self.j + adv
            jn = np.minimum(self.j + 1, K - 1)
            self.ta = np.where(adv, self.tb, self.ta)
            self.tb = np.where(adv, self.ta + 2.0 * g.ds / (v[r, self.j] + v[r, jn]), self.tb)
        j = self.j
        va, vb = v[r, j], v[r, j + 1]
        acc = (vb * vb - va * va) / (2.0 * g.ds)
        tau = np.minimum(np.maximum(t - self.ta, 0.0), self.tb - self.ta)
        vel = np.maximum(va + acc * tau, 0.0)
        sigma = np.minimum(j + (va * tau + 0.5 * acc * tau * tau) / g.ds, j + 1.0)
        return sigma, vel, acc


#: degree of the Chebyshev series of the kink correction R(theta) (measured: its last
#: coefficient is below 1e-14 of the largest for |lambda| dt <= 4, tests/engine)
KINK_DEGREE = 20


def kink_coefficients(A, B, dt, G1, Ti=None, degree: int = KINK_DEGREE) -> np.ndarray:
    """Chebyshev coefficients (degree + 1, n, m, N) in x = 2 theta - 1 of the kink correction

        R(theta) = Q2(h) - h G1,   h = (1 - theta) dt,   Q2(h) = int_0^h e^{A s} (h - s) ds B,

    the exact response at t_k+1 of an input whose rate jumps by 1 at t_k + theta dt, less what
    the first-order hold of its samples gives (R(0) = R(1) = 0); in observer coordinates
    with ``Ti`` (n, n, N).  From exact matrix exponentials at the Chebyshev nodes."""
    from railslosh.dynamics.expm import expm

    n, ns, _ = A.shape
    m = B.shape[-1]
    d = int(degree)
    i = np.arange(d + 1)
    x = np.cos(np.pi * (i + 0.5) / (d + 1))  # nodes in [-1, 1]
    theta = 0.5 * (1.0 + x)
    h = (1.0 - theta)[:, None] * dt[None, :]  # (d + 1, N)
    aug = np.zeros((d + 1, n, ns + 2 * m, ns + 2 * m))
    aug[:, :, :ns, :ns] = A
    aug[:, :, :ns, ns : ns + m] = B
    aug[:, :, ns + np.arange(m), ns + m + np.arange(m)] = 1.0
    ex = expm((aug * h[:, :, None, None]).reshape(-1, ns + 2 * m, ns + 2 * m))
    Q2 = ex.reshape(d + 1, n, ns + 2 * m, ns + 2 * m)[:, :, :ns, ns + m :]  # Gamma1(h)
    R = Q2 - h[:, :, None, None] * G1[None]  # (d + 1, N, ns, m)
    if Ti is not None:
        R = np.einsum("ikn,qnkm->qnim", Ti, R)
    k = np.arange(d + 1)
    cosk = np.cos(np.pi * k[:, None] * (i[None, :] + 0.5) / (d + 1))  # (k, node)
    c = 2.0 / (d + 1) * np.einsum("kq,qnim->kimn", cosk, R)
    c[0] *= 0.5
    return np.ascontiguousarray(c)


def chebyshev(c: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The series c (d + 1, n, m, N) at theta (N,) by Clenshaw's recurrence: (n, m, N)."""
    x2 = 2.0 * (2.0 * theta - 1.0)
    b1 = np.zeros(c.shape[1:])
    b2 = np.zeros(c.shape[1:])
    for q in range(c.shape[0] - 1, 0, -1):
        b1, b2 = x2 * b1 - b2 + c[q], b1
    return 0.5 * x2 * b1 - b2 + c[0]


def kinked_stations(pexc, ds, rel: float | None = None, floor: float | None = None) -> np.ndarray:
    """(K,) bool: the stations where a linear signal that drives an input has a genuine kink:
    its slope jumps by more than ``rel`` of the larger of the slopes either side AND by more
    than ``floor`` of the signal's largest slope (docs/engine.md, "The kink criterion").
    By default (None) every slope change above rounding (``KINK_REL``, ``KINK_FLOOR``: exact
    for a piecewise-linear input, a design track's), or for the samples of a smooth function
    (``pexc.smooth``: a curvature estimated from plan-view points) only the genuine kinks
    (``KINK_REL_SMOOTH``, ``KINK_FLOOR_SMOOTH``): the O(ds) slope changes of a smooth signal
    fail the first test."""
    smooth = bool(getattr(pexc, "smooth", False))
    if rel is None:
        rel = KINK_REL_SMOOTH if smooth else KINK_REL
    if floor is None:
        floor = KINK_FLOOR_SMOOTH if smooth else KINK_FLOOR
    S = pexc.signals
    K = S.shape[1]
    out = np.zeros(K, dtype=bool)
    used = np.unique(pexc.entries()[1])
    for c in used:
        if pexc.mode[c] != 0:
            continue
        d = np.diff(S[c]) / ds
        jump = np.abs(np.diff(d))
        local = np.maximum(np.abs(d[:-1]), np.abs(d[1:]))
        out[1:-1] |= (jump > rel * local) & (jump > floor * max(np.abs(d).max(), 1e-300))
    return out


def kinked_stations_all(pexc, ds) -> np.ndarray:
    """Every slope change above rounding (the criterion before issue 22's cost work)."""
    return kinked_stations(pexc, ds, rel=0.0, floor=KINK_TOL)


def accel_changes(a_lo, a_hi):
    return np.abs(a_hi - a_lo) > KINK_TOL * (np.abs(a_lo) + np.abs(a_hi))


def rate_jumps(pexc, J, v, a_lo, a_hi, ds) -> np.ndarray:
    """The jumps (m, N) of du/dt of the inputs where the car crosses station J (N,) at speed
    v, its acceleration going from a_lo to a_hi: the kinks of the linear signals (their
    slope) and of the speed terms v, v^2 (v' steps; a v' term itself steps, which is not a
    kink: left out).  Signals read by interval (slopes) feed output-only inputs (psi'),
    whose kinks the state does not see."""
    S = pexc.signals
    K = S.shape[1]
    Jm, Jp = np.maximum(J - 1, 0), np.minimum(J + 1, K - 1)
    da = a_hi - a_lo
    jump_w = (0.0, da, 2.0 * v * da, 0.0)
    w_lo = (1.0, v, v * v, a_lo)
    w_hi = (1.0, v, v * v, a_hi)
    out = np.zeros((pexc.terms.shape[1], np.size(v)))
    for q, c, p, tv in zip(*pexc.entries(), strict=True):
        if pexc.mode[c] != 0:
            continue
        sJ = S[c, J]
        d_lo = (sJ - S[c, Jm]) / ds
        d_hi = (S[c, Jp] - sJ) / ds
        out[q] = tv * (jump_w[p] * sJ + v * (w_hi[p] * d_hi - w_lo[p] * d_lo)) + out[q]
    return out


def kink_correction(kin, pexc, Rc, kinked) -> np.ndarray | None:
    """The correction (n, N) of the state at t_k for the crossings of the last step of
    ``kin`` (None if none) at the ``kinked`` stations (K,) or where the acceleration
    changes."""
    g = kin.g
    v, r = g.speed, kin.r
    K = v.shape[1]
    out = None
    for mask, theta, J in kin.crossings:
        Jc = np.minimum(J, K - 1)
        a_lo = (v[r, Jc] * v[r, Jc] - v[r, Jc - 1] ** 2) / (2.0 * g.ds)
        Jn = np.minimum(Jc + 1, K - 1)
        a_hi = (v[r, Jn] ** 2 - v[r, Jc] * v[r, Jc]) / (2.0 * g.ds)
        mask = mask & (kinked[Jc] | accel_changes(a_lo, a_hi))
        if not mask.any():
            continue
        du = rate_jumps(pexc, Jc, v[r, Jc], a_lo, a_hi, g.ds)  # (m, N)
        R = chebyshev(Rc, np.clip(theta, 0.0, 1.0))  # (n, m, N)
        dx = np.einsum("imn,mn->in", R, du)
        dx = np.where(mask[None, :], dx, 0.0)
        out = dx if out is None else out + dx
    return out


def coefficients(system, disc, x0, pexc, g: ProfileGrid, exponent, scale) -> dict:
    """:func:`railslosh.engine.stream.stream_coefficients` with the inputs at t = 0 of the
    profiles."""
    from railslosh.engine.stream import stream_coefficients

    sigma, vel, acc = Kinematics(g).at(0)
    u0 = pexc.at(sigma, vel, acc)

    class _At0:
        gains = np.zeros((x0.shape[0], 1, 1))

        @staticmethod
        def at(k):
            return u0

    co = stream_coefficients(system, disc, x0, _At0, exponent, scale)
    co.pop("gains")
    co["kink"] = kink_coefficients(system.A, system.B, disc.dt, disc.G1, co["Ti"])
    if pexc.feed_terms is not None:  # the feedthrough of psi'': an output-only input
        n = x0.shape[0]
        co["Dt"] = np.concatenate([co["Dt"], pexc.feed_gain[None, :]])
        co["h"] = np.concatenate([co["h"], np.zeros((co["h"].shape[0], 1, n))], axis=1)
        k = co["kink"]
        co["kink"] = np.concatenate([k, np.zeros((*k.shape[:2], 1, n))], axis=2)
    ext = extended(pexc)
    co["terms"] = np.ascontiguousarray(ext.terms)
    co["t_q"], co["t_c"], co["t_p"], co["t_val"] = ext.entries()
    co["kinked"] = kinked_stations(ext, g.ds)
    co["kink"] = np.ascontiguousarray(co["kink"])
    return co


def extended(pexc):
    """The profile excitation with the feedthrough of psi'' as one more (output-only) input."""
    if pexc.feed_terms is None:
        return pexc
    from dataclasses import replace

    from railslosh.excitation import FEEDTHROUGH

    terms = np.concatenate([pexc.terms, pexc.feed_terms[:, None]], axis=1)
    return replace(pexc, inputs=(*pexc.inputs, FEEDTHROUGH), terms=terms, feed_terms=None)


def _stream_numpy(co, pexc, g: ProfileGrid, bin_of_step, n_bins, keep=False):
    """The profile recursion in numpy: bins (N, 2, n_bins) of w max(F, 0)^n (unscaled), fmax,
    fmin (N, 2); ``keep``: also the outputs on the time grid, (forces (N, S), sigma (N, S),
    v (N, S)) with S = max n_steps + 1 (NaN past a run's end)."""
    from railslosh.engine.power import pow_numpy
    from railslosh.engine.stream import observer_step

    y = co["y0"].copy()
    ns, n = y.shape
    K = pexc.signals.shape[1]
    bins = np.zeros((n, 2, n_bins))
    mx = np.full(n, -np.inf)
    mn = np.full(n, np.inf)
    P, h, Dt, half, W = co["P"], co["h"], co["Dt"], co["half"], co["W"]
    e, ah, al = co["n"], co["ah"], co["al"]
    m = Dt.shape[0]
    kin = Kinematics(g)
    pexc = extended(pexc)
    S = int(g.n_steps.max()) + 1
    out = [np.full((n, S), np.nan) for _ in range(3)] if keep else None
    s_prev = np.zeros(n)
    s_pp = np.zeros(n)
    pend = np.zeros((2, n))
    rows = np.arange(n)

    def add(pw, m_lo, m_hi, live):
        j_lo, w_lo, j_hi, w_hi = cells(m_lo, m_hi, K)
        for jj, w in ((j_lo, w_lo), (j_hi, w_hi)):
            b = bin_of_step[jj]
            ok = live & (b >= 0)
            for rail in range(2):
                np.add.at(bins, (rows[ok], rail, b[ok]), w[ok] * pw[rail, ok])

    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(S):
            live = k <= g.n_steps
            sigma, vel, acc = kin.at(k)
            dy = kink_correction(kin, pexc, co["kink"], co["kinked"])
            if dy is not None:
                y = np.where(live, y + dy, y)
            if k >= 1:  # sample k - 1 now has its stretch of track
                m_lo = s_prev - 0.5 if k == 1 else 0.5 * (s_pp + s_prev)
                # (a run whose last sample was k - 1 has it added already: not live)
                add(pend, m_lo, 0.5 * (s_prev + sigma), live)
            u = pexc.at(sigma, vel, acc).T  # (m, N)
            fr = Dt[0] * u[0] + half
            for j in range(1, m):
                fr = Dt[j] * u[j] + fr
            fr = fr + y[0]
            mx = np.where(live, np.maximum(mx, fr), mx)
            mn = np.where(live, np.minimum(mn, fr), mn)
            if keep:
                for a, val in zip(out, (fr, sigma, vel), strict=True):
                    a[live, k] = val[live]
            fl = W - fr
            pend = np.stack(
                [
                    pow_numpy(np.where(fr > 0.0, fr, 0.0), e, ah, al),
                    pow_numpy(np.where(fl > 0.0, fl, 0.0), e, ah, al),
                ]
            )
            last = k == g.n_steps
            if last.any():  # the last sample: half a station beyond the end
                m_lo = sigma - 0.5 if k == 0 else 0.5 * (s_prev + sigma)
                add(pend, m_lo, sigma + 0.5, last)
            y = np.where(live, observer_step(P, h, y, u), y)
            s_pp, s_prev = s_prev, sigma
    fmax = np.stack([mx, W - mn], axis=1)
    fmin = np.stack([mn, W - mx], axis=1)
    if keep:
        return bins, fmax, fmin, out
    return bins, fmax, fmin


def stream_profile(
    system,
    disc,
    x0,
    pexc,
    g: ProfileGrid,
    exponent,
    scale,
    bin_of_step,
    n_bins,
    *,
    backend: str = "auto",
    targets=None,
    n_out: int | None = None,
):
    """:func:`railslosh.engine.stream.stream` at the speed profiles of ``g``: (bins or their
    sums into ``targets``, fmax, fmin) (docs/engine.md, "Variable speed").  The compiled
    kernel for 2 or 4 states, the numpy reference otherwise or with ``backend="numpy"``."""
    from railslosh.engine.backend import use_numba
    from railslosh.engine.stream import sum_into_targets

    numba = use_numba(backend)
    bos = np.ascontiguousarray(bin_of_step, dtype=np.int64)
    co = coefficients(system, disc, x0, pexc, g, exponent, scale)
    if numba and co["y0"].shape[0] in (2, 4):
        from railslosh.engine import kernels_profile

        bins, fmax, fmin = kernels_profile.stream(co, pexc, g, bos, int(n_bins), targets, n_out)
    else:
        bins, fmax, fmin = _stream_numpy(co, pexc, g, bos, int(n_bins))
        if targets is not None:
            bins = sum_into_targets(bins, targets, n_out)
    sc = co["sc"]
    if np.any(sc != 1.0):
        bins *= (sc ** co["n"])[:, None, None]
    bad = ~(np.isfinite(fmax).all(axis=1) & np.isfinite(fmin).all(axis=1))
    if bad.any():
        bins[bad] = np.nan
        fmax[bad] = np.nan
        fmin[bad] = np.nan
    return bins, fmax, fmin


def history_profile(system, disc, x0, pexc, g: ProfileGrid) -> dict:
    """Every output on each run's time grid (the reference path of ``simulate``, the
    operations of :func:`railslosh.engine.history.history`): a dict of (N, S) arrays
    ``force_right``, ``roll``, ``slosh``, ``lateral_acceleration``, ``station`` s(t_k) (m),
    ``speed`` v(t_k) (m/s) and ``time`` t_k (s); S = max n_steps + 1, NaN past a run's end."""
    from railslosh.engine.history import _times
    from railslosh.memory import check_fits

    n = system.n_runs
    S = int(g.n_steps.max()) + 1
    check_fits(
        8.0 * n * S * 8,
        f"a full history of {n} runs x {S} time steps",
        "use damage_batch (streaming) for large batches",
    )
    x = np.asarray(x0, dtype=float).copy()
    Phi, G0, G1 = disc.Phi, disc.G0, disc.G1
    Cz, Dz, z0 = system.Cz, system.Dz, system.z0
    kin = Kinematics(g)
    out = {k: np.full((n, S), np.nan) for k in ("force_right", "roll", "slosh")}
    out.update({k: np.full((n, S), np.nan) for k in ("lateral_acceleration", "station", "speed")})
    a_col = pexc.inputs.index("lateral_acceleration")
    Rc = kink_coefficients(system.A, system.B, disc.dt, G1)
    ext = extended(pexc)  # with the feedthrough of psi'' as input m, where there is one
    kinked = kinked_stations(pexc, g.ds)
    mi = system.n_inputs
    state = kin.at(0)
    u_next = ext.at(*state)

    for k in range(S):
        live = k <= g.n_steps
        sigma, vel, _ = state
        u_all = u_next
        u = u_all[:, :mi]
        z = np.einsum("noj,nj->no", Cz, x) + _times(Dz, u) + z0
        if u_all.shape[1] > mi:
            z[:, 0] = pexc.feed_gain * u_all[:, mi] + z[:, 0]
        for i, name in enumerate(("force_right", "roll", "slosh")):
            out[name][live, k] = z[live, i]
        out["lateral_acceleration"][live, k] = u[live, a_col]
        out["station"][live, k] = sigma[live] * g.ds
        out["speed"][live, k] = vel[live]
        if k + 1 < S:
            state = kin.at(k + 1)
            u_next = ext.at(*state)
            xn = np.einsum("nij,nj->ni", Phi, x) + _times(G0, u) + _times(G1, u_next[:, :mi])
            dx = kink_correction(kin, pexc, Rc, kinked)
            if dx is not None:
                xn = xn + dx.T
            x = np.where(live[:, None], xn, x)
    out["time"] = np.where(np.arange(S)[None, :] <= g.n_steps[:, None], 1.0, np.nan) * (
        np.arange(S)[None, :] * g.dt[:, None]
    )
    return out
