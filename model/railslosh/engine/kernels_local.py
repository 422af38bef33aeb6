"""Compiled streaming kernels with the damage power by periods (:mod:`railslosh.engine.localpoly`).

The recursion is that of :mod:`railslosh.engine.kernels` (its inlined per-station steps, so the
forces and extremes are bit-identical); only the damage sums differ.  Per counted station the
right force of each lane is stored in a period buffer (``PERIOD`` rows of the block) and the
period's range [lo, hi] updated; at the end of a period (``PERIOD`` counted stations or the
track's end):

1. per lane and rail, the base F0 = (lo + hi) / 2 and the test m <= delta (lo > 0); a lane
   that fails gets the base 0 and 1 / F0 = 0 (its polynomial sum is then multiplied by 0^n = 0);
2. F0^n for the 2 B (lane, rail) pairs: two real powers per lane and period;
3. per station and lane, eps = F / F0 - 1 for both rails and p(eps) by Horner (``DEGREE``
   fused multiply-adds per rail), summed; at each change of bin the sums times F0^n go into
   the bin;
4. the failing (lane, rail) pairs' stations are gathered into one list and get the power of
   every station (the per-station method, vectorised over the list), added to their bins;
   ``fails`` counts the failing (rail, period) pairs per run;
5. a block whose first ``PROBE`` periods average more than ``MAX_FAILING`` failing pairs
   (rough irregular track) switches to a power per station for the rest of the track.

numba's cache keys on this file's source only, but the kernels inline code of
:mod:`~railslosh.engine.kernels`, :mod:`~railslosh.engine.lanes`, :mod:`~railslosh.engine.llvm`,
:mod:`~railslosh.engine.constants` and :mod:`~railslosh.engine.localpoly`: ``DEPENDS`` is the hash
of those files (``INLINES``, :mod:`railslosh.engine.sources`), checked at import (caching is
switched off, with a warning, when they changed; tests/engine asserts it is current -- after a
change there, update it, which also renews this file's cache).
"""

from __future__ import annotations

import numba
import numpy as np

from railslosh.engine import kernels as kk
from railslosh.engine.kernels import _pow
from railslosh.engine.lanes import R_AH, R_AL, R_FR, R_N, R_W, _step2, _step4, _step_u
from railslosh.engine.llvm import _fma, _prefer_wide_vectors
from railslosh.engine.localpoly import DEGREE, PERIOD, coefficients, radius
from railslosh.engine.sources import cache_ok, digest

INLINES = ("kernels.py", "lanes.py", "llvm.py", "constants.py", "localpoly.py")
DEPENDS = "a6a29758b008c7e0"
_CACHE = cache_ok(__name__, INLINES, DEPENDS)


def depends() -> str:
    """sha256 of the sources the kernels inline (``INLINES``)."""
    return digest(INLINES)


B = kk.BLOCK
K = DEGREE
assert 1 <= K <= 13  # _horner is written out to degree 13
KE, KO = K - K % 2, K - 1 + K % 2  # the highest even and odd powers
# rows of the period buffer T of a block: range, radius, 1/F0 and F0 (-> F0^n) and the sums of
# p for both rails (right, left adjacent: loops over 2 B lanes), coefficients c_0..c_K
T_HI, T_LO, T_DEL, T_INV, T_BASE, T_ACC = 0, 1, 2, 3, 5, 7
T_X = 9  # (2 rows) the powers of a station in _station
T_C = 11
PROBE = 8  # periods before a block decides whether to switch to a power per station
MAX_FAILING = 8  # failing (lane, rail) pairs per period (of 2 B) above which it switches
T_ROWS = T_C + K + 1


@numba.njit(inline="always", error_model="numpy")
def _record(S, T, F, j):
    """Period row j: the lanes' right forces, and the period's range."""
    if j == 0:
        for l in range(B):  # noqa: E741 (lane)
            f = S[R_FR * B + l]
            F[l] = f
            T[T_HI * B + l] = f
            T[T_LO * B + l] = f
    else:
        for l in range(B):  # noqa: E741 (lane)
            f = S[R_FR * B + l]
            F[j * B + l] = f
            hi = T[T_HI * B + l]
            lo = T[T_LO * B + l]
            T[T_HI * B + l] = hi if hi > f else f
            T[T_LO * B + l] = lo if lo < f else f


