"""Hot spots along the rail: where, over the sampled runs, the segment damage is largest.

Per segment and rail, over all runs of a study:

* ``relative = damage_profile / static``: the segment damage relative to the damage the
  static wheel load would do on the same segment (:func:`static_damage`); its mean and
  quantiles (default 5, 50 and 95 %, NumPy's default linear interpolation);
* ``p_hot_spot``: the probability that the segment is the rail's hot spot (the segment
  with the largest damage of the run).  Ties share: if t segments tie for the maximum,
  each gets 1/t of that run, so the probabilities sum to 1 per rail (up to rounding);
* ``p_top``: the probability that the segment is among the ``k = ceil(top_fraction n)``
  most damaged segments of the run (default 1 %); ties at the k-th value share the
  remaining places equally, so ``p_top`` sums to k per rail;
* ``p_exceed`` (with ``threshold``): the probability that ``relative > threshold``;
* ``dominant_parameter`` (with ``field`` from
  :func:`railslosh.study.analysis.segment_indices.field_indices`):
  the parameter with the largest ST in the segment ("" where the output is constant).

Hot spots are ranked on ``damage_profile`` itself (the static damage is the same for
all segments of a run and rail, so this is the ranking of ``relative`` without its
rounding).  All runs enter with weight 1/N_runs, i.e. the probabilities are those of
the design's empirical distribution (for a Sobol design: the A, B and AB_j runs alike).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pandas as pd
import xarray as xr

from railslosh.errors import StudyError
from railslosh.study.analysis.segment_indices import (
    RAILS,
    all_finite,
    checked_profile,
    data_var,
    raw_profile,
    segment_coords,
)
from railslosh.study.methods.estimators import ROW_ELEMENTS, rows_of

QUANTILES = (0.05, 0.5, 0.95)


def static_damage(runs: xr.Dataset) -> np.ndarray:
    """Static damage per segment, (run, rail), from ``damage_total / (damage_index * n_segments)``.

    ``damage_index`` is defined as damage_total over the static damage of the same rail
    length (see railslosh.damage.batch), so this recovers the static damage of one
    segment, (0.5 W / n_w)^n n_w cars (segment_length / ds), of every run exactly (to rounding)."""
    if "damage_total" not in runs or "damage_index" not in runs:
        raise StudyError(
            "hot spots: pass static=... (the results have no damage_total/damage_index "
            "to derive the static segment damage from)"
        )
    n_seg = runs.sizes["segment"]
    tot = runs["damage_total"].transpose("run", "rail").values.astype(float)
    idx = runs["damage_index"].transpose("run", "rail").values.astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return tot / (idx * n_seg)


def _static(runs: xr.Dataset, static, n_run: int, n_rail: int) -> np.ndarray:
    s = static_damage(runs) if static is None else np.asarray(static, dtype=float)
    if s.ndim == 1 and s.size == n_run:
        s = s[:, None]
    try:
        s = np.broadcast_to(s, (n_run, n_rail))
    except ValueError:
        raise StudyError(
            f"hot spots: static must be a scalar, (run,) or (run, rail) = "
            f"({n_run}, {n_rail}); got shape {np.shape(static)}"
        ) from None
    if not np.all(np.isfinite(s) & (s > 0)):
        raise StudyError("hot spots: the static damage must be finite and > 0 in every run")
    return s


class TopThreshold(NamedTuple):
    """Per run and rail, the k-th largest segment damage and how many segments reach it."""

    value: np.ndarray  #: (run, rail) the k-th largest damage
    n_in: np.ndarray  #: (run, rail) segments >= value (k, or more where tied at it)
    n_tied: np.ndarray  #: (run, rail) segments == value


def top_threshold(D: np.ndarray, k: int) -> TopThreshold:
    """The :class:`TopThreshold` of the k largest of all segments of D (run, rail, segment):
    row by row, so D may be any block of runs with all their segments."""
    n = D.shape[-1]
    if not 1 <= k <= n:
        raise StudyError(f"top {k} of {n} segments is not possible")
    vk = D.max(axis=-1) if k == 1 else np.partition(D, n - k, axis=-1)[..., n - k]
    return TopThreshold(
        vk,
        np.count_nonzero(D >= vk[..., None], axis=-1),
        np.count_nonzero(D == vk[..., None], axis=-1),
    )


def top_shares(D: np.ndarray, k: int, threshold: TopThreshold) -> np.ndarray:
    """Per rail and segment of D (run, rail, segment: all runs, any block of segments), the
    mean over runs of the segment's share of the k largest places of its run and rail, whose
    :class:`TopThreshold` over all segments is ``threshold`` (see :func:`mean_top_shares`):
    each segment's number depends on its own damages and the threshold only, so blocks of
    segments give the whole profile's numbers to the last bit."""
    n_run, n_rail, n = D.shape
    vk, n_in, n_tied = threshold
    top = D >= vk[..., None]
    out = np.count_nonzero(top, axis=0) / n_run
    run, rail = np.nonzero(n_in > k)  # runs and rails where tied segments share places
    if run.size:
        share = np.ones((n_run, n_rail))
        share[run, rail] = (k - (n_in[run, rail] - n_tied[run, rail])) / n_tied[run, rail]
        tied = D[run, rail] == vk[run, rail][:, None]
        cells = np.unique((rail[:, None] * n + np.arange(n))[tied])
        c_rail = cells // n
        Dc = D.reshape(n_run, n_rail * n)[:, cells]
        v = vk[:, c_rail]
        w = np.where(Dc > v, 1.0, np.where(Dc == v, share[:, c_rail], 0.0))
        out.reshape(-1)[cells] = np.cumsum(w, axis=0)[-1] / n_run
    return out


