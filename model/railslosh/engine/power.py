"""The power x^n (x >= 0, real n per run) of the engine: exp(n log x) with the
exponent/mantissa split done on the bits, a polynomial log of the mantissa, the large part
n e log 2 carried exactly (error-free products) and a polynomial exp on |r| <= log(2)/2, all
in Estrin form -- plain arithmetic that the compiled kernel vectorises (AVX-512 / AVX2: the
binary exponent by packed integer operations on both, ``kernels._exponent_int64`` and
``kernels._exponent_2p52``, the same exact value) and that the numpy fallback runs step by
step.  Relative error < 1e-15 against numpy's ``**``
for x in [1e2, 1e7], n in [1, 10]; x = 0 gives 0, results below ~2.2e-308 are flushed to 0;
meant for n >= 1 (the damage exponents).
"""

from __future__ import annotations

import numpy as np

from railslosh.engine.backend import kernels, use_numba
from railslosh.engine.constants import (
    EXP_C,
    INVLN2,
    K_BIAS,
    LN2_D,
    LN2_HI,
    LN2_LO,
    LN2_TAIL,
    LOG_P,
    MAGIC,
    SPLIT,
    SPLIT42,
    SQRT_HALF_BITS,
    TOP12,
)


def _split(a):
    c = SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def two_prod_err(a, b, p):
    """Exact a*b - p for p = fl(a*b) (Dekker), i.e. what fma(a, b, -p) returns."""
    ah, al = _split(a)
    bh, bl = _split(b)
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl


def pow_constants(n):
    """Per-exponent constants (ah, al): n log 2 = ah + al with ah of 42 bits, so that
    e * ah is exact for every binary exponent e."""
    n = np.asarray(n, dtype=float)
    p = n * LN2_D
    pe = two_prod_err(n, LN2_D, p) + n * LN2_TAIL
    c = SPLIT42 * p
    ah = c - (c - p)
    al = (p - ah) + pe
    return ah, al


def _estrin(x, c):
    """Polynomial sum c_j x^j by Estrin's scheme (the compiled kernels use the same tree)."""
    c = list(c)
    xp = x
    while len(c) > 1:
        nxt = [c[j] + xp * c[j + 1] for j in range(0, len(c) - 1, 2)]
        if len(c) % 2:
            nxt.append(c[-1])
        c = nxt
        if len(c) > 1:
            xp = xp * xp
    return c[0]


def pow_numpy(x, n, ah=None, al=None):
    """x^n for x >= 0 (arrays, broadcast), the algorithm of the compiled kernel in numpy.

    x = 2^e m (m in [sqrt(1/2), sqrt(2)), from the bits), log x = e log 2 + f + f^2 P(f)
    with f = m - 1; y = n log x is carried as p1 + p2 + lo with p1 = e * ah and p2 = n * f
    exact-ish (error-free product), k = round(y / log 2), r = y - k log 2 (Cody-Waite) and
    x^n = 2^k exp(r).  NaN and inf inputs give meaningless results (the stream marks those
    runs NaN).
    """
    x = np.ascontiguousarray(x, dtype=float)
    n = np.asarray(n, dtype=float)
    if ah is None:
        ah, al = pow_constants(n)
    with np.errstate(all="ignore"):
        ix = x.view(np.int64)
        tmp = ix - SQRT_HALF_BITS
        e = tmp >> 52
        f = (ix - (tmp & TOP12)).view(np.float64) - 1.0
        ef = e.astype(np.float64)
        c = (f * f) * _estrin(f, LOG_P)
        p1 = ef * ah
        p2 = n * f
        p2e = two_prod_err(n, f, p2)
        lo = n * c + (ef * al + p2e)
        t = ((p1 + p2) + lo) * INVLN2 + MAGIC
        kf = t - MAGIC
        kb = np.clip(t.view(np.int64) - K_BIAS, 0, 2047)
        r = ((p1 - kf * LN2_HI) + p2) + (lo - kf * LN2_LO)
        return _estrin(r, EXP_C) * (kb << 52).view(np.float64)


def power(x, n, *, backend: str = "auto") -> np.ndarray:
    """x^n (x >= 0) with the engine's algorithm; ``backend`` as for :func:`stream`."""
    x = np.ascontiguousarray(x, dtype=float)
    n = np.ascontiguousarray(np.broadcast_to(n, x.shape), dtype=float)
    if use_numba(backend):
        ah, al = pow_constants(n)
        out = np.empty_like(x)
        kernels().pow_array(x.ravel(), n.ravel(), ah.ravel(), al.ravel(), out.reshape(-1))
        return out
    return pow_numpy(x, n)
