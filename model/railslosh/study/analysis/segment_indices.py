"""Sobol indices along the rail: one output per 10 m segment and rail, and their aggregate.

The output of segment s on one rail is ``Y_s = ln(damage_profile_s)`` (damage in N^n;
the logarithm makes the indices describe relative changes and tames the power law).
For every segment and both rails, S1 and ST of every parameter are SALib's estimators
(:mod:`railslosh.study.methods.estimators`, equal to ``SALib.analyze.sobol.analyze`` on that
column); bootstrap CIs are computed for all segments or for ``ci_segments`` evenly
spaced ones.  The aggregated (generalised) index of the whole profile of one rail
(Lamboni, Monod & Makowski 2011; Gamboa, Janon, Klein & Lagnoux 2014) is

    S_agg,i = sum_s Var(Y_s) S_i,s / sum_s Var(Y_s) = sum_s V_i,s / sum_s V_s

with the estimator pieces V_i,s, V_s of :func:`railslosh.study.methods.estimators.sobol_pieces`
(docs/field.md has the closed form).  Segments whose output is constant (up to rounding)
get indices 0, are flagged in ``zero_variance`` and weigh 0 in the aggregate.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.study.methods import estimators as est
from railslosh.track.planview import as_plan, at_stations, is_lonlat

RAILS = ("right", "left")


def data_var(dims, values, long_name: str, units: str | None = "1") -> tuple:
    attrs = {"long_name": long_name} if units is None else {"units": units, "long_name": long_name}
    return (dims, values, attrs)


def _parameter_spans(runs: xr.Dataset, bad: np.ndarray, names) -> str:
    parts = []
    for name in names:
        if name in runs and runs[name].dims == ("run",):
            v = runs[name].values[bad]
            parts.append(f"{name} {np.nanmin(v):.4g}..{np.nanmax(v):.4g}")
    return "; ".join(parts)


def raw_profile(runs: xr.Dataset, *, label: str = "field indices") -> np.ndarray:
    """damage_profile as (run, rail, segment), as stored (not checked); StudyError without it."""
    if "damage_profile" not in runs:
        raise StudyError(
            f"{label}: the results have no damage_profile (run the study with profiles)"
        )
    dp = runs["damage_profile"]
    missing = {"run", "rail", "segment"} - set(dp.dims)
    if missing:
        raise StudyError(
            f"{label}: damage_profile needs dims run, rail, segment; missing {sorted(missing)}"
        )
    return dp.transpose("run", "rail", "segment").values


def all_finite(x: np.ndarray, positive: bool = False) -> bool:
    """True if every value of x is finite (and > 0 with ``positive``): two reductions."""
    lo, hi = x.min(initial=np.inf), x.max(initial=-np.inf)  # NaN propagates: False
    return bool((lo > 0 if positive else np.isfinite(lo)) and np.isfinite(hi))


def _refuse(runs: xr.Dataset, D: np.ndarray, names, label: str):
    D = D.astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        bad_cell = ~np.isfinite(np.log(D))
    nonpos = int(np.sum(np.isfinite(D) & (D <= 0)))
    raise refusal_error(
        runs, bad_cell.any(axis=(1, 2)), bad_cell.any(axis=(0, 1)), nonpos, names, label
    )


def refusal_error(runs: xr.Dataset, bad, bad_segments, nonpos: int, names, label: str):
    """The StudyError of a profile with NaN, infinite or non-positive damages: ``bad`` (run,)
    the runs, ``bad_segments`` (segment,) the segments affected, ``nonpos`` the number of
    finite damages <= 0 (what :func:`log_profile` refuses, also in blocks)."""
    reasons = []
    if "failure" in runs:
        reasons = sorted({str(r) for r in runs["failure"].values[bad]} - {""})
    why = "; ".join(reasons) or (
        f"{nonpos} segment damages are <= 0 (log undefined)" if nonpos else "NaN or infinite damage"
    )
    spans = _parameter_spans(runs, bad, names)
    return StudyError(
        f"{label}: {int(bad.sum())} of {bad.size} runs have a NaN, infinite or non-positive "
        f"segment damage ({int(np.sum(bad_segments))} of {np.size(bad_segments)} segments "
        f"affected); Sobol indices need every run of the design. Reasons: {why}."
        + (f" Failed runs span: {spans}." if spans else "")
        + " Narrow the parameter ranges in config.yaml."
    )


def checked_profile(runs: xr.Dataset, names=(), *, label: str = "field indices") -> np.ndarray:
    """damage_profile as (run, rail, segment), as stored; StudyError if any run is NaN, inf or
    <= 0 (as :func:`log_profile`, without taking the log)."""
    D = raw_profile(runs, label=label)
    if not all_finite(D, positive=True):
        _refuse(runs, D, names, label)
    return D


def log_profile(runs: xr.Dataset, names=(), *, label: str = "field indices") -> np.ndarray:
    """ln(damage_profile) as (run, rail, segment); StudyError if any run is NaN, inf or <= 0."""
    D = raw_profile(runs, label=label)
    with np.errstate(divide="ignore", invalid="ignore"):
        Y = np.log(D, dtype=float)
    if not all_finite(Y):
        _refuse(runs, D, names, label)
    return Y


def ci_selection(n_segments: int, ci_segments: int | None) -> np.ndarray:
    """Segments that get bootstrap CIs: all (None) or ``ci_segments`` evenly spaced ones,
    first and last included (deterministic)."""
    if ci_segments is None or ci_segments >= n_segments:
        return np.arange(n_segments)
    if ci_segments < 0:
        raise StudyError(f"ci_segments must be >= 0 or None, got {ci_segments}")
    if ci_segments == 0:
        return np.arange(0)
    return np.unique(np.round(np.linspace(0, n_segments - 1, int(ci_segments))).astype(int))


def _problem_names(problem: dict) -> list[str]:
    if problem.get("groups"):
        raise StudyError("field indices: grouped parameters (problem['groups']) are not supported")
    names = list(problem["names"])
    if len(names) < 2:
        raise StudyError("field indices need at least two sampled parameters")
    return names


def segment_coords(runs: xr.Dataset, plan=None, crs: str | None = None) -> dict:
    """Coordinates of the segment axis: segment, segment_centre, segment_start, segment_end,
    and x, y at the centres when a plan view is given."""
    seg = runs["segment"].values if "segment" in runs.coords else np.arange(runs.sizes["segment"])
    centre = np.asarray(runs["segment_centre"].values, dtype=float)
    start = (
        np.asarray(runs["segment_start"].values, dtype=float)
        if "segment_start" in runs.coords
        else centre - 0.5 * float(runs.attrs.get("segment_length", 10.0))
    )
    length = float(runs.attrs.get("segment_length", 2 * np.median(centre - start)))
    coords = {
        "segment": ("segment", seg, {"long_name": "segment number along the valid range"}),
        "segment_centre": (
            "segment",
            centre,
            {"units": "m", "long_name": "segment centre station"},
        ),
        "segment_start": ("segment", start, {"units": "m", "long_name": "segment start station"}),
        "segment_end": (
            "segment",
            start + length,
            {"units": "m", "long_name": "segment end station"},
        ),
    }
    if plan is not None:
        _, _, _, crs = as_plan(plan, crs)
        x, y = at_stations(plan, centre, crs)
        geo = is_lonlat(crs)
        coords["x"] = (
            "segment",
            x,
            {
                "units": "degrees_east" if geo else "m",
                "crs": crs,
                "long_name": "longitude of the segment centre"
                if geo
                else "plan-view x of the segment centre",
            },
        )
        coords["y"] = (
            "segment",
            y,
            {
                "units": "degrees_north" if geo else "m",
                "crs": crs,
                "long_name": "latitude of the segment centre"
                if geo
                else "plan-view y of the segment centre",
            },
        )
    return coords


#: the standard deviation of ln(segment damage) below which a segment's indices are masked:
#: 0.05 is a damage that varies by about 5 % between runs, a wheel force by 1.5 % (n = 3.5),
#: below what the 2-DOF model resolves (docs/field.md, "Where indices mean something")
MIN_LOG_SD = 0.05


def field_indices(
    runs: xr.Dataset,
    problem: dict,
    *,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    seed,
    ci_segments: int | None = None,
    plan=None,
    crs: str | None = None,
    second_order: bool = False,
    max_elements: int = est.MAX_ELEMENTS,
    min_log_sd: float = MIN_LOG_SD,
) -> xr.Dataset:
    """S1, ST (and CIs) of ln(damage_profile) for every segment, rail and parameter.

    ``runs`` is a study's ``runs.nc`` (runs in SALib's design order); ``problem`` the SALib
    problem dict (``samples.attrs["problem"]``).  ``seed`` seeds the bootstrap's resample
    rows (:func:`railslosh.study.methods.estimators.resample_index`; None as 0).
    ``ci_segments``: None for CIs everywhere, or a count of evenly spaced segments (the
    others are NaN; ``ci_computed`` says which).  ``plan`` (a plan-view Dataset or (station,
    x, y), see :mod:`railslosh.track.planview`) adds x, y coordinates.  The aggregated
    indices (and their CIs) always use every segment.  ``second_order`` must be the design's
    (it only changes the row layout).

    Where the output hardly varies -- its standard deviation over the runs below
    ``min_log_sd`` (ln units: 0.05 is a damage that changes by about 5 % between runs) --
    the indices carry no information: estimator noise on a near-constant output gives sums
    of ST far above 1.  They are masked there (NaN; ``indices_masked`` says where and
    ``log_damage_sd`` by how much it varies; docs/field.md, "Where indices mean
    something")."""
    names = _problem_names(problem)
    d = len(names)
    Y = log_profile(runs, names)
    n, n_rail, n_seg = Y.shape
    N = est.n_base(n, d, second_order)
    cols = Y.reshape(n, n_rail * n_seg)
    rows = est.rows_of(cols)  # one row per (rail, segment): each output's runs contiguous
    S1, ST, pieces = est.first_total_pieces(rows, d, second_order, transposed=True)
    sel = ci_selection(n_seg, ci_segments)
    r = est.resample_index(N, num_resamples, seed)
    boot = dict(conf_level=conf_level, index=r, max_elements=max_elements)
    c1, cT = segment_cis(cols, d, (n_rail, n_seg), sel, second_order, **boot)
    sums = aggregate_sums(rows, pieces, d, (n_rail, n_seg), second_order, r, max_elements)
    agg = [est.aggregate_of_sums(s, conf_level) for s in sums]
    del rows
    return field_dataset(
        runs,
        names,
        Y.shape,
        Y.mean(axis=0),
        S1,
        ST,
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


def field_attrs(N, r, conf_level, seed, ci_segments, sel, second_order, min_log_sd) -> dict:
    """The attributes of a field Dataset (what made its numbers)."""
    return dict(
        {
            "title": "Sobol indices of ln(segment damage) along the rail (railslosh)",
            "output": "ln(damage_profile)",
            "estimators": "SALib 1.6 sobol: Saltelli 2010 (S1), Jansen (ST)",
            "aggregate": "Lamboni et al. 2011, Gamboa et al. 2014: sum_s V_i,s / sum_s V_s",
            "base_samples": N,
            "num_resamples": int(r.shape[1]),
            "conf_level": float(conf_level),
            "bootstrap_seed": int(seed or 0),
            "ci_segments": "all" if ci_segments is None else int(sel.size),
            "second_order_design": int(bool(second_order)),
            "min_log_sd": float(min_log_sd),
        }
    )


def mask_flat(field: xr.Dataset, min_log_sd: float = MIN_LOG_SD) -> xr.Dataset:
    """``field`` with the per-segment indices (S1, ST and their CIs) set to NaN where the
    standard deviation of ln(segment damage) over the A and B runs is below ``min_log_sd``
    (constant segments included), and the variables ``log_damage_sd`` and
    ``indices_masked``."""
    if not (np.isfinite(min_log_sd) and min_log_sd >= 0):
        raise StudyError(f"field.min_log_sd = {min_log_sd}: must be finite and >= 0")
    sd = np.sqrt(np.maximum(field["log_damage_variance"], 0.0))
    masked = (sd < min_log_sd) | field["zero_variance"].astype(bool)
    out = field.copy()
    for key in ("S1", "ST", "S1_conf", "ST_conf"):
        out[key] = field[key].where(~masked)
        out[key].attrs = dict(field[key].attrs)
    out["log_damage_sd"] = data_var(
        ("rail", "segment"),
        sd.transpose("rail", "segment").values,
        "standard deviation of ln(segment damage) over the A and B runs",
        "1",
    )
    out["indices_masked"] = data_var(
        ("rail", "segment"),
        masked.transpose("rail", "segment").values,
        f"True where ln(segment damage) varies too little for its indices to be read "
        f"(sd < {min_log_sd:g}: S1, ST and their CIs are NaN)",
        None,
    )
    return out


def segment_cis(cols, d: int, shape, sel, second_order: bool, **boot):
    """Bootstrap CI half-widths (rail, segment, parameter) of S1 and ST at the segments
    ``sel`` (NaN elsewhere)."""
    n_rail, n_seg = shape
    c1 = np.full((n_rail, n_seg, d), np.nan)
    cT = np.full((n_rail, n_seg, d), np.nan)
    if sel.size:
        which = (np.arange(n_rail)[:, None] * n_seg + sel[None, :]).ravel()
        b1, bT = est.sobol_bootstrap(cols[:, which], d, calc_second_order=second_order, **boot)
        c1[:, sel] = b1.reshape(n_rail, sel.size, d)
        cT[:, sel] = bT.reshape(n_rail, sel.size, d)
    return c1, cT


def aggregate_sums(
    rows, pieces, d: int, shape, second_order: bool, index, max_elements
) -> list[est.AggregateSums]:
    """Per rail, the sums behind the aggregated indices of the segments of ``rows`` (one row
    per (rail, segment), rails outer) and their resamples: added over blocks of segments."""
    n_rail, n_seg = shape
    out = []
    for i in range(n_rail):
        rail = slice(i * n_seg, (i + 1) * n_seg)
        out.append(
            est.aggregate_sums(
                rows[rail],
                d,
                second_order,
                pieces=est.Pieces(*(piece[rail] for piece in pieces)),
                transposed=True,
                index=index,
                max_elements=max_elements,
            )
        )
    return out


def field_dataset(
    runs, names, shape, log_mean, S1, ST, c1, cT, pieces, sel, agg, conf_level, plan, crs, *,
    N, r, seed, ci_segments, second_order, min_log_sd,
):  # fmt: skip
    """The field Dataset (docs/field.md's variables) of the pieces computed above: ``shape``
    (runs, rails, segments), ``log_mean`` (rail, segment) the mean of ln damage; the flat
    segments' indices masked (:func:`mask_flat`) and the settings as attributes
    (:func:`field_attrs`)."""
    n, n_rail, n_seg = shape
    d = len(names)
    rails = [str(r) for r in runs["rail"].values] if "rail" in runs.coords else list(RAILS[:n_rail])
    shape = (n_rail, n_seg, d)
    rsp, rs = ("rail", "segment", "parameter"), ("rail", "segment")
    ci = f"half-width of the {conf_level:g} bootstrap CI of"
    data = {
        "S1": data_var(rsp, S1.reshape(shape), "first-order Sobol index of ln(segment damage)"),
        "ST": data_var(rsp, ST.reshape(shape), "total-order Sobol index of ln(segment damage)"),
        "S1_conf": data_var(rsp, c1, f"{ci} S1 (NaN: not computed)"),
        "ST_conf": data_var(rsp, cT, f"{ci} ST (NaN: not computed)"),
        "log_damage_variance": data_var(
            rs,
            pieces.V.reshape(n_rail, n_seg),
            "variance of ln(segment damage) over the A and B runs "
            "(the estimators' normaliser; the weight in the aggregate)",
        ),
        "log_damage_mean": data_var(
            rs, log_mean, "mean over all runs of ln(segment damage)", "ln(N^n)"
        ),
        "zero_variance": data_var(
            rs,
            pieces.degenerate.reshape(n_rail, n_seg),
            "True where ln(segment damage) is constant (indices set to 0)",
            None,
        ),
        "ci_computed": data_var(
            ("segment",),
            np.isin(np.arange(n_seg), sel),
            "True where bootstrap CIs were computed",
            None,
        ),
    }
    for key, text in (("S1", "first-order"), ("ST", "total-order")):
        data[f"{key}_agg"] = data_var(
            ("rail", "parameter"),
            np.stack([a[key] for a in agg]),
            f"aggregated (generalised) {text} index of the whole ln-damage profile",
        )
        data[f"{key}_agg_conf"] = data_var(
            ("rail", "parameter"), np.stack([a[f"{key}_conf"] for a in agg]), f"{ci} {key}_agg"
        )
    coords = segment_coords(runs, plan, crs)
    coords["rail"] = ("rail", rails, {"long_name": "rail (right/left in the running direction)"})
    coords["parameter"] = ("parameter", names, {"long_name": "sampled parameter"})
    out = mask_flat(xr.Dataset(data, coords=coords), min_log_sd)
    out.attrs.update(
        field_attrs(N, r, conf_level, seed, ci_segments, sel, second_order, min_log_sd)
    )
    return out