@numba.njit(inline="always", error_model="numpy")
def _bases(S, T):
    """Steps 1 and 2: from the period's range, 1/F0 (0 where the test fails) and F0^n."""
    for l in range(B):  # noqa: E741 (lane)
        hi = T[T_HI * B + l]
        lo = T[T_LO * B + l]
        W = S[R_W * B + l]
        d = T[T_DEL * B + l]
        hl = W - lo  # the left rail's range (rounding is monotone: the extremes of W - F)
        ll = W - hi
        ok_r = (lo > 0.0) & (hi - lo <= d * (hi + lo))  # (& and selects: no branches, so
        ok_l = (ll > 0.0) & (hl - ll <= d * (hl + ll))  # that the lane loop vectorises)
        br = 0.5 * (hi + lo)
        bl = 0.5 * (hl + ll)
        ir = 1.0 / br
        il = 1.0 / bl
        br = br if ok_r else 0.0
        bl = bl if ok_l else 0.0
        T[T_INV * B + l] = ir if ok_r else 0.0
        T[(T_INV + 1) * B + l] = il if ok_l else 0.0
        T[T_BASE * B + l] = br
        T[(T_BASE + 1) * B + l] = bl
    for j in range(2 * B):
        T[T_BASE * B + j] = _pow(
            T[T_BASE * B + j], S[R_N * B + j], S[R_AH * B + j], S[R_AL * B + j]
        )


@numba.njit(inline="always", error_model="numpy")
def _flush(T, Bt, b):
    """The block's bin b (both rails) += F0^n sum p; the sums reset."""
    for l in range(B):  # noqa: E741 (lane)
        Bt[2 * b * B + l] += T[T_ACC * B + l] * T[T_BASE * B + l]
        Bt[(2 * b + 1) * B + l] += T[(T_ACC + 1) * B + l] * T[(T_BASE + 1) * B + l]
    for j in range(2 * B):
        T[T_ACC * B + j] = 0.0


@numba.njit(inline="always", error_model="numpy")
def _horner(T, l, e):  # noqa: E741 (lane)
    """p(e) for lane l: Horner in e^2 for the even and the odd coefficients, p = even + e odd
    (two chains of half the depth: the loop is bound by the FMA latency otherwise), written out
    (a loop over k is not unrolled before vectorising); the branches on the constant K fold."""
    e2 = e * e
    pe = T[(T_C + KE) * B + l]
    po = T[(T_C + KO) * B + l]
    pe = _fma(pe, e2, T[(T_C + 12) * B + l]) if KE > 12 else pe
    pe = _fma(pe, e2, T[(T_C + 10) * B + l]) if KE > 10 else pe
    pe = _fma(pe, e2, T[(T_C + 8) * B + l]) if KE > 8 else pe
    pe = _fma(pe, e2, T[(T_C + 6) * B + l]) if KE > 6 else pe
    pe = _fma(pe, e2, T[(T_C + 4) * B + l]) if KE > 4 else pe
    pe = _fma(pe, e2, T[(T_C + 2) * B + l]) if KE > 2 else pe
    pe = _fma(pe, e2, T[(T_C + 0) * B + l]) if KE > 0 else pe
    po = _fma(po, e2, T[(T_C + 13) * B + l]) if KO > 13 else po
    po = _fma(po, e2, T[(T_C + 11) * B + l]) if KO > 11 else po
    po = _fma(po, e2, T[(T_C + 9) * B + l]) if KO > 9 else po
    po = _fma(po, e2, T[(T_C + 7) * B + l]) if KO > 7 else po
    po = _fma(po, e2, T[(T_C + 5) * B + l]) if KO > 5 else po
    po = _fma(po, e2, T[(T_C + 3) * B + l]) if KO > 3 else po
    po = _fma(po, e2, T[(T_C + 1) * B + l]) if KO > 1 else po
    return _fma(po, e, pe)


