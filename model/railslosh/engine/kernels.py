"""Compiled (numba) kernels of :func:`railslosh.engine.stream.stream` and
:func:`railslosh.engine.power.power`; imported lazily by :mod:`railslosh.engine.stream` (which
computes all coefficients, in numpy).

Layout: runs are cut into blocks of ``BLOCK`` lanes; a block's per-run coefficients and
state live in one structure-of-arrays buffer (row q, lane l at ``q * BLOCK + l``, 20-34 KB,
in L1).  Stations are the outer loop and the lanes of a block the inner loops, so the
recursions of many runs advance in SIMD lock-step (throughput-, not latency-bound);
blocks run in parallel (``prange``).  Per station: one loop over the lanes for forces,
extremes and the state update (plain multiply-adds in the numpy fallback's order, so
forces are bit-identical), then one loop over 2 x lanes (right, left) for the powers, whose
sums go, at each change of bin, into the block's bins (the thread's scratch), which are summed
into their targets (the segments each bin feeds, one per wheel) in the runs' rows of the result
at the end of the block -- no (runs, bins) array.
One input of two signals (the lateral acceleration from curvature and cant) has its own
kernel (:func:`stream_blocks`); every other shape -- 1 to 3 inputs u_j = sum_c g_jc s_c of
2 to 6 signals -- :func:`stream_blocks_u`, compiled (once, cached) per shape, so that all
rows are constants and the inputs are formed, in the numpy order, inside the lane loop.
The power is the engine's branch-free exp(n log x) (see :mod:`railslosh.engine.stream`), inlined so
that LLVM vectorises it; ``_fma`` is llvm.fma (vfmadd), used in the polynomials and for
the error-free products.

The loops ask LLVM for 512-bit vectors (function attribute ``prefer-vector-width``, set by
:func:`_prefer_wide_vectors`; LLVM's default for AVX-512 CPUs is 256 bits, zmm registers make the
kernel ~1.4x faster here, elsewhere the attribute is harmless).  Neither numba nor llvmlite can
set a string function attribute publicly, so the request extends llvmlite's attribute set; if
that fails it warns once, and :func:`railslosh.engine.simd.vector_width` reports from the
generated assembly what the kernel really uses (tests/engine and the benchmark check it).
Builtin ``min``/``max`` are avoided in the loops (calls block vectorisation);
``error_model="numpy"`` removes the division-by-zero checks.
:mod:`railslosh.engine.kernels_local` builds on these kernels.

Modules: the block buffer's rows and the per-lane recursion steps are in
:mod:`railslosh.engine.lanes` (inlined here); this module holds the power, the damage sums
(the power loop, the bins and their targets) and the per-block and parallel kernels.  numba's
cache keys on this file only: ``DEPENDS`` is the hash of the files it inlines (``INLINES``,
:mod:`railslosh.engine.sources`).
"""

from __future__ import annotations

import mmap

import numba
import numpy as np

from railslosh.engine.constants import (
    E_OFFSET,
    E_SHIFT,
    EXP_C,
    INVLN2,
    K_BIAS,
    LN2_HI,
    LN2_LO,
    LOG_P,
    LOW52,
    MAGIC,
    SQRT_HALF_BITS,
    TOP12,
    TWO52_BITS,
)
from railslosh.engine.isa import target_isa
from railslosh.engine.lanes import (  # noqa: F401 (MAX_INPUTS, SIGNALS, ...: the kernels' API)
    BLOCK,
    MAX_INPUTS,
    R_ACCL,
    R_ACCR,
    R_AH,
    R_AL,
    R_C,
    R_DT,
    R_FL,
    R_FR,
    R_G0,
    R_G1,
    R_HALF,
    R_MN,
    R_MX,
    R_N,
    R_W,
    SIGNALS,
    STATE_DIMS,
    _mad,
    _p_entries,
    _step2,
    _step4,
    _step_u,
    layout,
    n_rows,
)
from railslosh.engine.llvm import _f2i, _fma, _i2f, _lshr, _prefer_wide_vectors
from railslosh.engine.sources import cache_ok

INLINES = ("lanes.py", "llvm.py", "constants.py", "isa.py")
DEPENDS = "40f87ce26e6de213"
_CACHE = cache_ok(__name__, INLINES, DEPENDS)
B = BLOCK
_PAGE = mmap.PAGESIZE

C0, C1, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11 = EXP_C
(Q0, Q1, Q2, Q3, Q4, Q5, Q6, Q7, Q8, Q9, Q10, Q11, Q12, Q13, Q14, Q15, Q16, Q17, Q18, Q19) = LOG_P

