"""Compiled (numba) kernel of :func:`railslosh.engine.profile.stream_profile`: the streaming
recursion at a variable speed profile, on each run's own uniform time grid.

Per-run signals break the shared-signal structure of :mod:`railslosh.engine.kernels` (all
lanes at one station): here every lane of a block is at its own station s_i(t_k).  Layout:
runs in blocks of ``BLOCK`` lanes, time steps the outer loop, lanes the inner loops, blocks in
parallel (``prange``, one block at a time).  Per step, four lane loops:

1. the kinematics (interval index, s, v, v' in closed form from the profile: nothing of
   N x steps is stored) and the signals at s (gathers: each lane reads its own station);
2. the inputs sum_c (T0 + T1 v + T2 v^2 + T3 v') s_c, the force, extremes and the state
   update in observer form (the operations of the numpy reference, in its order);
3. the two powers max(F, 0)^n, max(W - F, 0)^n (the engine's branch-free power,
   :func:`railslosh.engine.kernels._pow`, vectorised);
4. the previous sample's stretch of track split between its (at most two) station cells and
   added to their bins in the thread's scratch (a scatter), summed into the segments at the
   block's end (:func:`railslosh.engine.kernels._reduce`).

numba's cache keys on this file only: ``DEPENDS`` is the hash of the files it inlines
(``INLINES``, :mod:`railslosh.engine.sources`).
"""

from __future__ import annotations

import numba
import numpy as np

from railslosh.engine.kernels import _pow, _reduce, check_targets, zeros_faulted
from railslosh.engine.llvm import _prefer_wide_vectors
from railslosh.engine.profile_constants import KINK_TOL
from railslosh.engine.sources import cache_ok, digest

INLINES = ("kernels.py", "lanes.py", "llvm.py", "constants.py", "isa.py", "profile_constants.py")
DEPENDS = "61cb31c52c0d24db"
_CACHE = cache_ok(__name__, INLINES, DEPENDS)
BLOCK = 64
B = BLOCK


def depends() -> str:
    """sha256 of the sources the kernel inlines (``INLINES``)."""
    return digest(INLINES)


@numba.njit(inline="always", error_model="numpy")
def _add(bins, l, bos, jc, w, pr, pl):  # noqa: E741 (lane)
    b = bos[jc]
    if b >= 0 and w > 0.0:
        bins[l, 0, b] += w * pr
        bins[l, 1, b] += w * pl


@numba.njit(inline="always", error_model="numpy")
def _stretch(bins, l, bos, K, m_lo, m_hi, pr, pl):  # noqa: E741 (lane)
    """Add w pr, w pl to the cells of [m_lo, m_hi] (station units, length <= 1)."""
    j_lo = int(np.floor(m_lo + 0.5))
    j_lo = 0 if j_lo < 0 else j_lo
    j_lo = K - 1 if j_lo > K - 1 else j_lo
    edge = j_lo + 0.5
    w_lo = (m_hi if m_hi < edge else edge) - m_lo
    w_hi = m_hi - edge
    _add(bins, l, bos, j_lo, w_lo, pr, pl)
    if w_hi > 0.0 and j_lo + 1 < K:
        _add(bins, l, bos, j_lo + 1, w_hi, pr, pl)


