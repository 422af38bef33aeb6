"""SALib's first- and total-order Sobol estimators, vectorised over many outputs.

``Y`` has one row per run in SALib's Saltelli/Sobol design order and one column per
output.  For N base samples and d parameters the design (``SALib.sample.sobol.sample``
with ``calc_second_order=False``) has N (d + 2) rows: per base sample the block
A, AB_1, ..., AB_d, B (with second order: A, AB_1..AB_d, BA_1..BA_d, B; step 2 d + 2).

The numbers are SALib 1.6's (``SALib.analyze.sobol``), column by column:

* each column is first standardised with its mean and standard deviation (ddof 0) over
  all runs, ``y = (Y - mean) / std``;
* ``S1_j = mean(B (AB_j - A)) / var([A; B])`` (Saltelli et al. 2010),
  ``ST_j = mean((A - AB_j)^2) / 2 / var([A; B])`` (Jansen 1999), with SALib's guards:
  0 if ``ptp([A; B]) <= eps`` or ``var([A; B]) <= eps``;
* bootstrap: one index matrix ``r`` of shape (N, R) drawn as SALib draws it, resample k
  takes rows ``r[:, k]`` of A, AB_j and B; the CI half-width is
  ``norm.ppf(0.5 + conf_level / 2) * std_k(S_k, ddof=1)``.

The bootstrap is a matrix product: a resample mean is ``counts_k @ f / N`` with
``counts_k[n]`` how often row n occurs in resample k, so all outputs and resamples are
evaluated with BLAS in blocks of bounded size.  Columns whose variation is at rounding
level (see :func:`zero_variance`) get indices 0 and are flagged; SALib would divide by a
zero standard deviation there.  See docs/field.md.

Each output is worked on as one contiguous row of its runs (:func:`rows_of`), so that every
mean is NumPy's 1-D (pairwise) sum as in SALib, and standardised once for all its numbers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from railslosh.errors import StudyError

EPS = np.finfo(float).eps
MAX_ELEMENTS = 1 << 22  # float64 elements per work block (32 MB)


class Pieces(NamedTuple):
    """Estimator pieces in the units of Y (squared): S1 = V1 / V and ST = VT / V per column."""

    V1: np.ndarray  #: (m, d) mean((B - mean Y) (AB_j - A)), 0 where the column is degenerate
    VT: np.ndarray  #: (m, d) mean((A - AB_j)^2) / 2
    V: np.ndarray  #: (m,) var([A; B]), SALib's normalising variance
    degenerate: np.ndarray  #: (m,) True where SALib's guards give indices 0


def _as_2d(Y) -> tuple[np.ndarray, bool]:
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 1:
        return Y[:, None], True
    if Y.ndim != 2:
        raise StudyError(f"Y must have shape (runs,) or (runs, outputs), got {Y.shape}")
    return Y, False


def _step(d: int, calc_second_order: bool) -> int:
    return 2 * d + 2 if calc_second_order else d + 2


def n_base(n_runs: int, d: int, calc_second_order: bool = False) -> int:
    """Number of base samples N of a design with ``n_runs`` rows (StudyError if it does not fit)."""
    step = _step(d, calc_second_order)
    if d < 1 or n_runs % step or n_runs < 2 * step:
        raise StudyError(
            f"{n_runs} runs are not a Saltelli/Sobol design for {d} parameters "
            f"(need N ({'2 d + 2' if calc_second_order else 'd + 2'}) = N x {step} rows, N >= 2)"
        )
    return n_runs // step


def split(Y, d: int, calc_second_order: bool = False):
    """A (N, m), B (N, m) and AB (d, N, m) of a design-ordered Y (as SALib separates them)."""
    Y, _ = _as_2d(Y)
    step = _step(d, calc_second_order)
    n_base(Y.shape[0], d, calc_second_order)
    A = Y[0::step]
    B = Y[step - 1 :: step]
    AB = np.stack([Y[j + 1 :: step] for j in range(d)])
    return A, B, AB


ROW_ELEMENTS = 1 << 17  # float64 elements per block of columns held as rows (1 MB)


def rows_of(Y) -> np.ndarray:
    """Y (runs, outputs) as contiguous rows (outputs, runs), transposed in cache-sized tiles:
    the layout the ``transposed=True`` forms of the functions below take."""
    Y, _ = _as_2d(Y)
    n, m = Y.shape
    out = np.empty((m, n))
    tile = 256
    for a in range(0, m, tile):
        for b in range(0, n, tile):
            out[a : a + tile, b : b + tile] = Y[b : b + tile, a : a + tile].T
    return out


def _prepare(Y, transposed: bool) -> np.ndarray:
    """Y as 2-D (rows if ``transposed``); StudyError unless every value is finite."""
    Y = np.asarray(Y, dtype=float) if transposed else _as_2d(Y)[0]
    if Y.ndim != 2:
        raise StudyError(f"transposed Y must have shape (outputs, runs), got {Y.shape}")
    lo, hi = Y.min(initial=np.inf), Y.max(initial=-np.inf)  # NaN propagates: not finite
    if not (np.isfinite(lo) and np.isfinite(hi)):
        bad = np.flatnonzero(~np.all(np.isfinite(Y), axis=0 if transposed else 1))
        raise StudyError(
            f"Y has NaN or infinite values in {bad.size} of {Y.shape[transposed]} runs "
            f"(first: run {int(bad[0])}); Sobol indices need every run of the design"
        )
    return Y


def _row_blocks(Y: np.ndarray, transposed: bool = False):
    """(a, b, rows): outputs a..b-1 as a fresh contiguous (b - a, runs) array, a few at a time,
    so that every reduction along an output is NumPy's 1-D (pairwise) one and stays in cache."""
    m, n = Y.shape if transposed else Y.shape[::-1]
    width = max(1, ROW_ELEMENTS // max(n, 1))
    for a in range(0, m, width):
        b = min(a + width, m)
        # always a copy: the rows are standardised in place, and ascontiguousarray would
        # return a view of a single column (the caller's Y, e.g. a prefix of the design)
        yield a, b, (Y[a:b].copy() if transposed else np.array(Y[:, a:b].T, order="C"))


def _standardise_rows(yt: np.ndarray):
    """In place: rows yt (w, runs) become SALib's (Y - Y.mean()) / Y.std(); zero rows 0.

    Returns (mean, std (1 where zero), zero) with ``zero``: ``ptp <= 4 eps max|Y|`` or std 0,
    the std being SALib's (np.std of the 1-D column: sqrt(sum((Y - mean)^2) / n))."""
    hi, lo = yt.max(axis=1), yt.min(axis=1)
    mu = yt.mean(axis=1)
    yt -= mu[:, None]
    sd = np.sqrt(np.add.reduce(yt * yt, axis=1) / yt.shape[1])
    zero = (hi - lo <= 4 * EPS * np.maximum(np.abs(hi), np.abs(lo))) | (sd == 0)
    sd = np.where(zero, 1.0, sd)
    yt /= sd[:, None]
    yt[zero] = 0.0
    return mu, sd, zero


def zero_variance(Y) -> np.ndarray:
    """True for columns that are constant up to rounding: ``ptp <= 4 eps max|Y|`` (or std 0)."""
    Y, _ = _as_2d(Y)
    zero = [_standardise_rows(yt)[2] for _, _, yt in _row_blocks(Y)]
    return np.concatenate(zero) if zero else np.zeros(0, dtype=bool)


def standardise(Y) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """SALib's ``(Y - Y.mean()) / Y.std()`` per column: (y, mean, std, zero); zero columns -> 0.

    The sums run along each column as NumPy sums a 1-D array (pairwise), so ``y`` is
    SALib's to the last bit even for badly conditioned columns (large mean, small spread)."""
    Y = _prepare(Y, False)
    m = Y.shape[1]
    y = np.empty(Y.shape)
    mu, sd, zero = np.empty(m), np.empty(m), np.empty(m, dtype=bool)
    for a, b, yt in _row_blocks(Y):
        mu[a:b], sd[a:b], zero[a:b] = _standardise_rows(yt)
        y[:, a:b] = yt.T
    return y, mu, sd, zero


def _column_blocks(m: int, per_column: int, max_elements: int):
    width = max(1, int(max_elements // max(per_column, 1)))
    return [(a, min(a + width, m)) for a in range(0, m, width)]


def first_total_pieces(
    Y, d: int, calc_second_order: bool = False, *, transposed: bool = False
) -> tuple[np.ndarray, np.ndarray, Pieces]:
    """S1, ST (n_outputs, d) and the :class:`Pieces` of every output, in one pass over Y.

    Each output is standardised once (SALib's numbers, see :func:`standardise`); the
    indices are ``num / var`` on the standardised output, the pieces the same in the
    (squared) units of Y.  ``transposed``: Y is given as rows (outputs, runs), see
    :func:`rows_of`.  Every mean runs along a contiguous row: NumPy's 1-D (pairwise) sum."""
    Y = _prepare(Y, transposed)
    m, n_runs = Y.shape if transposed else Y.shape[::-1]
    n_base(n_runs, d, calc_second_order)
    step = _step(d, calc_second_order)
    S1, ST, V1, VT = (np.zeros((m, d)) for _ in range(4))
    V, bad = np.zeros(m), np.zeros(m, dtype=bool)
    for a, b, yt in _row_blocks(Y, transposed):
        _, sd, zero = _standardise_rows(yt)
        y3 = yt.reshape(b - a, -1, step)  # (w, N, step): A, AB_1..AB_d, [BA_1..BA_d,] B
        At, Bt = np.ascontiguousarray(y3[:, :, 0]), np.ascontiguousarray(y3[:, :, step - 1])
        diff = np.ascontiguousarray(y3[:, :, 1 : d + 1].transpose(0, 2, 1)) - At[:, None, :]
        AuB = np.concatenate((At, Bt), axis=1)
        var = np.var(AuB, axis=1)
        deg = (np.ptp(AuB, axis=1) <= EPS) | (var <= EPS) | zero
        num1 = np.mean(Bt[:, None, :] * diff, axis=2)  # (w, d)
        numT = 0.5 * np.mean(np.square(diff, out=diff), axis=2)  # (A - AB)^2 = (AB - A)^2
        ok, s2 = ~deg[:, None], (sd * sd)[:, None]
        den = np.where(ok, var[:, None], 1.0)
        S1[a:b], ST[a:b] = np.where(ok, num1 / den, 0.0), np.where(ok, numT / den, 0.0)
        V1[a:b], VT[a:b] = np.where(ok, num1 * s2, 0.0), np.where(ok, numT * s2, 0.0)
        V[a:b] = np.where(deg, 0.0, var * s2[:, 0])
        bad[a:b] = deg
    return S1, ST, Pieces(V1, VT, V, bad)


def sobol_pieces(
    Y, d: int, calc_second_order: bool = False, *, max_elements: int = MAX_ELEMENTS
) -> Pieces:
    """The estimator pieces of every column, in the (squared) units of Y."""
    return first_total_pieces(Y, d, calc_second_order)[2]


def sobol_first_total(
    Y, d: int, calc_second_order: bool = False, *, max_elements: int = MAX_ELEMENTS
) -> tuple[np.ndarray, np.ndarray]:
    """S1 and ST, each (n_outputs, d) (or (d,) for a 1-D Y), equal to SALib's per column."""
    _, squeeze = _as_2d(Y)
    S1, ST, _ = first_total_pieces(Y, d, calc_second_order)
    return (S1[0], ST[0]) if squeeze else (S1, ST)


def resample_index(N: int, num_resamples: int, seed=None) -> np.ndarray:
    """The (N, num_resamples) bootstrap row indices: ``np.random.default_rng(seed)
    .integers(N, size=(N, R))``, seeded for every seed (0 and None as 0).

    These are SALib 1.6's rows when it is given ``np.random.default_rng(seed)`` as its seed,
    as :func:`railslosh.study.methods.sobol.indices` does (SALib itself seeds only a truthy
    int seed and otherwise draws from NumPy's legacy global state, which this project never
    relies on: every bootstrap of a study is reproducible)."""
    if num_resamples < 2:
        raise StudyError(f"num_resamples must be >= 2 for a bootstrap CI, got {num_resamples}")
    return np.random.default_rng(int(seed or 0)).integers(N, size=(N, num_resamples))


def _counts(r: np.ndarray, k0: int, k1: int) -> np.ndarray:
    """(k1 - k0, N) multiplicities of the rows in resamples k0..k1-1."""
    N = r.shape[0]
    kc = k1 - k0
    flat = (r[:, k0:k1].T + (np.arange(kc) * N)[:, None]).ravel()
    return np.bincount(flat, minlength=kc * N).reshape(kc, N).astype(float)


def _z(conf_level: float) -> float:
    if not 0 < conf_level < 1:
        raise StudyError(f"conf_level must lie in (0, 1), got {conf_level}")
    from scipy.special import ndtri  # = scipy.stats.norm.ppf, without importing scipy.stats

    return float(ndtri(0.5 + conf_level / 2))


def _refine_variance(var, e1, A, B, r) -> None:
    """In place: SALib's two-pass ``np.var`` of the resampled A and B where the one-pass
    variance ``var`` (about the shift c; ``e1`` the resample mean minus c) has lost digits
    to cancellation: ``e1^2 > var`` (a resample far from c relative to its own spread,
    e.g. of a design prefix with few base samples).  Elsewhere it is exact to a few eps."""
    for k, col in np.argwhere(e1 * e1 > var):
        rows = r[:, k]
        var[k, col] = np.var(np.concatenate((A[rows, col], B[rows, col])))


def _resample_values(y, d, calc_second_order, r, max_elements):
    """Bootstrap replicates S1_k, ST_k (R, m, d) of standardised columns y (SALib's guards)."""
    A, B, AB = split(y, d, calc_second_order)
    N, m = A.shape
    R = r.shape[1]
    c = 0.5 * (A.mean(axis=0) + B.mean(axis=0))  # shift for a well-conditioned variance
    a, b = A - c, B - c
    W = np.concatenate(
        [
            (B[None] * (AB - A[None])).transpose(1, 0, 2).reshape(N, d * m),
            (0.5 * (A[None] - AB) ** 2).transpose(1, 0, 2).reshape(N, d * m),
            a + b,
            a * a + b * b,
        ],
        axis=1,
    )
    present = np.zeros(N, dtype=bool)
    present[np.unique(r)] = True
    AuB = np.concatenate((A[present], B[present]), axis=0)
    dead = np.ptp(AuB, axis=0) <= EPS  # SALib: ptp of all resampled values -> zeros, CI 0
    S1 = np.empty((R, m, d))
    ST = np.empty((R, m, d))
    kc = max(1, int(max_elements // max(W.shape[1], N)))
    for k0 in range(0, R, kc):
        k1 = min(k0 + kc, R)
        M = (_counts(r, k0, k1) @ W) / N
        num1 = M[:, : d * m].reshape(-1, d, m).transpose(0, 2, 1)
        numT = M[:, d * m : 2 * d * m].reshape(-1, d, m).transpose(0, 2, 1)
        e1 = 0.5 * M[:, 2 * d * m : 2 * d * m + m]
        var = 0.5 * M[:, 2 * d * m + m :] - e1 * e1
        _refine_variance(var, e1, A, B, r[:, k0:k1])
        ok = (var > EPS)[:, :, None]
        den = np.where(ok, var[:, :, None], 1.0)
        S1[k0:k1] = np.where(ok, num1 / den, 0.0)
        ST[k0:k1] = np.where(ok, numT / den, 0.0)
    S1[:, dead] = 0.0
    ST[:, dead] = 0.0
    return S1, ST


def sobol_bootstrap(
    Y,
    d: int,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    seed=None,
    *,
    calc_second_order: bool = False,
    index: np.ndarray | None = None,
    max_elements: int = MAX_ELEMENTS,
) -> tuple[np.ndarray, np.ndarray]:
    """Bootstrap CI half-widths S1_conf, ST_conf (n_outputs, d), SALib's for the same seed.

    ``index`` (N, R) overrides ``num_resamples``/``seed`` (e.g. to share one draw between
    calls; see :func:`resample_index`).  Every column uses the same resamples, as separate
    ``SALib.analyze.sobol.analyze(..., seed=seed)`` calls with a truthy seed would."""
    Y, squeeze = _as_2d(Y)
    N = n_base(Y.shape[0], d, calc_second_order)
    r = resample_index(N, num_resamples, seed) if index is None else np.asarray(index)
    if r.ndim != 2 or r.shape[0] != N or r.shape[1] < 2:
        raise StudyError(f"bootstrap index must have shape ({N}, R >= 2), got {r.shape}")
    z = _z(conf_level)
    m = Y.shape[1]
    c1, cT = np.zeros((m, d)), np.zeros((m, d))
    per_column = max(Y.shape[0] + N * (2 * d + 2), r.shape[1] * 2 * d)
    for a, b in _column_blocks(m, per_column, max_elements):
        y, _, _, zero = standardise(Y[:, a:b])
        S1, ST = _resample_values(y, d, calc_second_order, r, max_elements)
        c1[a:b] = z * S1.std(axis=0, ddof=1)
        cT[a:b] = z * ST.std(axis=0, ddof=1)
        c1[a:b][zero] = 0.0
        cT[a:b][zero] = 0.0
    return (c1[0], cT[0]) if squeeze else (c1, cT)


def _aggregate_rows(rows, d, step, N, group: int = 8):
    """W = [f1, fT, a + b, a^2 + b^2] (N, 2 d + 2 w, Fortran order) of rows (w, runs), units of
    Y: f1, fT the per-run numerators summed over the outputs in turn (a group at a time, on
    top of the running sum), a, b = A, B minus the mean of A and B."""
    w = rows.shape[0]
    A, B = rows[:, 0::step], rows[:, step - 1 :: step]
    mu = rows.mean(axis=1)
    c = 0.5 * (A.mean(axis=1) + B.mean(axis=1))
    Wt = np.zeros((2 * d + 2 * w, N))
    f1, fT = Wt[:d], Wt[d : 2 * d]
    b1, bT = np.empty((group + 1, d, N)), np.empty((group + 1, d, N))
    for s0 in range(0, w, group):
        h = min(group, w - s0)
        AB = rows[s0 : s0 + h].reshape(h, N, step)[:, :, 1 : d + 1].transpose(0, 2, 1)
        diff = np.subtract(AB, A[s0 : s0 + h, None, :], out=bT[1 : h + 1])
        np.multiply((B[s0 : s0 + h] - mu[s0 : s0 + h, None])[:, None, :], diff, out=b1[1 : h + 1])
        np.multiply(0.5, np.square(diff, out=diff), out=diff)  # (A - AB_j)^2 / 2
        b1[0], bT[0] = f1, fT
        np.add.reduce(b1[: h + 1], axis=0, out=f1)
        np.add.reduce(bT[: h + 1], axis=0, out=fT)
    sa, sb = A - c[:, None], B - c[:, None]
    np.add(sa, sb, out=Wt[2 * d : 2 * d + w])
    Wt[2 * d + w :] = sa * sa + sb * sb
    return Wt.T


class AggregateSums(NamedTuple):
    """The sums over outputs behind :func:`aggregated_indices`, additive over any partition
    of the outputs (blocks of segments): ``S_agg = V1 / V``, and per resample k
    ``num1[k] / den[k]`` (None without a bootstrap)."""

    V1: np.ndarray  #: (d,) sum of the pieces V1 over the outputs
    VT: np.ndarray  #: (d,) sum of VT
    V: float  #: sum of V
    num1: np.ndarray | None  #: (R, d) resampled first-order numerators, summed
    numT: np.ndarray | None  #: (R, d) resampled total-order numerators, summed
    den: np.ndarray | None  #: (R,) resampled variances, summed

    def __add__(self, other: AggregateSums) -> AggregateSums:  # type: ignore[override]
        return AggregateSums(
            *(None if a is None else a + b for a, b in zip(self, other, strict=True))
        )


def aggregate_sums(
    Y,
    d: int,
    calc_second_order: bool = False,
    *,
    num_resamples: int = 0,
    seed=None,
    index: np.ndarray | None = None,
    max_elements: int = MAX_ELEMENTS,
    pieces: Pieces | None = None,
    transposed: bool = False,
) -> AggregateSums:
    """The :class:`AggregateSums` of the columns of Y (rows with ``transposed``); the
    arguments are :func:`aggregated_indices`'s.  The sums of two sets of columns add up to
    those of their union (to rounding: only the order of the additions differs)."""
    Yt = np.asarray(Y, dtype=float) if transposed else rows_of(Y)
    p = pieces or first_total_pieces(Yt, d, calc_second_order, transposed=True)[2]
    if Yt.ndim != 2 or p.V.shape != Yt.shape[:1]:
        raise StudyError(f"pieces are for {p.V.shape[0]} outputs, Y has {Yt.shape[0]}")
    V1, VT, V = p.V1.sum(axis=0), p.VT.sum(axis=0), float(p.V.sum())
    if index is None and not num_resamples:
        return AggregateSums(V1, VT, V, None, None, None)
    N = n_base(Yt.shape[1], d, calc_second_order)
    step = _step(d, calc_second_order)
    r = resample_index(N, num_resamples, seed) if index is None else np.asarray(index)
    R = r.shape[1]
    num1, numT, den = np.zeros((R, d)), np.zeros((R, d)), np.zeros(R)
    cols = np.flatnonzero(~p.degenerate)
    for a, b in _column_blocks(cols.size, Yt.shape[1] + 4 * N, max_elements):
        w = b - a
        W = _aggregate_rows(Yt[cols[a:b]], d, step, N)
        kc = max(1, int(max_elements // max(W.shape[1], N)))
        for k0 in range(0, R, kc):
            k1 = min(k0 + kc, R)
            M = (_counts(r, k0, k1) @ W) / N
            num1[k0:k1] += M[:, :d]
            numT[k0:k1] += M[:, d : 2 * d]
            e1 = 0.5 * M[:, 2 * d : 2 * d + w]
            den[k0:k1] += (0.5 * M[:, 2 * d + w :] - e1 * e1).sum(axis=1)
    return AggregateSums(V1, VT, V, num1, numT, den)


def aggregate_of_sums(sums: AggregateSums, conf_level: float = 0.95) -> dict[str, np.ndarray]:
    """S1, ST (d,), the total variance and, with resamples, S1_conf, ST_conf of the
    aggregated indices from their :class:`AggregateSums`."""
    d = sums.V1.shape[0]
    total = sums.V
    out = {"S1": np.zeros(d), "ST": np.zeros(d), "variance": np.asarray(total)}
    if total > 0:
        out["S1"], out["ST"] = sums.V1 / total, sums.VT / total
    if sums.den is None:
        return out
    z = _z(conf_level)
    ok = sums.den > 0
    safe = np.where(ok, sums.den, 1.0)[:, None]
    s1 = np.where(ok[:, None], sums.num1 / safe, 0.0)
    sT = np.where(ok[:, None], sums.numT / safe, 0.0)
    out["S1_conf"] = z * s1.std(axis=0, ddof=1)
    out["ST_conf"] = z * sT.std(axis=0, ddof=1)
    return out


def aggregated_indices(
    Y,
    d: int,
    calc_second_order: bool = False,
    *,
    num_resamples: int = 0,
    conf_level: float = 0.95,
    seed=None,
    index: np.ndarray | None = None,
    max_elements: int = MAX_ELEMENTS,
    pieces: Pieces | None = None,
    transposed: bool = False,
) -> dict[str, np.ndarray]:
    """Generalised (aggregated) indices of all columns of Y together (Gamboa et al. 2014).

    ``S_agg = sum_s V1_s / sum_s V_s`` (and ``VT`` for ST) with the pieces of
    :func:`sobol_pieces`, i.e. the per-column indices weighted by SALib's normalising
    variance.  With ``num_resamples`` (or ``index``), bootstrap half-widths on the same
    resamples as :func:`sobol_bootstrap` (the per-column standardisation held fixed).
    ``pieces``: Y's pieces if already computed (:func:`first_total_pieces`); ``transposed``:
    Y given as rows (outputs, runs), see :func:`rows_of`.  In blocks of columns:
    :func:`aggregate_sums` per block, added, then :func:`aggregate_of_sums`."""
    if index is not None or num_resamples:
        _z(conf_level)  # a bad level before the work
    sums = aggregate_sums(
        Y,
        d,
        calc_second_order,
        num_resamples=num_resamples,
        seed=seed,
        index=index,
        max_elements=max_elements,
        pieces=pieces,
        transposed=transposed,
    )
    return aggregate_of_sums(sums, conf_level)