# --- x^n -----------------------------------------------------------------------------
# The target has packed int64 -> float64 conversions and 64-bit arithmetic shifts (AVX-512 F
# and DQ); without them (AVX2) the binary exponent is formed by the 2^52 trick of constants.py
# (the same exact value: the powers are bit-identical on both paths).
INT64_VECTORS = target_isa() == "avx512"


@numba.njit(inline="always", error_model="numpy")
def _exponent_int64(x):
    """(e, f) as floats, x = 2^e (1 + f), 1 + f in [sqrt(1/2), sqrt(2)) (x >= 0): an int64
    arithmetic shift and conversion (packed: vpsraq, vcvtqq2pd on AVX-512 DQ)."""
    ix = _f2i(x)
    tmp = ix - SQRT_HALF_BITS
    return float(tmp >> 52), _i2f(ix - (tmp & TOP12)) - 1.0


@numba.njit(inline="always", error_model="numpy")
def _exponent_2p52(x):
    """The same exact (e, f) by 64-bit and, or, add, logical shift and a float subtraction, which
    AVX2 has packed (constants.py: e + 1024 in the top bits, 2^52 + e + 1024 as a float)."""
    tmp = _f2i(x) - (SQRT_HALF_BITS - E_OFFSET)
    return _i2f(_lshr(tmp, 52) | TWO52_BITS) - E_SHIFT, _i2f((tmp & LOW52) + SQRT_HALF_BITS) - 1.0


@numba.njit(inline="always", error_model="numpy")
def _pow(x, n, ah, al):
    """x^n for x >= 0; the algorithm of :func:`railslosh.engine.power.pow_numpy` (same Estrin
    trees), branch-free and with short dependency chains (the loops are latency-, not
    port-bound)."""
    ef, f = _exponent_int64(x) if INT64_VECTORS else _exponent_2p52(x)  # (folds: a constant)
    # c = log(1 + f) - f = f^2 P(f)
    f2 = f * f
    a0 = _fma(f, Q1, Q0)
    a1 = _fma(f, Q3, Q2)
    a2 = _fma(f, Q5, Q4)
    a3 = _fma(f, Q7, Q6)
    a4 = _fma(f, Q9, Q8)
    a5 = _fma(f, Q11, Q10)
    a6 = _fma(f, Q13, Q12)
    a7 = _fma(f, Q15, Q14)
    a8 = _fma(f, Q17, Q16)
    a9 = _fma(f, Q19, Q18)
    f4 = f2 * f2
    b0 = _fma(f2, a1, a0)
    b1 = _fma(f2, a3, a2)
    b2 = _fma(f2, a5, a4)
    b3 = _fma(f2, a7, a6)
    b4 = _fma(f2, a9, a8)
    f8 = f4 * f4
    d0 = _fma(f8, _fma(f4, b3, b2), _fma(f4, b1, b0))
    f16 = f8 * f8
    c = f2 * _fma(f16, b4, d0)
    # y = n log x = p1 + p2 + lo; k = round(y / log 2); r = y - k log 2
    p1 = ef * ah
    p2 = n * f
    lo = _fma(n, c, _fma(ef, al, _fma(n, f, -p2)))
    t = _fma((p1 + p2) + lo, INVLN2, MAGIC)
    kf = t - MAGIC
    kb = _f2i(t) - K_BIAS
    r = (_fma(-kf, LN2_HI, p1) + p2) + _fma(-kf, LN2_LO, lo)
    # exp(r)
    r2 = r * r
    e01 = _fma(r, C1, C0)
    e23 = _fma(r, C3, C2)
    e45 = _fma(r, C5, C4)
    e67 = _fma(r, C7, C6)
    e89 = _fma(r, C9, C8)
    eab = _fma(r, C11, C10)
    r4 = r2 * r2
    h0 = _fma(r4, _fma(r2, e67, e45), _fma(r2, e23, e01))
    r8 = r4 * r4
    q = _fma(r8, _fma(r2, eab, e89), h0)
    # 2^k (builtin min/max would be calls, which block vectorisation)
    kb = 0 if kb < 0 else kb
    kb = 2047 if kb > 2047 else kb
    return q * _i2f(kb << 52)


@numba.njit(cache=_CACHE, error_model="numpy")
def pow_array(x, n, ah, al, out):
    _prefer_wide_vectors()
    for i in range(x.shape[0]):
        out[i] = _pow(x[i], n[i], ah[i], al[i])


# --- the damage sums and the kernels --------------------------------------------------


