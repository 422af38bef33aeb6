"""The along-rail answer in blocks of segments: memory bounded by a budget, not by runs x segments.

The whole computation (:func:`railslosh.study.analysis.segment_indices.field_indices` and
:func:`railslosh.study.analysis.hotspots.hot_spot_stats` on every run and segment at once)
holds the track's damage profiles several times over in float64.  Here they are read from
``runs.nc`` a block at a time, in two passes (docs/field.md, "Blocks of segments"):

1. over blocks of runs, every segment: the check that every damage is finite and > 0, and per
   run and rail the thresholds of the hot spot and of the top k segments
   (:func:`railslosh.study.analysis.hotspots.top_threshold`), the only numbers that need
   all segments of a run;
2. over blocks of segments, every run: each segment's indices, CIs, mean, quantiles and
   probabilities, which depend on that segment's runs alone (and on the thresholds), and the
   sums behind the aggregated indices (:class:`railslosh.study.methods.estimators.AggregateSums`),
   added up block by block.

The bootstrap resamples are one (N, R) index matrix drawn once from the seed
(:func:`railslosh.study.methods.estimators.resample_index`) and used by every segment, as in
the whole computation: the resampled rows do not depend on the block layout.  So a blocked
result equals the whole one to the last bit except the aggregated indices, whose sums over
segments are added in another order (rounding only; tested within 1e-12).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.study.analysis.hotspots import (
    QUANTILES,
    TopThreshold,
    check_quantiles,
    hot_spot_arrays,
    hot_spot_dataset,
    top_count,
    top_threshold,
)
from railslosh.study.analysis.segment_indices import (
    MIN_LOG_SD,
    _problem_names,
    aggregate_sums,
    all_finite,
    ci_selection,
    field_dataset,
    refusal_error,
    segment_cis,
)
from railslosh.study.methods import estimators as est

#: bytes a block holds per value (run, rail, segment) at its peak: the profile as stored
#: (float32, 4), damage / static (float64, 8) and its runs as rows for the quantiles (8),
#: then ln of it (8) and its rows for the estimators (8), with the comparisons' booleans;
#: 32 is above the largest set alive at once (measured, docs/field.md)
BYTES_PER_VALUE = 32
#: default budget of one block (MiB): the field section's ``block_mib``
BLOCK_MIB = 512


def block_bytes(n_run: int, n_rail: int, width: int) -> int:
    """Estimated peak bytes of a block of ``width`` segments (pass 2) or runs x segments
    (pass 1: ``n_run`` the block's runs, ``width`` all segments)."""
    return BYTES_PER_VALUE * int(n_run) * int(n_rail) * int(width)


def plan_blocks(n_items: int, bytes_per_item: float, budget_bytes: float) -> list[tuple[int, int]]:
    """[(start, stop), ...] covering ``range(n_items)`` in blocks of equal width (the last one
    shorter) whose bytes (``width x bytes_per_item``) stay within ``budget_bytes``; at least
    one item per block (a budget below one item: blocks of one)."""
    if not budget_bytes > 0:
        raise StudyError(f"field.block_mib: the block budget must be > 0, got {budget_bytes}")
    width = max(1, int(budget_bytes // max(bytes_per_item, 1)))
    return [(a, min(a + width, n_items)) for a in range(0, n_items, width)]


def segment_blocks(n_run: int, n_rail: int, n_seg: int, budget_bytes: float, width=None):
    """The blocks of segments of pass 2: ``width`` segments each if given, else as many as
    :data:`BYTES_PER_VALUE` x runs x rails x segments fits in ``budget_bytes``."""
    if width is not None:
        if int(width) < 1:
            raise StudyError(f"block_segments must be >= 1, got {width}")
        return plan_blocks(n_seg, 1, int(width))
    return plan_blocks(n_seg, block_bytes(n_run, n_rail, 1), budget_bytes)


def run_blocks(n_run: int, n_rail: int, n_seg: int, budget_bytes: float):
    """The blocks of runs (all segments) of pass 1, within ``budget_bytes``."""
    return plan_blocks(n_run, block_bytes(1, n_rail, n_seg), budget_bytes)


def read_profile(runs: xr.Dataset, run=slice(None), segment=slice(None)) -> np.ndarray:
    """damage_profile[run, :, segment] as (run, rail, segment) in its stored dtype: from the
    file, only that block, when ``runs`` is opened lazily."""
    block = runs["damage_profile"].isel(run=run, segment=segment)
    return np.ascontiguousarray(block.transpose("run", "rail", "segment").values)


def blocked_field(
    runs: xr.Dataset,
    problem: dict,
    static: np.ndarray,
    *,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    seed,
    ci_segments: int | None = None,
    plan=None,
    crs: str | None = None,
    second_order: bool = False,
    min_log_sd: float = MIN_LOG_SD,
    threshold: float | None = None,
    quantiles=QUANTILES,
    top_fraction: float = 0.01,
    budget_bytes: float = BLOCK_MIB * 2**20,
    block_segments: int | None = None,
    max_elements: int = est.MAX_ELEMENTS,
) -> tuple[xr.Dataset, xr.Dataset]:
    """(field indices, hot-spot statistics) of ln(damage_profile / static), as
    :func:`~railslosh.study.analysis.segment_indices.field_indices` (of the relative profile)
    and :func:`~railslosh.study.analysis.hotspots.hot_spot_stats` (``static`` given, with
    the field) compute them, in blocks of segments within ``budget_bytes`` (or of
    ``block_segments``).  ``runs`` may be opened lazily: its profile is read block by block.
    ``static`` (run, rail) the static damage of one segment."""
    names = _problem_names(problem)
    d = len(names)
    dp = runs["damage_profile"]
    if {"run", "rail", "segment"} - set(dp.dims):
        raise StudyError("field indices: damage_profile needs dims run, rail, segment")
    n_run, n_rail, n_seg = (runs.sizes[k] for k in ("run", "rail", "segment"))
    static = np.broadcast_to(np.asarray(static, dtype=float), (n_run, n_rail))
    q = check_quantiles(quantiles)
    k_top = top_count(top_fraction, n_seg)
    hot, top = _thresholds(runs, static, names, (1, k_top), budget_bytes)
    N = est.n_base(n_run, d, second_order)
    sel = ci_selection(n_seg, ci_segments)
    r = est.resample_index(N, num_resamples, seed)
    boot = dict(conf_level=conf_level, index=r, max_elements=max_elements)

    S1, ST, V1, VT = (np.empty((n_rail, n_seg, d)) for _ in range(4))
    c1, cT = np.full((n_rail, n_seg, d), np.nan), np.full((n_rail, n_seg, d), np.nan)
    V, log_mean = np.empty((n_rail, n_seg)), np.empty((n_rail, n_seg))
    degenerate = np.empty((n_rail, n_seg), dtype=bool)
    arrays: dict[str, np.ndarray] = {}
    sums = None
    for a, b in segment_blocks(n_run, n_rail, n_seg, budget_bytes, block_segments):
        w = b - a
        D = read_profile(runs, segment=slice(a, b))
        rel = D / static[:, :, None]  # float64, as the whole computation divides
        if D.dtype.kind != "f":
            D = D.astype(float)
        for key, value in hot_spot_arrays(D, rel, q, threshold, hot, top, k_top).items():
            if key not in arrays:
                arrays[key] = np.empty(value.shape[:-1] + (n_seg,), dtype=value.dtype)
            arrays[key][..., a:b] = value
        del D
        with np.errstate(divide="ignore", invalid="ignore"):
            Y = np.log(rel, dtype=float)
        del rel
        log_mean[:, a:b] = Y.mean(axis=0)
        cols = Y.reshape(n_run, n_rail * w)
        rows = est.rows_of(cols)
        s1, st, pieces = est.first_total_pieces(rows, d, second_order, transposed=True)
        local = sel[(sel >= a) & (sel < b)] - a
        b1, bT = segment_cis(cols, d, (n_rail, w), local, second_order, **boot)
        del Y, cols
        part = aggregate_sums(rows, pieces, d, (n_rail, w), second_order, r, max_elements)
        del rows
        sums = part if sums is None else [x + y for x, y in zip(sums, part, strict=True)]
        S1[:, a:b], ST[:, a:b] = s1.reshape(n_rail, w, d), st.reshape(n_rail, w, d)
        c1[:, a:b], cT[:, a:b] = b1, bT
        V1[:, a:b], VT[:, a:b] = pieces.V1.reshape(n_rail, w, d), pieces.VT.reshape(n_rail, w, d)
        V[:, a:b], degenerate[:, a:b] = (
            pieces.V.reshape(n_rail, w),
            pieces.degenerate.reshape(n_rail, w),
        )
    agg = [est.aggregate_of_sums(s, conf_level) for s in sums]
    pieces = est.Pieces(V1.reshape(-1, d), VT.reshape(-1, d), V.reshape(-1), degenerate.reshape(-1))
    fld = field_dataset(
        runs,
        names,
        (n_run, n_rail, n_seg),
        log_mean,
        S1.reshape(-1, d),
        ST.reshape(-1, d),
        c1,
        cT,
        pieces,
        sel,
        agg,
        conf_level,
        plan,
        crs,
        N=N,
        r=r,
        seed=seed,
        ci_segments=ci_segments,
        second_order=second_order,
        min_log_sd=min_log_sd,
    )
    stats = hot_spot_dataset(
        runs,
        arrays,
        q,
        n_run=n_run,
        k_top=k_top,
        top_fraction=top_fraction,
        static_given=True,
        threshold=threshold,
        field=fld,
        plan=plan,
        crs=crs,
    )
    stats["peak_relative_damage"] = peak_variable(hot.value.astype(float) / static)
    return fld, stats


def peak_variable(values) -> tuple:
    """field.nc's ``peak_relative_damage`` (run, rail): each run's largest segment damage over
    its static segment damage, the per-run summary of the profile (the report's peak: read it
    here rather than the profiles)."""
    return (
        ("run", "rail"),
        np.asarray(values, dtype=float),
        {
            "units": "1",
            "long_name": "largest segment damage of the run over the static segment damage",
        },
    )


def _thresholds(runs, static, names, ks, budget_bytes) -> list[TopThreshold]:
    """Pass 1, over blocks of runs: StudyError if a relative damage is NaN, infinite or <= 0
    (the whole computation's message), else the :class:`TopThreshold` of each k in ``ks``."""
    n_run, n_rail, n_seg = (runs.sizes[k] for k in ("run", "rail", "segment"))
    bad_runs, bad_segments, nonpos = np.zeros(n_run, bool), np.zeros(n_seg, bool), 0
    parts: dict[int, list[TopThreshold]] = {k: [] for k in ks}
    for r0, r1 in run_blocks(n_run, n_rail, n_seg, budget_bytes):
        D = read_profile(runs, run=slice(r0, r1))
        rel = D / static[r0:r1, :, None]
        if not all_finite(rel, positive=True):
            with np.errstate(divide="ignore", invalid="ignore"):
                bad_cell = ~np.isfinite(np.log(rel))
            bad_runs[r0:r1] |= bad_cell.any(axis=(1, 2))
            bad_segments |= bad_cell.any(axis=(0, 1))
            nonpos += int(np.sum(np.isfinite(rel) & (rel <= 0)))
        del rel
        if bad_runs.any():
            continue  # refused below: no thresholds needed
        if D.dtype.kind != "f":
            D = D.astype(float)
        for k in parts:
            parts[k].append(top_threshold(D, k))
    if bad_runs.any():
        raise refusal_error(runs, bad_runs, bad_segments, nonpos, names, "field indices")
    joined = {
        k: TopThreshold(*(np.concatenate(x) for x in zip(*p, strict=True)))
        for k, p in parts.items()
    }
    return [joined[k] for k in ks]