@numba.njit(inline="always", error_model="numpy")
def _sums(S, T, F, j):
    """Step 3 for period row j: sum p(F / F0 - 1) of both rails."""
    for l in range(B):  # noqa: E741 (lane)
        f = F[j * B + l]
        er = _fma(f, T[T_INV * B + l], -1.0)
        el = _fma(S[R_W * B + l] - f, T[(T_INV + 1) * B + l], -1.0)
        T[T_ACC * B + l] += _horner(T, l, er)
        T[(T_ACC + 1) * B + l] += _horner(T, l, el)


@numba.njit(inline="always", error_model="numpy")
def _fallback(S, T, F, pb, L, Bt, r0, fails, X):
    """Step 4: a power per station for the failing (lane, rail) pairs of the period, gathered
    into the arrays of X (x, n, ah, al, the power, 2 lane + rail, bin) so that the power loop
    vectorises (it reads and writes separate arrays)."""
    xs, es, ah, al, ys, lr, bn = X
    cnt = 0
    for l in range(B):  # noqa: E741 (lane)
        for rail in range(2):
            if T[(T_INV + rail) * B + l] == 0.0:
                fails[r0 + l] += 1
                W = S[R_W * B + l]
                for j in range(L):
                    f = F[j * B + l]
                    x = f if rail == 0 else W - f
                    xs[cnt] = x if x > 0.0 else 0.0
                    es[cnt] = S[R_N * B + l]
                    ah[cnt] = S[R_AH * B + l]
                    al[cnt] = S[R_AL * B + l]
                    lr[cnt] = 2 * l + rail
                    bn[cnt] = pb[j]
                    cnt += 1
    for c in range(cnt):
        ys[c] = _pow(xs[c], es[c], ah[c], al[c])
    for c in range(cnt):  # (no integer division: ~20 cycles each)
        Bt[(2 * bn[c] + (lr[c] & 1)) * B + (lr[c] >> 1)] += ys[c]


@numba.njit(inline="always", error_model="numpy")
def _period(S, T, F, pb, L, Bt, r0, fails, X):
    """Steps 1-4 for a period of L rows; returns its failing (lane, rail) pairs."""
    _bases(S, T)
    cur = pb[0]
    for j in range(L):
        if pb[j] != cur:
            _flush(T, Bt, cur)
            cur = pb[j]
        _sums(S, T, F, j)
    _flush(T, Bt, cur)
    nf = 0
    for j in range(2 * B):  # (vectorised) most periods of a block have no failing pair
        nf += 1 if T[T_INV * B + j] == 0.0 else 0
    if nf > 0:
        _fallback(S, T, F, pb, L, Bt, r0, fails, X)
    return nf


@numba.njit(inline="always", error_model="numpy")
def _station(S, T, Bt, b):
    """A power per station, as kernels.py, of rows FR, FL (right, left: adjacent) into bin b."""
    for q in range(2 * B):
        x = S[R_FR * B + q]
        T[T_X * B + q] = x if x > 0.0 else 0.0
    for q in range(2 * B):
        T[T_X * B + q] = _pow(T[T_X * B + q], S[R_N * B + q], S[R_AH * B + q], S[R_AL * B + q])
    for q in range(2 * B):
        Bt[2 * b * B + q] += T[T_X * B + q]


@numba.njit(inline="always", error_model="numpy")
def _counted(S, T, F, pb, Bt, r0, fails, X, st, b):
    """A counted station of bin b: into the period (st[0] rows so far), or, once the block has
    switched (st[1]), a power per station.  A block switches after ``PROBE`` periods with more
    than ``MAX_FAILING`` failing pairs per period on average (st[3] of st[4]): gathering that
    many costs more than a power for every station (rough irregular track)."""
    if st[1] == 1:
        _station(S, T, Bt, b)
        st[2] += 1
        if st[2] == PERIOD:  # a period of both rails of every lane with the per-station power
            st[2] = 0
            for l in range(B):  # noqa: E741 (lane)
                fails[r0 + l] += 2
        return
    L = st[0]
    pb[L] = b
    _record(S, T, F, L)
    L += 1
    if L == PERIOD:
        st[3] += _period(S, T, F, pb, L, Bt, r0, fails, X)
        st[4] += 1
        L = 0
        if st[4] == PROBE and st[3] > PROBE * MAX_FAILING:
            st[1] = 1
    st[0] = L


