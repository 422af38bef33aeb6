"""The batched transition-matrix recursion.

Two entry points, both over N runs at once on one track grid:

* :func:`railslosh.engine.history.history` keeps every output at every station (N x 3 x K)
  -- for single scenarios, figures and tests (the reference path);
* :func:`stream` keeps nothing per station: it accumulates the damage
  sums (F / n_wheels)^n of both rails into a few bins per run, and the force
  extremes, so a study's memory is bounded by N x bins, not N x stations.

The inputs of run i at station k are u_ijk = sum_c gains_ijc signals_ck (per-run gains
times track signals shared by all runs, :mod:`railslosh.excitation`), formed on the fly: the
lateral acceleration a = v^2 kappa - (g / e) u from curvature and cant, and the inputs of the
track irregularities where a study has them (any number of inputs and signals; the compiled
kernels take up to 3 inputs of up to 6 signals, other shapes fall back to numpy with a logged
warning).

``stream`` has a compiled kernel (numba, :mod:`railslosh.engine.kernels`, for 1-3 inputs and
2-6 signals) and a pure-numpy fallback that performs the same operations in the same order
-- the forces and
extremes are bit-identical, the bins agree to ~1e-15 (the kernel's polynomials use
fused multiply-adds); select with ``backend="numba" | "numpy" | "auto"`` (``auto``:
numba unless it is missing or ``RAILSLOSH_NO_NUMBA`` is set).

The streaming formulation (both backends)
-----------------------------------------
1. The first-order-hold recursion x_{k+1} = Phi x_k + G0 a_k + G1 a_{k+1} is rewritten
   without a_{k+1} in the shifted state x~_k = x_k - G1 a_k (an exact identity; for
   zero-order hold G1 = 0 and x~ = x):

       x~_{k+1} = Phi x~_k + H u_k,          H  = Phi G1 + G0,
       F_k      = Cf . x~_k + Dt u_k + W/2,  Dt = Cf . G1 + Df.

2. The state is changed to observer coordinates y = T^-1 x~ (:func:`observer_form`:
   Householder reflections, i.e. orthogonal, and one scaling) in which the force row is
   e_0 and P = T^-1 Phi T is lower Hessenberg with one super-diagonal:

       y_{k+1} = P y_k + h u_k,   F_k = y_0,k + Dt u_k + W/2,

   13 instead of 16 + 4 products per step for 4 states.  Phi, G0, G1 are the exact
   (matrix-exponential) discretisation of :func:`railslosh.dynamics.discretise`, untouched;
   tests compare the forces with :func:`history` (agreement ~1e-13 relative).

3. The left force is W - F_k; its extremes are W - (the extremes of F_k), which equals
   tracking W - F_k exactly because rounding is monotone.

4. (max(F, 0) scale)^n = max(F, 0)^n scale^n: the kernel sums max(F, 0)^n and the bins
   are multiplied by scale^n at the end (one rounding, ~1e-16 relative).

The power x^n (x >= 0, non-integer n per run) is :mod:`railslosh.engine.power`.  A run whose
forces become non-finite (an unstable system) gets NaN bins and extremes.

5. The compiled path with ``power="local"`` (the default, ``"auto"``, chooses per instruction
   set from a measured table, ``DAMAGE_METHOD``: see docs/engine.md) sums the powers by
   periods of up to 16 stations: one real power per period and rail and a polynomial in
   F / F0 - 1 per station, with a proven error bound of 1e-13 relative per term, and a power
   per station for the
   periods where the bound does not hold, or for whole blocks of runs where too many periods
   fail it (:mod:`railslosh.engine.localpoly`, docs/engine.md);
   the bins agree with the per-station sums (``power="station"``, and the numpy fallback,
   which always has a power per station) to ~1e-13.
"""

from __future__ import annotations

import contextlib
import logging
import time

import numpy as np

from railslosh.dynamics import Discrete, System
from railslosh.engine.backend import BACKENDS, kernels, kernels_local, numba_available, use_numba
from railslosh.engine.observer import observer_form
from railslosh.engine.power import pow_constants, pow_numpy