@numba.njit(error_model="numpy")
def _kink(y, l, r, J, theta, speed, ds, sig, mode, tq, tc, tp, tval, kinked, Rc, du):  # noqa: E741
    """y[:, l] += R(theta) du: the kink correction of lane l's crossing of station J at the
    fraction theta of the step (:func:`railslosh.engine.profile.kink_correction`, its
    operations), where a signal has a kink at J or the acceleration changes."""
    K = sig.shape[1]
    ns = y.shape[0]
    J = K - 1 if J > K - 1 else J
    Jm = J - 1 if J >= 1 else 0
    Jp = J + 1 if J + 1 < K else K - 1
    v = speed[r, J]
    a_lo = (v * v - speed[r, J - 1] ** 2) / (2.0 * ds)
    a_hi = (speed[r, Jp] ** 2 - v * v) / (2.0 * ds)
    da = a_hi - a_lo
    if not kinked[J] and not abs(da) > KINK_TOL * (abs(a_lo) + abs(a_hi)):
        return
    theta = 0.0 if theta < 0.0 else theta
    theta = 1.0 if theta > 1.0 else theta
    x2 = 2.0 * (2.0 * theta - 1.0)
    m = Rc.shape[3]
    for q in range(m):
        du[q] = 0.0
    for e in range(tq.shape[0]):
        c = tc[e]
        if mode[c] != 0:
            continue
        p = tp[e]
        sJ = sig[c, J]
        d_lo = (sJ - sig[c, Jm]) / ds
        d_hi = (sig[c, Jp] - sJ) / ds
        if p == 0:
            jw, wl, wh = 0.0, 1.0, 1.0
        elif p == 1:
            jw, wl, wh = da, v, v
        elif p == 2:
            jw, wl, wh = 2.0 * v * da, v * v, v * v
        else:
            jw, wl, wh = 0.0, a_lo, a_hi
        q = tq[e]
        du[q] = tval[e, r] * (jw * sJ + v * (wh * d_hi - wl * d_lo)) + du[q]
    # one Clenshaw recurrence for the state's rows of sum_q c_q du_q (linear in du: the
    # series of R du), its 2 or 4 chains interleaved in registers; Rc (N, degree + 1, n, m)
    # contiguous per run
    p0 = p1 = p2 = p3 = 0.0
    q0 = q1 = q2 = q3 = 0.0
    for k in range(Rc.shape[1] - 1, -1, -1):
        c0 = _cdu(Rc, r, k, 0, m, du)
        c1 = _cdu(Rc, r, k, 1, m, du)
        c2 = _cdu(Rc, r, k, 2, m, du) if ns > 2 else 0.0
        c3 = _cdu(Rc, r, k, 3, m, du) if ns > 2 else 0.0
        if k == 0:
            y[0, l] += 0.5 * x2 * p0 - q0 + c0
            y[1, l] += 0.5 * x2 * p1 - q1 + c1
            if ns > 2:
                y[2, l] += 0.5 * x2 * p2 - q2 + c2
                y[3, l] += 0.5 * x2 * p3 - q3 + c3
        else:
            p0, q0 = x2 * p0 - q0 + c0, p0
            p1, q1 = x2 * p1 - q1 + c1, p1
            p2, q2 = x2 * p2 - q2 + c2, p2
            p3, q3 = x2 * p3 - q3 + c3, p3


@numba.njit(inline="always", error_model="numpy")
def _cdu(Rc, r, k, i, m, du):
    """sum_q Rc[r, k, i, q] du[q], q in order."""
    c = Rc[r, k, i, 0] * du[0]
    for q in range(1, m):
        c = Rc[r, k, i, q] * du[q] + c
    return c


@numba.njit(error_model="numpy")
def _advance(y, l, r, k, t, dt, j, ta, tb, speed, ds, sig, mode, tq, tc, tp, tval, kinked, Rc, du):  # noqa: E741, E501
    """The scalar path of lane l's interval advance at t (the numpy reference's loop): a
    second crossing in one step (rounding), with its kink check."""
    K = sig.shape[1]
    if t > tb[l] and j[l] < K - 2:
        J = j[l] + 1
        vJ = speed[r, J]
        a_lo = vJ * vJ - speed[r, J - 1] ** 2
        a_hi = speed[r, J + 1] ** 2 - vJ * vJ
        if kinked[J] or abs(a_hi - a_lo) > KINK_TOL * (abs(a_lo) + abs(a_hi)):
            _kink(y, l, r, J, (tb[l] - (k - 1) * dt[r]) / dt[r], speed, ds, sig,
                  mode, tq, tc, tp, tval, kinked, Rc, du)  # fmt: skip
        j[l] += 1
        ta[l] = tb[l]
        tb[l] = ta[l] + 2.0 * ds / (speed[r, j[l]] + speed[r, j[l] + 1])


