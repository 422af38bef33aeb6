"""The per-lane recursion of the compiled streaming kernels (:mod:`railslosh.engine.kernels`):
the rows of a block buffer and one station's forces, extremes and state update for the B lanes
of a block, per shape (2 or 4 states; one input of two signals, or 1 to 3 inputs of 2 to 6
signals formed in the lane loop).  Inlined functions only (``inline="always"``): the kernels
that compile them, and carry this file's hash (``DEPENDS``), are in :mod:`~railslosh.engine.kernels`
and :mod:`~railslosh.engine.kernels_local`.  A leaf: it imports nothing of the package.

The updates are plain multiply-adds in the numpy fallback's order
(:func:`railslosh.engine.stream._stream_numpy`), so the forces and extremes are bit-identical to
it.
"""

from __future__ import annotations

import numba

BLOCK = 64  # lanes (runs) per block (32 and 128 measured slower)
B = BLOCK
# Rows of a block buffer.  Common rows first (the pow rows come in pairs: the same value
# for the right and the left rail, so that the power loop runs over 2 B contiguous lanes),
# then the transition matrix and the state, then the rows of more inputs and signals.
(
    R_G0,
    R_G1,
    R_HALF,
    R_W,
    R_DT,
    R_N,
    R_N_,
    R_AH,
    R_AH_,
    R_AL,
    R_AL_,
    R_MX,
    R_MN,
    R_FR,
    R_FL,
    R_ACCR,
    R_ACCL,
) = range(17)
R_C = 17  # then: P (the entries P[i, j], j <= i + 1, row by row), h[:, 0] (ns), y (ns),
# Dt[1:], h[:, 1:] (input by input), the gains after g[0, 0], g[0, 1] in (input, signal) order
STATE_DIMS = (2, 4)
MAX_INPUTS = 3
SIGNALS = range(2, 7)


def _p_entries(ns):
    return [(i, j) for i in range(ns) for j in range(min(i + 2, ns))]


@numba.njit(inline="always")
def layout(ns, m, nsig):
    """First rows of h[:, 0], y, Dt[1:], h[:, 1:], the other gains; the row count."""
    h = R_C + ns * (ns + 3) // 2 - 1  # len(_p_entries(ns)) rows of P
    y = h + ns
    d = y + ns
    x = d + m - 1
    g = x + ns * (m - 1)
    return h, y, d, x, g, g + m * nsig - 2


def n_rows(ns, m=1, nsig=2):
    return layout.py_func(ns, m, nsig)[-1]


@numba.njit(inline="always", error_model="numpy")
def _mad(a, b, c):
    """a * b + c, two roundings: the recursion is bit-identical to the numpy fallback."""
    return a * b + c


@numba.njit(inline="always", error_model="numpy")
def _set_force(S, l, fr):  # noqa: E741 (lane)
    """Lane l: right force fr (row FR), left W - fr (row FL), extremes."""
    mx = S[R_MX * B + l]
    mn = S[R_MN * B + l]
    S[R_MX * B + l] = mx if mx > fr else fr
    S[R_MN * B + l] = mn if mn < fr else fr
    S[R_FR * B + l] = fr
    S[R_FL * B + l] = S[R_W * B + l] - fr


@numba.njit(inline="always", error_model="numpy")
def _force(S, l, a, y0):  # noqa: E741 (lane)
    """Lane l: right force F = y0 + Dt a + W/2 (row FR), left W - F (row FL), extremes."""
    _set_force(S, l, _mad(S[R_DT * B + l], a, S[R_HALF * B + l]) + y0)


@numba.njit(inline="always", error_model="numpy")
def _step4(S, kap, ct):
    """One station for the B lanes: forces (rows FR, FL), extremes, state update; 4 states
    in observer form (F = y0 + Dt a + W/2, P lower Hessenberg + one super-diagonal)."""
    P, H = R_C, R_C + 13
    Y = H + 4
    for l in range(B):  # noqa: E741 (lane)
        a = S[R_G0 * B + l] * kap + S[R_G1 * B + l] * ct
        y0 = S[(Y + 0) * B + l]
        y1 = S[(Y + 1) * B + l]
        y2 = S[(Y + 2) * B + l]
        y3 = S[(Y + 3) * B + l]
        _force(S, l, a, y0)
        S[(Y + 0) * B + l] = _mad(
            S[(P + 0) * B + l], y0, _mad(S[(P + 1) * B + l], y1, S[(H + 0) * B + l] * a)
        )
        S[(Y + 1) * B + l] = _mad(
            S[(P + 2) * B + l],
            y0,
            _mad(S[(P + 3) * B + l], y1, _mad(S[(P + 4) * B + l], y2, S[(H + 1) * B + l] * a)),
        )
        S[(Y + 2) * B + l] = _mad(
            S[(P + 5) * B + l],
            y0,
            _mad(
                S[(P + 6) * B + l],
                y1,
                _mad(S[(P + 7) * B + l], y2, _mad(S[(P + 8) * B + l], y3, S[(H + 2) * B + l] * a)),
            ),
        )
        S[(Y + 3) * B + l] = _mad(
            S[(P + 9) * B + l],
            y0,
            _mad(
                S[(P + 10) * B + l],
                y1,
                _mad(
                    S[(P + 11) * B + l], y2, _mad(S[(P + 12) * B + l], y3, S[(H + 3) * B + l] * a)
                ),
            ),
        )