__all__ = [
    "BACKENDS",
    "POWERS",
    "forces",
    "numba_available",
    "stream",
    "stream_coefficients",
    "sum_into_targets",
]
POWERS = ("auto", "local", "station")
# The compiled kernels' damage method per instruction set, chosen by measurement: the faster of
# the two on the benchmark's cases, timed interleaved in one process (docs/engine.md, "Which is
# the default"; benchmarks/results/engine.json, "damage_method").  Both keep the damage within
# 1e-13 of the per-station sums.
#: the default of power="auto" per instruction set (docs/engine.md, "Which method"): the
#: power per station everywhere -- by periods is 13-27 % faster on AVX2's smooth tracks, but
#: its block switch makes a run's damage depend (in its last bits) on the runs that share its
#: block, i.e. on the study's chunk_size, and it compiles ~15 s per kernel shape
DAMAGE_METHOD = {"avx512": "station", "avx2": "station", "other": "station"}
log = logging.getLogger(__name__)


def _col(D: np.ndarray, j: int) -> np.ndarray:
    return np.asarray(D[..., j], dtype=float)


def stream_coefficients(system: System, disc: Discrete, x0, excitation, exponent, scale) -> dict:
    """Per-run coefficients of the streaming formulation in the coordinates of
    :func:`railslosh.engine.observer.observer_form` (F = y_0 + Dt . u + W/2), runs last:
    per-run scalars (N,), gains (m, n_signals, N), Dt (m, N), P (n, n, N), h (n, m, N) and
    y0 (n, N)."""
    n = x0.shape[0]
    m = system.n_inputs
    Phi = np.asarray(disc.Phi, dtype=float)
    Cf = np.asarray(system.Cz[:, 0, :], dtype=float)
    W = np.broadcast_to(np.asarray(system.total_weight, dtype=float), (n,))
    expo = np.broadcast_to(np.asarray(exponent, dtype=float), (n,))
    sc = np.broadcast_to(np.asarray(scale, dtype=float), (n,))
    u0 = excitation.at(0)
    ah, al = pow_constants(expo)
    xt0 = np.asarray(x0, dtype=float)
    P, Ti = observer_form(Phi, Cf)
    h = np.empty((Ti.shape[0], m, n))
    Dt = np.empty((m, n))
    for j in range(m):  # input by input: the same operations for any m
        G0, G1 = (np.ascontiguousarray(D[..., j], dtype=float) for D in (disc.G0, disc.G1))
        H = np.einsum("nij,nj->ni", Phi, G1) + G0  # x~_{k+1} = Phi x~_k + H u_k
        xt0 = xt0 - G1 * u0[:, j, None]  # x~_0 = x_0 - G1 u_0
        h[:, j] = (Ti * H.T[None, :, :]).sum(axis=1)
        Dt[j] = _col(system.Dz[:, 0, :], j) + np.einsum("nj,nj->n", Cf, G1)
    y0 = (Ti * xt0.T[None, :, :]).sum(axis=1)
    return {
        "gains": np.ascontiguousarray(np.moveaxis(excitation.gains, 0, -1)),
        "half": 0.5 * W,
        "W": W,
        "Dt": Dt,
        "P": P,
        "h": h,
        "y0": y0,
        "Ti": Ti,
        "n": expo,
        "ah": ah,
        "al": al,
        "sc": sc,
    }


def _inputs(gains: np.ndarray, s: np.ndarray) -> np.ndarray:
    """u (m, N) = sum_c gains[:, c] s[c], left to right (the kernels' order)."""
    u = gains[:, 0] * s[0]
    for c in range(1, s.shape[0]):
        u = u + gains[:, c] * s[c]
    return u


def observer_step(P, h, y, u) -> np.ndarray:
    """y_{k+1} = P y_k + h u_k in observer form (P lower Hessenberg with one
    super-diagonal), per run: P (n, n, N), h (n, m, N), y (n, N), u (m, N); the inputs
    first, then the state from the super-diagonal down (the kernels' order)."""
    ns, m = y.shape[0], u.shape[0]
    yn = np.empty_like(y)
    for i in range(ns):
        acc = h[i, 0] * u[0]
        for j in range(1, m):
            acc = h[i, j] * u[j] + acc
        for j in range(min(i + 1, ns - 1), -1, -1):
            acc = P[i, j] * y[j] + acc
        yn[i] = acc
    return yn