@numba.njit(inline="always", error_model="numpy")
def _powers(S):
    """acc (right, left) += max(F, 0)^n over the 2 B lanes of rows FR, FL."""
    _prefer_wide_vectors()
    for j in range(2 * B):
        x = S[R_FR * B + j]
        S[R_ACCR * B + j] += _pow(
            x if x > 0.0 else 0.0, S[R_N * B + j], S[R_AH * B + j], S[R_AL * B + j]
        )


@numba.njit(inline="always", error_model="numpy")
def _flush(S, bins, r0, b):
    """bins[r0 + l, rail, b] += acc; acc = 0 (lanes l of the block starting at run r0)."""
    for l in range(B):  # noqa: E741 (lane)
        bins[r0 + l, 0, b] += S[R_ACCR * B + l]
        bins[r0 + l, 1, b] += S[R_ACCL * B + l]
    for j in range(2 * B):
        S[R_ACCR * B + j] = 0.0


@numba.njit(inline="always", error_model="numpy")
def _reduce(bins, tgt, res, r0):
    """res[r0 + l, rail, t] += bins[l, rail, b] for every target t = tgt[b, j] >= 0 of bin b
    (the segments that bin b feeds, one per wheel), and bins = 0: the block's bins (the
    thread's scratch) summed into its runs' rows (contiguous per run and rail)."""
    nl = res.shape[0] - r0
    nl = B if nl > B else nl
    for l in range(nl):  # noqa: E741 (lane)
        for rail in range(2):
            for b in range(bins.shape[2]):
                v = bins[l, rail, b]
                for j in range(tgt.shape[1]):
                    t = tgt[b, j]
                    if t >= 0:
                        res[r0 + l, rail, t] += v
    bins[:] = 0.0


@numba.njit(error_model="numpy")
def _block(S, ns, kappa, cant, bos, bins, r0):
    _prefer_wide_vectors()
    cur = -1
    for k in range(kappa.shape[0]):
        if ns == 4:
            _step4(S, kappa[k], cant[k])
        else:
            _step2(S, kappa[k], cant[k])
        b = bos[k]
        if b >= 0:
            if b != cur:
                if cur >= 0:
                    _flush(S, bins, r0, cur)
                cur = b
            _powers(S)
    if cur >= 0:
        _flush(S, bins, r0, cur)


@numba.njit(parallel=True, cache=_CACHE, error_model="numpy")
def stream_blocks(buf, ns, kappa, cant, bos, tgt, scratch, res):
    """buf (nblk, n_rows * B): block buffers (updated in place); res (N, 2, n_out) (zeros)
    receives the sums of the bins (bos: the bin of each station, -1 none) into their targets
    (tgt (n_bins, n_targets): the outputs each bin is added to, -1 none); a block's bins are
    summed in the thread's scratch (threads, B, 2, n_bins) (zeros)."""
    for ib in numba.prange(buf.shape[0]):
        t = numba.get_thread_id()
        _block(buf[ib], ns, kappa, cant, bos, scratch[t], 0)
        _reduce(scratch[t], tgt, res, ib * B)


@numba.njit(error_model="numpy")
def _block_u(S, t_ns, t_m, t_nsig, sig, bos, bins, r0):
    """_block for any shape: ns, m, nsig are the dimensions of the (empty) tag arrays."""
    _prefer_wide_vectors()
    ns, m, nsig = t_ns.ndim, t_m.ndim, t_nsig.ndim
    cur = -1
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
        b = bos[k]
        if b >= 0:
            if b != cur:
                if cur >= 0:
                    _flush(S, bins, r0, cur)
                cur = b
            _powers(S)
    if cur >= 0:
        _flush(S, bins, r0, cur)


@numba.njit(parallel=True, cache=_CACHE, error_model="numpy")
def stream_blocks_u(buf, t_ns, t_m, t_nsig, sig, bos, tgt, scratch, res):
    """stream_blocks for m inputs of the signals sig (n_signals, K); the shape is in the types
    of three empty arrays of ns, m and n_signals dimensions (a parallel loop takes arrays and
    scalars, not tuples), so that each shape compiles to its own kernel."""
    for ib in numba.prange(buf.shape[0]):
        t = numba.get_thread_id()
        _block_u(buf[ib], t_ns, t_m, t_nsig, sig, bos, scratch[t], 0)
        _reduce(scratch[t], tgt, res, ib * B)


def supports(co) -> bool:
    m, nsig, _ = co["gains"].shape  # 2 or 4 states, 1-3 inputs, 2-6 signals
    return co["y0"].shape[0] in STATE_DIMS and 1 <= m <= MAX_INPUTS and nsig in SIGNALS