@numba.njit(error_model="numpy")
def _block(
    r0, nl, t_ns, t_m, speed, ds, dt, nsteps, sig, mode, tq, tc, tp, tval, kinked, Rc, P, h,
    Dt, half, W, y0, e, ah, al, bos, bins, mx, mn,
):  # fmt: skip
    """One block of lanes; ns and m (the states and inputs) are the dimensions of the empty
    tag arrays t_ns, t_m: compile-time constants, so that each shape compiles to its own
    kernel with the state and input loops unrolled around contiguous lane loops."""
    _prefer_wide_vectors()
    ns, m = t_ns.ndim, t_m.ndim
    nsig = sig.shape[0]
    K = sig.shape[1]
    ne = tq.shape[0]
    y = np.zeros((ns, B))
    j = np.zeros(B, dtype=np.int64)
    ta = np.zeros(B)
    tb = np.zeros(B)
    s_cur = np.zeros(B)
    s_prev = np.zeros(B)
    s_pp = np.zeros(B)
    vel = np.zeros(B)
    acc = np.zeros(B)
    tt = np.zeros(B)
    th = np.zeros(B)
    cross = np.zeros(B, dtype=np.bool_)
    need = np.zeros(B, dtype=np.bool_)
    i0 = np.zeros(B, dtype=np.int64)
    wi = np.zeros(B)
    val = np.zeros((nsig, B))
    u = np.zeros((m, B))
    wts = np.zeros((4, B))
    yn = np.zeros((ns, B))
    fr = np.zeros(B)
    pr = np.zeros(B)
    pl = np.zeros(B)
    du = np.zeros(Rc.shape[3])
    mlo = np.zeros(B)
    mhi = np.zeros(B)
    acr = np.zeros(B)
    acl = np.zeros(B)
    cur = np.full(B, -1, dtype=np.int64)
    flush = np.zeros(B, dtype=np.bool_)
    kmax = 0
    for l in range(nl):  # noqa: E741 (lane)
        r = r0 + l
        for i in range(ns):
            y[i, l] = y0[i, r]
        tb[l] = 2.0 * ds / (speed[r, 0] + speed[r, 1])
        acc[l] = (speed[r, 1] * speed[r, 1] - speed[r, 0] * speed[r, 0]) / (2.0 * ds)
        kmax = nsteps[r] if nsteps[r] > kmax else kmax
    for k in range(kmax + 1):
        # 1. kinematics as selects: at most one crossing a step (dt <= ds / v_max); the
        # crossing's kink test from the acceleration of the interval left (acc, the last
        # step's) and of the one entered
        n2 = 0
        for l in range(nl):  # noqa: E741 (lane)
            r = r0 + l
            t = k * dt[r]
            tt[l] = t
            jl = j[l]
            tbl = tb[l]
            adv = (t > tbl) & (jl < K - 2)
            jn = jl + 1 if adv else jl
            va = speed[r, jn]
            vb = speed[r, jn + 1]
            tal = tbl if adv else ta[l]
            tbn = tal + 2.0 * ds / (va + vb)
            tbl = tbn if adv else tbl
            j[l] = jn
            ta[l] = tal
            tb[l] = tbl
            a = (vb * vb - va * va) / (2.0 * ds)
            ap = acc[l]
            kink_a = abs(a - ap) > KINK_TOL * (abs(ap) + abs(a))
            cross[l] = adv & (k <= nsteps[r])
            need[l] = cross[l] & (kinked[jn] | kink_a)
            th[l] = (tal - (k - 1) * dt[r]) / dt[r]
            acc[l] = a
            n2 += (t > tbl) & (jn < K - 2)
        # the kink corrections, out of line (genuine kinks only: rare)
        for l in range(nl):  # noqa: E741 (lane)
            if need[l]:
                _kink(y, l, r0 + l, j[l], th[l], speed, ds, sig, mode, tq, tc, tp, tval,
                      kinked, Rc, du)  # fmt: skip
        if n2 > 0:  # a second crossing in one step (rounding): the scalar path
            for l in range(nl):  # noqa: E741 (lane)
                r = r0 + l
                if k <= nsteps[r] and tt[l] > tb[l] and j[l] < K - 2:
                    _advance(y, l, r, k, tt[l], dt, j, ta, tb, speed, ds, sig, mode, tq, tc,
                             tp, tval, kinked, Rc, du)  # fmt: skip
                    jj = j[l]
                    acc[l] = (speed[r, jj + 1] ** 2 - speed[r, jj] ** 2) / (2.0 * ds)
        for l in range(nl):  # noqa: E741 (lane)
            r = r0 + l
            jj = j[l]
            va = speed[r, jj]
            a = acc[l]
            tau = tt[l] - ta[l]
            tau = 0.0 if tau < 0.0 else tau
            dur = tb[l] - ta[l]
            tau = dur if tau > dur else tau
            v = va + a * tau
            vel[l] = 0.0 if v < 0.0 else v
            sg = jj + (va * tau + 0.5 * a * tau * tau) / ds
            sg = jj + 1.0 if sg > jj + 1.0 else sg
            ok = k <= nsteps[r]
            sp = s_prev[l]
            sc = s_cur[l]
            s_pp[l] = sp if ok else s_pp[l]
            s_prev[l] = sc if ok else sp
            s_cur[l] = sg if ok else sc
            ii = int(np.floor(sg))
            ii = K - 2 if ii > K - 2 else ii
            i0[l] = ii
            wi[l] = sg - ii
        # the signals at s(t_k), gathered into lane rows
        for c in range(nsig):
            if mode[c] == 0:
                for l in range(nl):  # noqa: E741 (lane)
                    lo = sig[c, i0[l]]
                    val[c, l] = lo + wi[l] * (sig[c, i0[l] + 1] - lo)
            else:
                for l in range(nl):  # noqa: E741 (lane)
                    val[c, l] = sig[c, i0[l]]
        # 2. inputs, force, extremes, state update: lane loops innermost, contiguous and
        # branch-free (vectorised); each lane's operations in the numpy reference's order.
        # A lane past its run's end keeps computing (finite, unused) but not its extremes.
        for l in range(nl):  # noqa: E741 (lane)
            wts[0, l] = 1.0
            wts[1, l] = vel[l]
            wts[2, l] = vel[l] * vel[l]
            wts[3, l] = acc[l]
        for q in range(m):
            for l in range(nl):  # noqa: E741 (lane)
                u[q, l] = 0.0
        for ie in range(ne):
            q = tq[ie]
            c = tc[ie]
            p = tp[ie]
            for l in range(nl):  # noqa: E741 (lane)
                u[q, l] = (tval[ie, r0 + l] * wts[p, l]) * val[c, l] + u[q, l]
        for l in range(nl):  # noqa: E741 (lane)
            fr[l] = Dt[0, r0 + l] * u[0, l] + half[r0 + l]
        for q in range(1, m):
            for l in range(nl):  # noqa: E741 (lane)
                fr[l] = Dt[q, r0 + l] * u[q, l] + fr[l]
        for l in range(nl):  # noqa: E741 (lane)
            f = fr[l] + y[0, l]
            fr[l] = f
            r = r0 + l
            ok = k <= nsteps[r]
            a = mx[r]
            b = mn[r]
            na = a if a > f else f
            nb = b if b < f else f
            mx[r] = na if ok else a
            mn[r] = nb if ok else b
        for i in range(ns):
            for l in range(nl):  # noqa: E741 (lane)
                yn[i, l] = h[i, 0, r0 + l] * u[0, l]
            for q in range(1, m):
                for l in range(nl):  # noqa: E741 (lane)
                    yn[i, l] = h[i, q, r0 + l] * u[q, l] + yn[i, l]
            top = i + 1 if i + 1 < ns - 1 else ns - 1
            for jx in range(top, -1, -1):
                for l in range(nl):  # noqa: E741 (lane)
                    yn[i, l] = P[i, jx, r0 + l] * y[jx, l] + yn[i, l]
        for i in range(ns):
            for l in range(nl):  # noqa: E741 (lane)
                y[i, l] = yn[i, l]
        # 3. the previous sample's stretch (needs s(t_k)), then this sample's powers.  A
        # stretch whose cells lie in the lane's current bin is summed in the lane's row
        # (select, vectorised); the others (a change of bin: rare) flush it and go to the bins
        nflush = 0
        for l in range(nl):  # noqa: E741 (lane)
            r = r0 + l
            go = (k >= 1) & (k <= nsteps[r])
            m_lo = s_prev[l] - 0.5 if k == 1 else 0.5 * (s_pp[l] + s_prev[l])
            m_hi = 0.5 * (s_prev[l] + s_cur[l])
            mlo[l] = m_lo
            mhi[l] = m_hi
            jl = int(np.floor(m_lo + 0.5))
            jl = 0 if jl < 0 else jl
            jl = K - 1 if jl > K - 1 else jl
            jh = jl + 1 if jl + 1 < K else K - 1
            edge = jl + 0.5
            w_lo = (m_hi if m_hi < edge else edge) - m_lo
            w_hi = m_hi - edge
            wh = w_hi if w_hi > 0.0 else 0.0
            cb = cur[l]
            same = (bos[jl] == cb) & ((wh == 0.0) | (bos[jh] == cb))
            w = w_lo + wh
            add = go & same
            acr[l] = acr[l] + (w * pr[l] if add else 0.0)
            acl[l] = acl[l] + (w * pl[l] if add else 0.0)
            fl = go & ~same
            flush[l] = fl
            nflush += fl
        if nflush > 0:
            for l in range(nl):  # noqa: E741 (lane)
                if flush[l]:
                    cb = cur[l]
                    if cb >= 0:
                        bins[l, 0, cb] += acr[l]
                        bins[l, 1, cb] += acl[l]
                    acr[l] = 0.0
                    acl[l] = 0.0
                    _stretch(bins, l, bos, K, mlo[l], mhi[l], pr[l], pl[l])
                    jc = int(np.floor(mhi[l] + 0.5))
                    jc = 0 if jc < 0 else jc
                    jc = K - 1 if jc > K - 1 else jc
                    cur[l] = bos[jc]
        for l in range(nl):  # noqa: E741 (lane)
            r = r0 + l
            x = fr[l]
            xl = W[r] - x
            pr[l] = _pow(x if x > 0.0 else 0.0, e[r], ah[r], al[r])
            pl[l] = _pow(xl if xl > 0.0 else 0.0, e[r], ah[r], al[r])
        # 4. a run's last sample: half a station beyond the end
        for l in range(nl):  # noqa: E741 (lane)
            r = r0 + l
            if k == nsteps[r]:
                m_lo = s_cur[l] - 0.5 if k == 0 else 0.5 * (s_prev[l] + s_cur[l])
                _stretch(bins, l, bos, K, m_lo, s_cur[l] + 0.5, pr[l], pl[l])
    for l in range(nl):  # noqa: E741 (lane)
        cb = cur[l]
        if cb >= 0:
            bins[l, 0, cb] += acr[l]
            bins[l, 1, cb] += acl[l]