def _stream_numpy(co, signals, bin_of_step, n_bins, forces=False):
    """The streaming recursion in numpy (any state and input dimension), the same operations
    in the same order as the compiled kernel (so forces and extremes are bit-identical):
    bins of max(F, 0)^n (unscaled), fmax, fmin; ``forces=True`` also returns the right-rail
    forces (N, K) -- for tests only."""
    y = co["y0"].copy()
    ns, n = y.shape
    K = signals.shape[1]
    bins = np.zeros((n, 2, n_bins))
    mx = np.full(n, -np.inf)
    mn = np.full(n, np.inf)
    P, h, Dt, half, W = co["P"], co["h"], co["Dt"], co["half"], co["W"]
    g, e, ah, al = co["gains"], co["n"], co["ah"], co["al"]
    m = Dt.shape[0]
    out = np.empty((n, K)) if forces else None
    with np.errstate(over="ignore", invalid="ignore"):  # unstable runs overflow (marked NaN)
        for k in range(K):
            u = _inputs(g, signals[:, k])
            fr = Dt[0] * u[0] + half
            for j in range(1, m):
                fr = Dt[j] * u[j] + fr
            fr = fr + y[0]
            mx = np.maximum(mx, fr)
            mn = np.minimum(mn, fr)
            if forces:
                out[:, k] = fr
            b = bin_of_step[k]
            if b >= 0:
                fl = W - fr
                bins[:, 0, b] += pow_numpy(np.where(fr > 0.0, fr, 0.0), e, ah, al)
                bins[:, 1, b] += pow_numpy(np.where(fl > 0.0, fl, 0.0), e, ah, al)
            y = observer_step(P, h, y, u)
    fmax = np.stack([mx, W - mn], axis=1)
    fmin = np.stack([mn, W - mx], axis=1)
    if forces:
        return bins, fmax, fmin, out
    return bins, fmax, fmin


def sum_into_targets(bins: np.ndarray, targets, n_out: int) -> np.ndarray:
    """(..., n_bins) -> (..., n_out): out[..., t] = sum over (b, j) with targets[b, j] == t of
    bins[..., b] (a sparse matrix product; the compiled kernel adds them as it goes)."""
    from scipy.sparse import csr_matrix

    tgt = np.asarray(targets, dtype=np.int64)
    if tgt.ndim != 2 or tgt.shape[0] != bins.shape[-1] or (tgt.size and tgt.max() >= n_out):
        raise ValueError(
            f"targets must be (n_bins = {bins.shape[-1]}, n_targets) of outputs < {n_out}"
        )
    b, _ = np.nonzero(tgt >= 0)
    M = csr_matrix((np.ones(b.size), (b, tgt[tgt >= 0])), shape=(tgt.shape[0], int(n_out)))
    flat = bins.reshape(-1, bins.shape[-1])
    return np.asarray(flat @ M).reshape(*bins.shape[:-1], int(n_out))


def forces(system: System, disc: Discrete, x0, excitation) -> np.ndarray:
    """Right-rail forces (N, K) of the streaming formulation (numpy; tests and checks only:
    it allocates N x K)."""
    co = stream_coefficients(system, disc, x0, excitation, 1.0, 1.0)
    K = excitation.n_stations
    return _stream_numpy(co, excitation.signals, np.full(K, -1, dtype=np.int64), 0, forces=True)[3]


def damage_method(isa: str | None = None) -> str:
    """The damage method ``power="auto"`` uses on the compiled path: ``DAMAGE_METHOD`` of the
    instruction set the kernels are built for (:func:`railslosh.engine.isa.target_isa`)."""
    if isa is None:
        from railslosh.engine.isa import target_isa

        isa = target_isa()
    return DAMAGE_METHOD.get(isa, "station")


def _compiled(module) -> int:
    """How many compiled specialisations the module's numba dispatchers hold."""
    return sum(len(v.overloads) for v in vars(module).values() if hasattr(v, "overloads"))


@contextlib.contextmanager
def _first_use(module, co, method: str):
    """Log once per kernel shape (in this process) that it was compiled, or loaded from
    numba's cache, and how long the call took with it: a cold first call is mostly the
    compilation (docs/engine.md)."""
    before = _compiled(module)
    t0 = time.perf_counter()
    yield
    if _compiled(module) > before:
        ns, m, nsig = co["y0"].shape[0], *co["gains"].shape[:2]
        log.info(
            "engine: compiled (or loaded from numba's cache) the kernel for %d states, %d "
            "inputs of %d signals, damage %s; this first call took %.1f s for %d runs",
            ns,
            m,
            nsig,
            method,
            time.perf_counter() - t0,
            co["n"].size,
        )