@numba.njit(inline="always", error_model="numpy")
def _last(S, T, F, pb, Bt, r0, fails, X, st):
    """The track's end: the open period, or the count of the switched block's last one."""
    if st[0] > 0:
        _period(S, T, F, pb, st[0], Bt, r0, fails, X)
    if st[1] == 1 and st[2] > 0:
        for l in range(B):  # noqa: E741 (lane)
            fails[r0 + l] += 2


@numba.njit(inline="always", error_model="numpy")
def _unload(Bt, tgt, res, r0):
    """res[r0 + l, rail, t] += the block's bin b for every target t = tgt[b, j] >= 0 of bin b
    (the segments that bin b feeds, one per wheel; as kernels._reduce, in the same order of b).
    Bt is in (rail, bin, lane) order (the flushes write contiguous lanes, not one page per
    run) and read in tiles of 8 bins (whose rows of Bt stay in L1; element by element, each
    read missed it: ~1 ns per lane and station); Bt is left zero for the thread's next block."""
    nb = tgt.shape[0]
    nl = res.shape[0] - r0
    nl = B if nl > B else nl
    for b0 in range(0, nb, 8):
        b1 = b0 + 8 if b0 + 8 < nb else nb
        for l in range(nl):  # noqa: E741 (lane)
            for rail in range(2):
                for b in range(b0, b1):
                    v = Bt[(2 * b + rail) * B + l]
                    for j in range(tgt.shape[1]):
                        t = tgt[b, j]
                        if t >= 0:
                            res[r0 + l, rail, t] += v
    for i in range(2 * B * nb):
        Bt[i] = 0.0


@numba.njit(inline="always", error_model="numpy")
def _scratch(fs, js, nb):
    """Views of the thread's scratch rows (allocated once per call: allocations of this size
    inside the parallel loop cost page faults and are returned to the system each time): the
    period's forces F (row j, lane l at j B + l: an array of its own, as LLVM vectorises a lane
    loop only where it can tell the rows it writes from those it reads), the block's bins Bt
    (zero), the bin per period row, the fallback's gather arrays (see _fallback), the block's
    state (see _counted)."""
    n = 2 * B * PERIOD
    F = fs[: PERIOD * B]
    X = [fs[PERIOD * B + q * n : PERIOD * B + (q + 1) * n] for q in range(5)]
    Bt = fs[PERIOD * B + 5 * n : PERIOD * B + 5 * n + 2 * B * nb]
    X = (X[0], X[1], X[2], X[3], X[4], js[PERIOD : PERIOD + n], js[PERIOD + n : PERIOD + 2 * n])
    st = js[PERIOD + 2 * n : PERIOD + 2 * n + 5]
    st[:] = 0
    return F, Bt, js[:PERIOD], X, st


def scratch(n_bins):
    """Per-thread scratch rows for :func:`_scratch` (floats, integers)."""
    nt, n = numba.get_num_threads(), 2 * B * PERIOD
    fs = np.zeros((nt, PERIOD * B + 5 * n + 2 * B * n_bins))
    return fs, np.zeros((nt, PERIOD + 2 * n + 5), np.int64)


@numba.njit(cache=_CACHE, error_model="numpy")
def _block(S, T, ns, kappa, cant, bos, tgt, res, fails, r0, fs, js):
    _prefer_wide_vectors()
    F, Bt, pb, X, st = _scratch(fs, js, tgt.shape[0])
    for k in range(kappa.shape[0]):
        if ns == 4:
            _step4(S, kappa[k], cant[k])
        else:
            _step2(S, kappa[k], cant[k])
        if bos[k] >= 0:
            _counted(S, T, F, pb, Bt, r0, fails, X, st, bos[k])
    _last(S, T, F, pb, Bt, r0, fails, X, st)
    _unload(Bt, tgt, res, r0)


@numba.njit(parallel=True, cache=_CACHE, error_model="numpy")
def stream_blocks(buf, tbuf, ns, kappa, cant, bos, tgt, res, fails, fs, js):
    for ib in numba.prange(buf.shape[0]):
        t = numba.get_thread_id()
        _block(buf[ib], tbuf[ib], ns, kappa, cant, bos, tgt, res, fails, ib * B, fs[t], js[t])