@numba.njit(parallel=True, cache=_CACHE, error_model="numpy")
def profile_blocks(
    t_ns, t_m, speed, ds, dt, nsteps, sig, mode, tq, tc, tp, tval, kinked, Rc, P, h, Dt, half,
    W, y0, e, ah, al, bos, tgt, scratch, res, mx, mn,
):  # fmt: skip
    """All runs, blocks of B in parallel: res (N, 2, n_out) += the blocks' bins summed into
    their targets; mx, mn (N,) the extremes of the right force."""
    n = speed.shape[0]
    nblk = (n + B - 1) // B
    for ib in numba.prange(nblk):
        t = numba.get_thread_id()
        r0 = ib * B
        nl = n - r0 if n - r0 < B else B
        _block(
            r0, nl, t_ns, t_m, speed, ds, dt, nsteps, sig, mode, tq, tc, tp, tval, kinked, Rc, P,
            h, Dt, half, W, y0, e, ah, al, bos, scratch[t], mx, mn,
        )  # fmt: skip
        _reduce(scratch[t], tgt, res, r0)


def stream(co, pexc, g, bin_of_step, n_bins, targets=None, n_out=None):
    """(sums of w max(F, 0)^n into the targets (unscaled), fmax, fmin (N, 2)) for the
    coefficients ``co`` of :func:`railslosh.engine.profile.coefficients`."""
    tgt, n_out = check_targets(targets, n_bins, n_out)
    n = co["y0"].shape[1]
    mx = np.full(n, -np.inf)
    mn = np.full(n, np.inf)
    scratch = np.zeros((numba.get_num_threads(), B, 2, n_bins))
    res = zeros_faulted((n, 2, int(n_out)))
    c = np.ascontiguousarray
    old = numba.set_parallel_chunksize(1)
    try:
        ns, m = co["y0"].shape[0], co["Dt"].shape[0]
        profile_blocks(
            np.empty((0,) * ns), np.empty((0,) * m), c(g.speed), float(g.ds), c(g.dt),
            c(g.n_steps, dtype=np.int64),
            c(pexc.signals, dtype=float), c(pexc.mode, dtype=np.int64), co["t_q"], co["t_c"],
            co["t_p"], c(co["t_val"]), c(co["kinked"]), c(np.transpose(co["kink"], (3, 0, 1, 2))),
            c(co["P"]), c(co["h"]),
            c(co["Dt"]), c(co["half"]), c(co["W"]),
            c(co["y0"]), c(co["n"]), c(co["ah"]), c(co["al"]), c(bin_of_step, dtype=np.int64),
            tgt, scratch,
            res, mx, mn,
        )  # fmt: skip
    finally:
        numba.set_parallel_chunksize(old)
    W = co["W"]
    return res, np.stack([mx, W - mn], axis=1), np.stack([mn, W - mx], axis=1)