def stream(
    system: System,
    disc: Discrete,
    x0,
    excitation,
    exponent,
    scale,
    bin_of_step,
    n_bins,
    *,
    backend: str = "auto",
    power: str = "auto",
    info: dict | None = None,
    targets=None,
    n_out: int | None = None,
):
    """Streaming damage accumulation.

    Returns ``bins`` (N, 2, n_bins): sum over the stations k with bin_of_step[k] == b of
    (max(F_k, 0) * scale)^exponent for the right (0) and left (1) rail; and ``fmax``,
    ``fmin`` (N, 2): the force extremes over all stations.  Memory: O(N x (n^2 + n_bins)),
    independent of the number of stations.

    ``targets`` (n_bins, n_targets) int, with ``n_out``: instead of the bins, (N, 2, n_out)
    sums of the bins into outputs, out[..., t] = sum of bins b with targets[b, j] == t (for
    the damage, the segments each bin feeds, one per wheel: -1 where a wheel feeds none).  The
    compiled per-station kernel adds them as it goes (no (N, 2, n_bins) array); the other
    paths sum the bins afterwards.

    ``power``: how the compiled kernel sums the powers, ``"station"`` (a power per station),
    ``"local"`` (by periods, item 5 of the module docstring: ~15 s more to compile per kernel
    shape) or ``"auto"`` (the default: the one measured faster on the instruction set the
    kernels are built for, :func:`damage_method`); the numpy fallback always has a power per
    station.  ``info``, if a dict, receives ``damage_power``
    (the method used) and, for ``"local"``, ``periods`` (rail-periods of all runs) and
    ``fallback`` (how many of them had a power per station).
    """
    if power not in POWERS:
        raise ValueError(f"power must be one of {POWERS}")
    numba = use_numba(backend)
    if power == "auto":
        power = damage_method() if numba else "station"
    signals = np.ascontiguousarray(excitation.signals, dtype=float)
    bin_of_step = np.ascontiguousarray(bin_of_step, dtype=np.int64)
    n_bins = int(n_bins)
    co = stream_coefficients(system, disc, x0, excitation, exponent, scale)
    used = "station"
    if numba and kernels().supports(co) and power == "local":
        with _first_use(kernels_local(), co, "by periods"):
            bins, fmax, fmin, fails = kernels_local().stream(
                co, signals, bin_of_step, n_bins, targets, n_out
            )
        targets = None  # summed into their targets in the kernel
        used = "local"
        if info is not None:
            info["periods"] = 2 * co["n"].size * kernels_local().n_periods(bin_of_step)
            info["fallback"] = int(fails.sum())
    elif numba and kernels().supports(co):
        with _first_use(kernels(), co, "per station"):
            bins, fmax, fmin = kernels().stream(co, signals, bin_of_step, n_bins, targets, n_out)
        targets = None  # summed into their targets in the kernel
    else:
        if numba:
            ns, m, nsig = co["y0"].shape[0], *co["gains"].shape[:2]
            log.warning(
                "engine.stream: no compiled kernel for %d states, %d inputs of %d signals (the "
                "kernels take %s states, 1-%d inputs of %d-%d signals): %d runs in numpy, "
                "~250 x slower",
                ns,
                m,
                nsig,
                "/".join(map(str, kernels().STATE_DIMS)),
                kernels().MAX_INPUTS,
                kernels().SIGNALS[0],
                kernels().SIGNALS[-1],
                co["n"].size,
            )
        bins, fmax, fmin = _stream_numpy(co, signals, bin_of_step, n_bins)
    if targets is not None:
        bins = sum_into_targets(bins, targets, n_out)
    if info is not None:
        info["damage_power"] = used
    sc = co["sc"]
    if np.any(sc != 1.0):  # (F scale)^n = F^n scale^n
        bins *= (sc ** co["n"])[:, None, None]
    bad = ~(np.isfinite(fmax).all(axis=1) & np.isfinite(fmin).all(axis=1))
    if bad.any():  # non-finite forces (unstable run): the power of inf/NaN is not meaningful
        bins[bad] = np.nan
        fmax[bad] = np.nan
        fmin[bad] = np.nan
    return bins, fmax, fmin