def to_blocks(cols, n):
    """(nblk, len(cols) B): run i's column r in row r, lane i % B of block i // B (padded)."""
    nblk = -(-n // B)
    pad = [np.r_[c, np.full(nblk * B - n, c[-1])] for c in cols]
    return np.stack(pad).reshape(len(cols), nblk, B).transpose(1, 0, 2).reshape(nblk, -1)


def pack(co, signals, n_bins):
    """Block buffers of ``co``, signals (n_signals, K), (ns, m, nsig), zero bins
    (nblk B, 2, n_bins)."""
    ns, n = co["y0"].shape
    if not supports(co):
        raise ValueError(f"no compiled kernel for {ns} states and gains {co['gains'].shape[:2]}")
    m, nsig, _ = co["gains"].shape
    sig = np.ascontiguousarray(signals, dtype=np.float64)
    g = np.reshape(co["gains"], (m * nsig, n))
    cols = [
        g[0],
        g[1],
        co["half"],
        co["W"],
        co["Dt"][0],
        co["n"],
        co["n"],
        co["ah"],
        co["ah"],
        co["al"],
        co["al"],
        np.full(n, -np.inf),
        np.full(n, np.inf),
    ]
    cols += [np.zeros(n)] * (R_C - len(cols))  # FR, FL, ACCR, ACCL
    cols += [co["P"][i, j] for i, j in _p_entries(ns)]
    cols += [co["h"][i, 0] for i in range(ns)] + [co["y0"][i] for i in range(ns)]
    cols += (
        [co["Dt"][j] for j in range(1, m)]
        + [co["h"][i, j] for j in range(1, m) for i in range(ns)]
        + list(g[2:])
    )
    assert len(cols) == n_rows(ns, m, nsig) and sig.shape[0] == nsig
    return to_blocks(cols, n), sig, (ns, m, nsig), zeros_faulted((-(-n // B) * B, 2, n_bins))


def extremes(co, buf):
    """(fmax, fmin) (N, 2) of both rails from the block buffers after a kernel."""
    n, out = co["y0"].shape[1], buf.reshape(buf.shape[0], -1, B)
    mx, mn, W = out[:, R_MX, :].reshape(-1)[:n], out[:, R_MN, :].reshape(-1)[:n], co["W"]
    return np.stack([mx, W - mn], axis=1), np.stack([mn, W - mx], axis=1)


def zeros_faulted(shape) -> np.ndarray:
    """np.zeros whose (lazily zeroed) pages are faulted in here, in one thread (in the
    parallel kernel: ~20x slower)."""
    z = np.zeros(shape)
    z.reshape(-1)[:: _PAGE // 8] = 0.0
    return z


def check_targets(targets, n_bins, n_out):
    """(targets as C-contiguous int64, n_out): the bins themselves by default, else checked."""
    if targets is None:
        targets, n_out = np.arange(n_bins, dtype=np.int64)[:, None], n_bins
    tgt = np.ascontiguousarray(targets, dtype=np.int64)
    if tgt.ndim != 2 or tgt.shape[0] != n_bins or (tgt.size and tgt.max() >= n_out):
        raise ValueError(f"targets must be (n_bins = {n_bins}, n_targets) of outputs < {n_out}")
    return tgt, int(n_out)


def stream(co, signals, bin_of_step, n_bins, targets=None, n_out=None):
    """Sums of max(F, 0)^n (unscaled; a power per station), fmax, fmin on coefficients ``co``
    of :func:`railslosh.engine.stream.stream_coefficients` and track signals (n_signals, K).

    The stations of bin b (``bin_of_step``) are summed, and the sum is added to each output
    ``targets[b, j] >= 0`` (default: output b, i.e. the bins themselves), in the kernel:
    out (N, 2, n_out)."""
    tgt, n_out = check_targets(targets, n_bins, n_out)
    buf, sig, (ns, m, nsig), _ = pack(co, signals, 0)
    n = co["y0"].shape[1]
    scratch = np.zeros((numba.get_num_threads(), B, 2, n_bins))
    res = zeros_faulted((n, 2, int(n_out)))  # (faulted in here: in the kernel ~20x slower)
    old = numba.set_parallel_chunksize(1)  # dynamic scheduling, one block at a time: a core
    try:  # slowed by a neighbour (shared machine) does not hold up the other
        if m == 1 and nsig == 2:
            stream_blocks(buf, ns, sig[0], sig[1], bin_of_step, tgt, scratch, res)
        else:
            tags = (np.empty((0,) * d) for d in (ns, m, nsig))
            stream_blocks_u(buf, *tags, sig, bin_of_step, tgt, scratch, res)
    finally:
        numba.set_parallel_chunksize(old)
    return res, *extremes(co, buf)