def mean_top_shares(D: np.ndarray, k: int) -> np.ndarray:
    """Per rail and segment, the mean over runs of the segment's share of the k largest
    places (segments above the k-th largest value get 1; the t segments equal to it share
    the remaining ``k - (number above)`` places equally, so every run's shares sum to k),
    without the dense (run, rail, segment) share array.  Shares are 1 except in runs where
    a tie at the k-th value splits places; a segment never given such a fraction gets its
    count of runs / n_run (the dense mean's sum of ones and zeros, exact); the others are
    summed run by run, as the dense mean sums them (``np.cumsum`` along runs).  In blocks:
    :func:`top_threshold` over blocks of runs, then :func:`top_shares` over blocks of
    segments."""
    return top_shares(D, k, top_threshold(D, k))


def _order_statistics(t: np.ndarray, ranks) -> dict:
    """{rank: values (w,)} of the given ranks (0: smallest) in each row of t (w, n), which is
    reordered: one single-kth partition per rank, from the largest rank down, each on the
    part of the row below the last (a rank just below the last: the maximum of that part)."""
    rows = np.arange(t.shape[0])
    out, bound = {}, t.shape[1]
    for k in sorted(set(int(k) for k in ranks), reverse=True):
        part = t[:, :bound]
        if k == bound - 1:
            j = np.argmax(part, axis=1)
            v = part[rows, j]
            part[rows, j] = part[:, k]
            part[:, k] = v
        else:
            part.partition(k, axis=1)
        out[k] = t[:, k].copy()
        bound = k
    return out