@numba.njit(inline="always", error_model="numpy")
def _step2(S, kap, ct):
    P, H = R_C, R_C + 4
    Y = H + 2
    for l in range(B):  # noqa: E741 (lane)
        a = S[R_G0 * B + l] * kap + S[R_G1 * B + l] * ct
        y0 = S[(Y + 0) * B + l]
        y1 = S[(Y + 1) * B + l]
        _force(S, l, a, y0)
        S[(Y + 0) * B + l] = _mad(
            S[(P + 0) * B + l], y0, _mad(S[(P + 1) * B + l], y1, S[(H + 0) * B + l] * a)
        )
        S[(Y + 1) * B + l] = _mad(
            S[(P + 2) * B + l], y0, _mad(S[(P + 3) * B + l], y1, S[(H + 1) * B + l] * a)
        )


# --- any shape: m inputs of nsig signals, formed in the lane loop ----------------------


@numba.njit(inline="always", error_model="numpy")
def _u(S, l, L, m, nsig, j, s):  # noqa: E741 (lane)
    """Lane l of input j: g[j, 0] s[0] + g[j, 1] s[1] + ..., left to right (0.0 if j >= m)."""
    if j >= m:
        return 0.0
    r = L[4] + j * nsig - 2  # g[j, c] is row r + c, but g[0, 0], g[0, 1]: rows G0, G1
    u = S[(R_G0 if j == 0 else r) * B + l] * s[0] + S[(R_G1 if j == 0 else r + 1) * B + l] * s[1]
    if nsig > 2:
        u = u + S[(r + 2) * B + l] * s[2]
    if nsig > 3:
        u = u + S[(r + 3) * B + l] * s[3]
    if nsig > 4:
        u = u + S[(r + 4) * B + l] * s[4]
    if nsig > 5:
        u = u + S[(r + 5) * B + l] * s[5]
    return u


@numba.njit(inline="always", error_model="numpy")
def _hu(S, l, L, ns, m, i, u0, u1, u2):  # noqa: E741 (lane)
    """h[i, 0] u0, then + h[i, j] u_j (rows L[0] + i, then L[3] + (j - 1) ns + i)."""
    acc = S[(L[0] + i) * B + l] * u0
    if m > 1:
        acc = _mad(S[(L[3] + i) * B + l], u1, acc)
    if m > 2:
        acc = _mad(S[(L[3] + ns + i) * B + l], u2, acc)
    return acc


@numba.njit(inline="always", error_model="numpy")
def _update4(S, l, Y, y0, y1, y2, y3, a0, a1, a2, a3):  # noqa: E741 (lane)
    """Lane l: y_i = P[i, 0] y0 + (P[i, 1] y1 + (... + a_i)) (rows Y + i), a_i = (h u)_i."""
    P = R_C
    S[(Y + 0) * B + l] = _mad(S[(P + 0) * B + l], y0, _mad(S[(P + 1) * B + l], y1, a0))
    S[(Y + 1) * B + l] = _mad(
        S[(P + 2) * B + l], y0, _mad(S[(P + 3) * B + l], y1, _mad(S[(P + 4) * B + l], y2, a1))
    )
    S[(Y + 2) * B + l] = _mad(
        S[(P + 5) * B + l],
        y0,
        _mad(
            S[(P + 6) * B + l], y1, _mad(S[(P + 7) * B + l], y2, _mad(S[(P + 8) * B + l], y3, a2))
        ),
    )
    S[(Y + 3) * B + l] = _mad(
        S[(P + 9) * B + l],
        y0,
        _mad(
            S[(P + 10) * B + l],
            y1,
            _mad(S[(P + 11) * B + l], y2, _mad(S[(P + 12) * B + l], y3, a3)),
        ),
    )


@numba.njit(inline="always", error_model="numpy")
def _step_u(S, ns, m, nsig, s):
    """_step4 / _step2 for m inputs of nsig signals s (ns, m, nsig compile-time constants: the
    rows are constants and the branches fold); the same operations as the numpy fallback."""
    L = layout(ns, m, nsig)
    Y, D = L[1], L[2]
    for l in range(B):  # noqa: E741 (lane)
        u0, u1, u2 = (
            _u(S, l, L, m, nsig, 0, s),
            _u(S, l, L, m, nsig, 1, s),
            _u(S, l, L, m, nsig, 2, s),
        )
        y0 = S[(Y + 0) * B + l]
        y1 = S[(Y + 1) * B + l]
        fr = _mad(S[R_DT * B + l], u0, S[R_HALF * B + l])
        if m > 1:
            fr = _mad(S[D * B + l], u1, fr)
        if m > 2:
            fr = _mad(S[(D + 1) * B + l], u2, fr)
        _set_force(S, l, fr + y0)
        a0 = _hu(S, l, L, ns, m, 0, u0, u1, u2)
        a1 = _hu(S, l, L, ns, m, 1, u0, u1, u2)
        if ns == 4:
            _update4(
                S,
                l,
                Y,
                y0,
                y1,
                S[(Y + 2) * B + l],
                S[(Y + 3) * B + l],
                a0,
                a1,
                _hu(S, l, L, ns, m, 2, u0, u1, u2),
                _hu(S, l, L, ns, m, 3, u0, u1, u2),
            )
        else:
            P = R_C
            S[(Y + 0) * B + l] = _mad(S[(P + 0) * B + l], y0, _mad(S[(P + 1) * B + l], y1, a0))
            S[(Y + 1) * B + l] = _mad(S[(P + 2) * B + l], y0, _mad(S[(P + 3) * B + l], y1, a1))