@numba.njit(cache=_CACHE, error_model="numpy")
def _block_u(S, T, t_ns, t_m, t_nsig, sig, bos, tgt, res, fails, r0, fs, js):
    _prefer_wide_vectors()
    ns, m, nsig = t_ns.ndim, t_m.ndim, t_nsig.ndim
    F, Bt, pb, X, st = _scratch(fs, js, tgt.shape[0])
    for k in range(sig.shape[1]):
        s = (
            sig[0, k],
            sig[1, k],
            sig[2, k] if nsig > 2 else 0.0,
            sig[3, k] if nsig > 3 else 0.0,
            sig[4, k] if nsig > 4 else 0.0,
            sig[5, k] if nsig > 5 else 0.0,
        )
        _step_u(S, ns, m, nsig, s)
        if bos[k] >= 0:
            _counted(S, T, F, pb, Bt, r0, fails, X, st, bos[k])
    _last(S, T, F, pb, Bt, r0, fails, X, st)
    _unload(Bt, tgt, res, r0)


@numba.njit(parallel=True, cache=_CACHE, error_model="numpy")
def stream_blocks_u(buf, tbuf, t_ns, t_m, t_nsig, sig, bos, tgt, res, fails, fs, js):
    for ib in numba.prange(buf.shape[0]):
        t = numba.get_thread_id()
        _block_u(
            buf[ib], tbuf[ib], t_ns, t_m, t_nsig, sig, bos, tgt, res, fails, ib * B, fs[t], js[t]
        )


_LAST = {}  # the exponents of the last call -> the period buffers (a chunk's cargoes share them)


def period_buffers(co):
    """(nblk, T_ROWS B) period buffers: the empty range, delta and the coefficients per run
    (the same exponents give the same buffers: the last call's are kept, and copied, for the
    reference cargoes of a chunk)."""
    e = np.ascontiguousarray(co["n"], dtype=float)
    key = e.tobytes()
    if key not in _LAST:
        _LAST.clear()
        _LAST[key] = _period_buffers(e)
    return _LAST[key].copy()


def _period_buffers(expo):
    n = expo.shape[0]
    delta = radius(expo, K)
    c = coefficients(expo, delta, K)
    z = np.zeros(n)
    cols = [z, z, delta * (1.0 - 1e-12)] + [z] * (T_C - 3)
    return kk.to_blocks(cols + [c[:, k] for k in range(K + 1)], n)


def stream(co, signals, bin_of_step, n_bins, targets=None, n_out=None):
    """As :func:`railslosh.engine.kernels.stream` (sums of max(F, 0)^n, unscaled, into the
    outputs ``targets`` of each bin, default the bins themselves; fmax, fmin), plus ``fails``
    (N,): the (rail, period) pairs per run that got the per-station power."""
    tgt, n_out = kk.check_targets(targets, n_bins, n_out)
    buf, sig, (ns, m, nsig), _ = kk.pack(co, signals, 0)
    n = co["y0"].shape[1]
    tbuf = period_buffers(co)
    fails = np.zeros(buf.shape[0] * B, dtype=np.int64)
    res = kk.zeros_faulted((n, 2, n_out))
    scr = scratch(n_bins)
    old = numba.set_parallel_chunksize(1)  # dynamic scheduling (as kernels.stream)
    try:
        if m == 1 and nsig == 2:
            stream_blocks(buf, tbuf, ns, sig[0], sig[1], bin_of_step, tgt, res, fails, *scr)
        else:
            tags = (np.empty((0,) * d) for d in (ns, m, nsig))
            stream_blocks_u(buf, tbuf, *tags, sig, bin_of_step, tgt, res, fails, *scr)
    finally:
        numba.set_parallel_chunksize(old)
    return res, *kk.extremes(co, buf), fails[:n]


def n_periods(bin_of_step) -> int:
    """Periods per run (each has two rails)."""
    return -(-int(np.count_nonzero(np.asarray(bin_of_step) >= 0)) // PERIOD)