def quantiles_over_runs(rel: np.ndarray, q) -> np.ndarray:
    """``np.quantile(rel, q, axis=0)`` (default linear method) to the last bit, for finite rel.

    NumPy's own steps (virtual index (n - 1) q, its floor and the next index, the lerp
    ``a + (b - a) g``, for g >= 0.5 ``b - (b - a) (1 - g)``) on order statistics found
    by partitioning each column's runs as one contiguous row, a few columns at a time."""
    q = np.asarray(q, dtype=float)
    n = rel.shape[0]
    if n == 0 or q.ndim != 1:
        return np.quantile(rel, q, axis=0)
    virtual = (n - 1) * q
    prev = np.floor(virtual)
    nxt = prev + 1
    for where, index in ((virtual >= n - 1, -1), (virtual < 0, 0)):
        prev[where] = index
        nxt[where] = index
    prev, nxt = prev.astype(np.intp), nxt.astype(np.intp)
    gamma = virtual - prev
    lo, hi = prev % n, nxt % n
    rows = rows_of(rel.reshape(n, -1))  # reordered in place below
    out = np.empty((q.size, rows.shape[0]))
    width = max(1, ROW_ELEMENTS // n)
    for a in range(0, rows.shape[0], width):
        b = min(a + width, rows.shape[0])
        v = _order_statistics(rows[a:b], np.r_[lo, hi])
        for i, g in enumerate(gamma):
            diff = v[hi[i]] - v[lo[i]]
            out[i, a:b] = v[hi[i]] - diff * (1 - g) if g >= 0.5 else v[lo[i]] + diff * g
    return out.reshape(q.size, *rel.shape[1:])


def hot_spot_stats(
    runs: xr.Dataset,
    *,
    static=None,
    threshold: float | None = None,
    field: xr.Dataset | None = None,
    quantiles=QUANTILES,
    top_fraction: float = 0.01,
    plan=None,
    crs: str | None = None,
    relative=None,
) -> xr.Dataset:
    """Hot-spot statistics per rail and segment (see the module doc).

    ``static``: static damage of one segment, a scalar or (run,) or (run, rail) array in
    the units of damage_profile (N^n); None derives it per run with :func:`static_damage`.
    ``threshold``: relative damage for ``p_exceed`` (e.g. 2.0: twice the static damage).
    ``relative``: damage_profile / static (run, rail, segment) if already at hand (as in
    :func:`railslosh.study.analysis.rail_field.along_rail`); ``static`` is then not used."""
    D, rel = _profiles(runs, static, relative)
    n_run, n_rail, n_seg = D.shape
    q = check_quantiles(quantiles)
    k_top = top_count(top_fraction, n_seg)
    tops = {k: top_threshold(D, k) for k in {1, k_top}}
    arrays = hot_spot_arrays(D, rel, q, threshold, tops[1], tops[k_top], k_top)
    return hot_spot_dataset(
        runs,
        arrays,
        q,
        n_run=n_run,
        k_top=k_top,
        top_fraction=top_fraction,
        static_given=static is not None,
        threshold=threshold,
        field=field,
        plan=plan,
        crs=crs,
    )


def check_quantiles(quantiles) -> np.ndarray:
    q = np.asarray(quantiles, dtype=float)
    if q.ndim != 1 or np.any((q < 0) | (q > 1)):
        raise StudyError("hot spots: quantiles must be fractions in [0, 1]")
    return q


def top_count(top_fraction: float, n_seg: int) -> int:
    """k of ``p_top``: the ceil(top_fraction n_seg) most damaged segments, at least 1."""
    return max(1, math.ceil(top_fraction * n_seg - 1e-9))


def hot_spot_arrays(D, rel, q, threshold, hot: TopThreshold, top: TopThreshold, k_top) -> dict:
    """The per-segment statistics (rail, segment) of D (as ranked) and rel = D / static, each
    (run, rail, segment) with all runs and any block of segments, given the thresholds of
    the rail's hot spot and of its ``k_top`` largest over all segments: independent per
    segment, so blocks of segments give the numbers of the whole."""
    out = {
        "relative_damage_mean": rel.mean(axis=0),
        "relative_damage_quantile": quantiles_over_runs(rel, q),
        "p_hot_spot": top_shares(D, 1, hot),
        "p_top": top_shares(D, k_top, top),
    }
    if threshold is not None:
        out["p_exceed"] = np.count_nonzero(rel > float(threshold), axis=0) / rel.shape[0]
    return out


def hot_spot_dataset(
    runs,
    arrays: dict,
    q,
    *,
    n_run: int,
    k_top: int,
    top_fraction: float,
    static_given: bool,
    threshold,
    field=None,
    plan=None,
    crs=None,
) -> xr.Dataset:
    """The hot-spot Dataset of :func:`hot_spot_arrays`' numbers (of all segments) and the
    segment coordinates of ``runs``."""
    n_rail, n_seg = arrays["p_hot_spot"].shape
    rs = ("rail", "segment")
    rel_name = "segment damage / static segment damage"
    top_name = f"the {k_top} most damaged (top {100 * top_fraction:g} %; ties shared)"
    data = {
        "relative_damage_mean": data_var(
            rs, arrays["relative_damage_mean"], f"mean over runs of {rel_name}"
        ),
        "relative_damage_quantile": data_var(
            ("quantile", *rs),
            arrays["relative_damage_quantile"],
            f"quantiles over runs of {rel_name}",
        ),
        "p_hot_spot": data_var(
            rs,
            arrays["p_hot_spot"],
            "probability that the segment has the rail's largest damage (ties shared)",
        ),
        "p_top": data_var(rs, arrays["p_top"], f"probability that the segment is among {top_name}"),
    }
    if threshold is not None:
        data["p_exceed"] = data_var(
            rs,
            arrays["p_exceed"],
            f"probability that {rel_name} exceeds {float(threshold):g}",
        )
    if field is not None:
        data.update(_dominant(field, (n_rail, n_seg)))
    coords = segment_coords(runs, plan, crs)
    if plan is None and field is not None:
        for c in ("x", "y"):
            if c in field.coords:
                coords[c] = ("segment", field[c].values, dict(field[c].attrs))
    rails = [str(r) for r in runs["rail"].values] if "rail" in runs.coords else list(RAILS[:n_rail])
    coords["rail"] = ("rail", rails, {"long_name": "rail (right/left in the running direction)"})
    coords["quantile"] = ("quantile", q, {"units": "1", "long_name": "quantile level"})
    out = xr.Dataset(data, coords=coords)
    out.attrs.update(
        {
            "title": "Hot-spot statistics along the rail (railslosh)",
            "runs": n_run,
            "top_k": k_top,
            "top_fraction": float(top_fraction),
            "static": "given" if static_given else "damage_total/(damage_index n_segments)",
            "ties": "tied segments share a run's place equally",
        }
    )
    if threshold is not None:
        out.attrs["threshold"] = float(threshold)
    return out


def _profiles(runs: xr.Dataset, static, relative) -> tuple[np.ndarray, np.ndarray]:
    """The damage profile D as ranked (float32 stays float32) and D / static as float64,
    each (run, rail, segment), checked."""
    if relative is None:
        D = checked_profile(runs, label="hot spots")  # refuses NaN, inf and <= 0 damage
        n_run, n_rail, _ = D.shape
        rel = D.astype(float) / _static(runs, static, n_run, n_rail)[:, :, None]
    else:
        D = raw_profile(runs, label="hot spots")
        if isinstance(relative, xr.DataArray):
            relative = relative.transpose("run", "rail", "segment").values
        rel = np.ascontiguousarray(relative, dtype=float)
        if rel.shape != D.shape or not all_finite(rel, positive=True):
            raise StudyError("hot spots: relative must be finite, > 0, of damage_profile's shape")
    if D.dtype.kind != "f":
        D = D.astype(float)  # ranked as stored: a float32 profile in float32
    return D, rel


def _dominant(field: xr.Dataset, shape) -> dict:
    """The parameter with the largest ST per rail and segment ("" where constant)."""
    rs = ("rail", "segment")
    ST = field["ST"].transpose("rail", "segment", "parameter")
    if ST.shape[:2] != tuple(shape):
        raise StudyError("hot spots: the field indices do not have the segments of the runs")
    names = np.asarray(field["parameter"].values).astype(str)
    j = np.argmax(np.nan_to_num(ST.values, nan=-np.inf), axis=-1)
    dom = names[j]
    flat = "indices_masked" if "indices_masked" in field else "zero_variance"
    if flat in field:  # no dominant parameter where the output hardly varies
        dom = np.where(field[flat].transpose(*rs).values, "", dom)
    out = {}
    out["dominant_parameter"] = data_var(
        rs,
        dom.astype(str),
        "parameter with the largest total-order index ST in the segment",
        None,
    )
    out["dominant_ST"] = data_var(
        rs,
        np.where(dom == "", np.nan, np.take_along_axis(ST.values, j[..., None], -1)[..., 0]),
        "ST of the dominant parameter",
    )
    return out


def quantile_name(q: float) -> str:
    return f"p{round(100 * q):02d}" if abs(100 * q - round(100 * q)) < 1e-9 else f"p{100 * q:g}"


def top_hot_spots(stats: xr.Dataset, rail: str = "right", k: int = 10) -> pd.DataFrame:
    """The k segments with the largest hot-spot probability on ``rail`` (ties: lower station
    first): station (centre), station_start/end, p_hot_spot, p_top, relative-damage mean
    and quantiles, and where present p_exceed, dominant_parameter, dominant_ST, x, y."""
    if rail not in [str(r) for r in stats["rail"].values]:
        raise StudyError(
            f"rail '{rail}' is not one of: {', '.join(map(str, stats['rail'].values))}"
        )
    s = stats.sel(rail=rail)
    p = s["p_hot_spot"].values
    order = np.lexsort((s["segment_centre"].values, -p))[:k]
    table = {
        "segment": s["segment"].values[order],
        "station": s["segment_centre"].values[order],
        "station_start": s["segment_start"].values[order],
        "station_end": s["segment_end"].values[order],
        "p_hot_spot": p[order],
        "p_top": s["p_top"].values[order],
        "relative_damage_mean": s["relative_damage_mean"].values[order],
    }
    for i, q in enumerate(s["quantile"].values):
        table[f"relative_damage_{quantile_name(q)}"] = s["relative_damage_quantile"].values[
            i, order
        ]
    for extra in ("p_exceed", "dominant_parameter", "dominant_ST", "x", "y"):
        if extra in s.variables:
            table[extra] = s[extra].values[order]
    return pd.DataFrame(table).reset_index(drop=True)
