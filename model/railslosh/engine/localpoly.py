"""The damage power by periods: one real power per period and rail, a polynomial per station.

Within a *period* (at most ``PERIOD`` consecutive counted stations of one run), the forces of a
rail lie in [lo, hi]; with the base F0 = (lo + hi) / 2 every station's force is
F = F0 (1 + eps) with |eps| <= m = (hi - lo) / (hi + lo), and

    sum_k F_k^n = F0^n sum_k (1 + eps_k)^n  ~=  F0^n sum_k p(eps_k),

where p is the degree-``DEGREE`` polynomial that interpolates (1 + eps)^n at the Chebyshev
points of [-delta, delta] (per run: the coefficients depend on n).  Its error is the
interpolation remainder: for |eps| <= delta

    |(1 + eps)^n - p(eps)| <= |C(n, K+1)| M delta^(K+1) / 2^K,
    M = max over |xi| <= delta of (1 + xi)^(n-K-1),

(K = ``DEGREE``; f^(K+1) = (K+1)! C(n, K+1) (1 + xi)^(n-K-1), and the node polynomial is at most
delta^(K+1) / 2^K on the interval), i.e. relative to the term, (1 + eps)^n >= (1 - delta)^n,

    rel <= |C(n, K+1)| M delta^(K+1) / (2^K (1 - delta)^n).

:func:`radius` chooses per run the largest delta (at most ``MAX_RADIUS``) with rel <= ``TOL``; a
period is summed by the polynomial only if m <= delta (and lo > 0), otherwise by a power per
station (the fallback): so every term, and so every bin sum (of positive terms), is within
``TOL`` (plus a few rounding errors, ~1e-15) of the per-station sum.  ``TOL`` = 1e-13 is far
inside the 1e-9 the damage needs, and inside the 1e-12 to which the per-station numpy fallback
and the compiled kernels are held to agree.  An integer n <= K has C(n, K+1) = 0: p is exact
and delta is ``MAX_RADIUS``.  The compiled kernels are in :mod:`railslosh.engine.kernels_local`;
docs/engine.md has the measurements (share of periods that fall back, speed).
"""

from __future__ import annotations

import functools

import numpy as np

DEGREE = 11  # K: Horner steps per station and rail
PERIOD = 16  # stations per period (at most): a base power per 16 stations and rail
TOL = 1e-13  # relative truncation error allowed per term
MAX_RADIUS = 0.3
# rounding allowance ROUNDING K u ((1 + delta) / (1 - delta))^n (the measured error is < 1/4 of it)
ROUNDING = 4.0


def _binom_abs(n, k):
    """|C(n, k)| for real n (arrays), integer k."""
    c = np.ones_like(n)
    for i in range(k):
        c = c * (n - i) / (i + 1)
    return np.abs(c)


def bound(n, delta, degree=DEGREE):
    """Relative error bound of p on [-delta, delta]: the truncation (module docstring) plus an
    allowance for the rounding of the coefficients and of Horner's scheme, ~K u sum_k |c_k|
    delta^k relative to (1 - delta)^n, sum_k |c_k| delta^k ~ (1 + delta)^n."""
    n, delta = np.asarray(n, dtype=float), np.asarray(delta, dtype=float)
    k = degree
    q = n - k - 1
    M = np.where(q <= 0, (1.0 - delta) ** q, (1.0 + delta) ** q)
    trunc = _binom_abs(n, k + 1) * M * delta ** (k + 1) / (2.0**k * (1.0 - delta) ** n)
    return trunc + ROUNDING * k * 2.0**-53 * ((1.0 + delta) / (1.0 - delta)) ** n


def radius(n, degree=DEGREE, tol=TOL):
    """Per run a delta <= MAX_RADIUS with bound(n, delta) <= tol: the truncation and the
    rounding term each kept below tol / 2, both in closed form -- for K + 1 >= n the truncation
    is |C(n, K+1)| (delta / (1 - delta))^(K+1) / 2^K, and the rounding term is below tol / 2 for
    delta <= tanh(log(X) / (2 n)), X = tol / (2 ROUNDING K u); runs with n > K + 1 (none for
    K >= 9 and the damage exponents <= 10) by bisection."""
    n = np.asarray(n, dtype=float)
    k = degree
    c = _binom_abs(n, k + 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (0.5 * tol * 2.0**k / c) ** (1.0 / (k + 1))  # inf where C = 0 (integer n <= K)
        d_trunc = np.where(np.isfinite(z), z / (1.0 + z), 1.0)
    d_round = np.tanh(np.log(0.5 * tol / (ROUNDING * k * 2.0**-53)) / (2.0 * n))
    d = np.minimum(np.minimum(d_trunc, d_round), MAX_RADIUS)
    big = n > k + 1
    if np.any(big):
        lo, hi = np.zeros(int(big.sum())), np.full(int(big.sum()), MAX_RADIUS)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            good = bound(n[big], mid, k) <= tol
            lo, hi = np.where(good, mid, lo), np.where(good, hi, mid)
        d[big] = lo
    return d


@functools.cache
def _cheb_to_monomial(degree):
    """M (K+1, K+1) with monomial coefficients b = M a of the Chebyshev series sum a_j T_j(t)."""
    k = degree + 1
    cols = [np.polynomial.chebyshev.cheb2poly(np.eye(k)[j]) for j in range(k)]
    return np.stack([np.pad(c, (0, k - c.size)) for c in cols], axis=1)


@functools.cache
def _nodes_to_monomial(degree):
    """Two (K+1, K+1) factors: values at the Chebyshev points -> Chebyshev coefficients (which
    decay fast) -> monomial coefficients in t = eps / delta (applied in this order: their product
    has entries ~2^K that would cancel, ~1e-13)."""
    k = degree + 1
    t = np.cos(np.pi * (np.arange(k) + 0.5) / k)
    T = np.polynomial.chebyshev.chebvander(t, degree) * (2.0 / k)  # T_j(t_i)
    T[:, 0] *= 0.5
    return T, _cheb_to_monomial(degree).T


def coefficients(n, delta, degree=DEGREE):
    """(N, K+1) monomial coefficients c_k (in eps) of the interpolant of (1 + eps)^n at the
    Chebyshev points of [-delta, delta], per run."""
    n = np.asarray(n, dtype=float).reshape(-1)
    delta = np.asarray(delta, dtype=float).reshape(-1)
    k = degree + 1
    t = np.cos(np.pi * (np.arange(k) + 0.5) / k)  # Chebyshev points of the first kind
    f = (1.0 + delta[:, None] * t[None, :]) ** n[:, None]  # (N, K+1)
    T, M = _nodes_to_monomial(degree)
    a = np.einsum("ij,jk->ik", f, T)  # (einsum: no BLAS threads for these small products)
    return np.einsum("ij,jk->ik", a, M) / delta[:, None] ** np.arange(k)


def evaluate(c, eps):
    """p(eps) in the kernels' order (numpy, for tests): Horner in eps^2 for the even and the odd
    coefficients, p = even + eps odd."""
    e2 = eps * eps
    even, odd = c[..., 0::2], c[..., 1::2]
    pe, po = even[..., -1], odd[..., -1]
    for j in range(even.shape[-1] - 2, -1, -1):
        pe = pe * e2 + even[..., j]
    for j in range(odd.shape[-1] - 2, -1, -1):
        po = po * e2 + odd[..., j]
    return po * eps + pe
