"""Running a study's design: chunks of runs through the streaming engine, and gathering."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.quantities.inputs import (
    CATEGORICAL,
    INPUTS,
    IRREGULARITY_FACTORS,
    RUN_QUANTITIES,
    category,
    defaults,
)
from railslosh.quantities.outputs import UNLOADING_LIMIT
from railslosh.simulation.lead_in import DEFAULT_LEAD_IN
from railslosh.track.speed import TRAIN_LENGTH

log = logging.getLogger(__name__)

#: factors that split a chunk into groups (their values go to the model or the track)
GROUPING = set(CATEGORICAL) | set(IRREGULARITY_FACTORS)

#: the model section's defaults (the configuration schema's, checked by the tests)
MODEL_DEFAULTS = {
    "sloshing_model": "paper",
    "hold": "foh",
    "layout": "paper",
    "cars": 1,
    "segment_length": 10.0,
    "references": ["frozen", "damped"],
    "unloading_limit": UNLOADING_LIMIT,
    "lead_in": DEFAULT_LEAD_IN,
    "cant_roll": True,
    "channels": [],
    "honour_stops": True,
    "train_length": TRAIN_LENGTH,
}


def run_chunk(
    track,
    samples: xr.Dataset,
    start: int,
    stop: int,
    *,
    fixed: Mapping | None = None,
    model: Mapping | None = None,
    irregularity: Mapping | None = None,
    backend: str = "auto",
    profile: bool = True,
) -> xr.Dataset:
    """Simulate runs [start, stop) of the design on ``track`` with the streaming engine.

    Runs whose system is unstable, or whose parameters fall outside the allowed ranges
    (possible with unbounded distributions), are kept as NaN with ``stable`` False and a
    ``failure`` reason.  Categorical factors (the liquid model) and, with an ``irregularity``
    spec (``{spectrum, class, band, seed, pool}``), the track class and realisation of each
    run split the runs into groups that share a model and a track; a run's realisation
    depends only on the spec, its class and its seed factor, never on the chunk.
    """
    model = {**MODEL_DEFAULTS, **(model or {})}
    fixed = dict(fixed or {})
    sub = samples.isel(run=slice(start, stop))
    n = sub.sizes["run"]

    def values(name):
        if name in sub.data_vars:
            return sub[name].values.astype(float)
        if name in fixed:
            return np.full(n, float(fixed.pop(name)))
        return None

    columns = {}
    for name, (_, key) in CATEGORICAL.items():
        v = values(name)
        if v is not None:
            columns[key] = category(name, np.clip(v, 0.0, 1.0))
    if irregularity:
        spec = dict(irregularity)
        cls = values("irregularity_class")
        if cls is not None:
            columns["class"] = np.clip(np.rint(cls), 1, 6).astype(int)
        u = values("irregularity_seed")
        if u is not None:
            pool = int(spec.get("pool", 8))
            columns["seed"] = int(spec.get("seed", 1)) + np.minimum(
                (np.clip(u, 0.0, 1.0) * pool).astype(int), pool - 1
            )
    # on a smooth track the irregularity factors have no effect (a study may sample them
    # for its irregular tracks): their indices there are zero
    keys = list(zip(*columns.values(), strict=True)) if columns else [()] * n
    parts, where = [], []
    groups = list(dict.fromkeys(keys))
    done = 0
    for g, key in enumerate(groups):
        idx = np.flatnonzero([k == key for k in keys])
        where.append(idx)
        choice = dict(zip(columns, key, strict=True))
        trk = track
        if irregularity:
            from railslosh.excitation import irregular

            spec = {k: v for k, v in irregularity.items() if k != "pool"}
            if "class" in choice:
                spec["class"] = int(choice["class"])
            if "seed" in choice:
                spec["seed"] = int(choice["seed"])
            trk = irregular.attach(
                track, irregular.from_spectrum(track, spec, offsets=wheel_offsets(model))
            )
        m = {**model, **{k: v for k, v in choice.items() if k not in ("class", "seed")}}
        part = _run(trk, sub.isel(run=idx), fixed, m, backend, profile)
        parts.append(part.assign_coords(run=sub["run"].values[idx]))
        done += idx.size
        if len(groups) > 1:
            log.info("group %d of %d (%s): %d of %d runs done", g + 1, len(groups), choice, done, n)
    if len(parts) == 1:
        return parts[0]
    res = place_runs(parts, where, n)  # (= concat, then sortby run: one pass, no copies)
    for key in columns:
        res.attrs[key] = "per run"
    return res


def wheel_offsets(model: Mapping) -> tuple[float, ...]:
    """The wheel positions of the model's axle layout (m): the irregularities are averaged
    over them (the car body feels the mean of its wheelsets; the ``paper`` layout's single
    contact point filters nothing; docs/irregularities.md, "What the car feels")."""
    from railslosh.damage.layout import axle_layout

    return axle_layout(model["layout"]).offsets


def _run(
    track, sub: xr.Dataset, fixed: dict, model: dict, backend: str, profile: bool
) -> xr.Dataset:
    """One group of runs: their inputs, the range check, the simulation, then what failed
    or lost a wheel's contact, and the flags ``stable`` (computed), ``valid``, ``failure``."""
    params, run_q, table1 = _inputs(sub, fixed)
    limits = getattr(track, "speed_limit", None)  # (a tuple of arrays has none)
    if limits is not None and ("speed_kmh" in sub.data_vars or "speed_kmh" in fixed):
        raise StudyError(  # (the configuration's check_speed_rule refuses it before any job)
            f"track {track.name!r} has speed limits ({track.speed_limit_source}): its runs follow "
            "a speed profile and take speed_factor, not speed_kmh (docs/speed.md); sample "
            "speed_factor, or set the track's speed_limits: none"
        )
    ok, reason = _in_range(params, run_q)
    res = _simulate(track, params, run_q, ok, table1, model, backend, profile)
    unstable = ~res["stable"].values.astype(bool) & ok
    reason[unstable] = "unstable system (roll stiffness below the gravity overturning moment)"
    ok &= ~unstable
    for name in res.data_vars if not ok.all() else ():  # (all succeeded: nothing to mask)
        if "run" in res[name].dims and res[name].dtype.kind == "f" and name not in sub.data_vars:
            res[name] = res[name].where(xr.DataArray(ok, dims="run"))
    valid = _without_lift_off(res, ok, reason)
    res.update(_flags(sub, ok, valid, reason))  # one merge
    return res


def _inputs(sub: xr.Dataset, fixed: dict) -> tuple[dict, dict, dict]:
    """The runs' vehicle parameters and run quantities (sampled, else fixed, else Table 1's
    or the registry's default), and Table 1."""
    fixed = dict(fixed)
    n = sub.sizes["run"]
    run_q = {
        name: np.full(n, float(fixed.pop(name, s.default)))
        for name, s in RUN_QUANTITIES.items()
        if name not in GROUPING
    }
    table1 = defaults()
    params = {k: np.full(n, float(v)) for k, v in fixed.items()}
    for k, v in table1.items():
        params.setdefault(k, np.full(n, v))
    for name in sub.data_vars:
        if name in GROUPING:
            continue
        target = run_q if name in RUN_QUANTITIES else params
        target[name] = sub[name].values.astype(float)
    return params, run_q, table1


def _in_range(params: dict, run_q: dict) -> tuple[np.ndarray, np.ndarray]:
    """Which runs have every input in its registry range, and why the others do not."""
    n = len(next(iter(params.values())))
    reason = np.array([""] * n, dtype=object)
    ok = np.ones(n, dtype=bool)
    for name, vals in params.items():
        bad = INPUTS[name].out_of_range(vals)
        reason[bad & ok] = f"{name} outside {INPUTS[name].allowed()}"
        ok &= ~bad
    for name, vals in run_q.items():
        bad = INPUTS[name].out_of_range(vals)
        reason[bad & ok] = f"{name} outside allowed range"
        ok &= ~bad
    return ok, reason


def _simulate(track, params, run_q, ok, table1, model, backend, profile) -> xr.Dataset:
    """damage_batch of the runs, the out-of-range ones on Table 1's values (masked later):
    at each run's speed profile on a track with speed limits, else at its constant
    speed_kmh."""
    from railslosh.damage.batch import damage_batch

    safe = {k: np.where(ok, v, table1[k]) for k, v in params.items()}

    def run_values(name):
        return np.where(ok, run_q[name], RUN_QUANTITIES[name].default)

    if getattr(track, "speed_limit", None) is None:
        speed = {"speed_kmh": run_values("speed_kmh")}
    else:
        speed = {"speed_profile": run_profiles(track, run_values, model)}
    return damage_batch(
        track,
        safe,
        **speed,
        exponent=run_values("damage_exponent"),
        layout=model["layout"],
        cars=int(model["cars"]),
        segment_length=float(model["segment_length"]),
        references=tuple(model["references"]),
        sloshing_model=model["sloshing_model"],
        hold=model["hold"],
        backend=backend,
        profile=profile,
        unloading_limit=float(model["unloading_limit"]),
        lead_in=float(model["lead_in"]),
        cant_roll=bool(model["cant_roll"]),
        channels=tuple(model.get("channels") or ()),
    )


def run_profiles(track, values, model: Mapping) -> np.ndarray:
    """(N, n_stations) speeds (m/s) of the runs on a track with limits: the running-time
    calculation of :func:`railslosh.track.speed.speed_profile` with each run's
    ``speed_factor``, ``max_speed_kmh``, ``acceleration``, ``braking`` (``values(name)``:
    the runs' values) and the model's ``honour_stops`` and ``train_length``."""
    from railslosh.constants import KMH
    from railslosh.track.speed import speed_profile

    model = {**MODEL_DEFAULTS, **model}
    return speed_profile(
        track,
        speed_factor=values("speed_factor"),
        max_speed=values("max_speed_kmh") * KMH,
        acceleration=values("acceleration"),
        braking=values("braking"),
        honour_stops=bool(model["honour_stops"]),
        train_length=float(model["train_length"]),
    )


def _without_lift_off(res: xr.Dataset, ok: np.ndarray, reason: np.ndarray) -> np.ndarray:
    """The computed runs whose wheels kept their contact (past lift-off the damage measures
    do not hold); the reason of the others names the rail and the station."""
    valid = ok.copy()
    if "lift_off" in res:
        lifted = res["lift_off"].values > 0
        for r, rail in enumerate(res["rail"].values):
            at = res["unloading_station"].values[:, r]
            new = lifted[:, r] & valid
            for i in np.flatnonzero(new):
                where = f" at {at[i]:.0f} m" if np.isfinite(at[i]) else ""
                reason[i] = f"wheel lift-off on the {rail} rail{where}"
            valid &= ~new
    return valid


def _flags(sub: xr.Dataset, ok, valid, reason) -> dict:
    """The sampled values (not the substitutes) and the runs' flags, as variables."""
    more = {name: sub[name].reset_coords(drop=True).variable for name in sub.data_vars}
    more["stable"] = xr.Variable(
        "run",
        ok,
        {"long_name": "True where the run was computed (stable system, parameters in range)"},
    )
    more["valid"] = xr.Variable(
        "run",
        valid,
        {
            "long_name": "True where the run's damage measures are valid "
            "(computed, no wheel lift-off)"
        },
    )
    more["failure"] = xr.Variable(
        "run",
        reason.astype(str),
        {"long_name": "why the run failed or is invalid (empty if it is valid)"},
    )
    return more


def _same(a, b) -> bool:
    try:
        return bool(np.array_equal(a, b)) if isinstance(a, np.ndarray) else bool(a == b)
    except (TypeError, ValueError):
        return False


def _common_attrs(dicts) -> dict:
    """The items every dict has with the same value (xarray's ``drop_conflicts``)."""
    first, *rest = dicts
    return {k: v for k, v in first.items() if all(k in d and _same(v, d[k]) for d in rest)}


def place_runs(parts, where, n: int) -> xr.Dataset:
    """The groups' Datasets of one chunk in the chunk's run order: part i holds the runs at
    positions ``where[i]`` of 0..n-1.  The same Dataset as ``xr.concat`` along run
    (variables without ``run`` from the first part, conflicting attributes dropped) followed
    by ``sortby("run")`` for runs in ascending order, written in one pass."""
    first = parts[0]
    variables = {}
    for name, var in first.variables.items():
        if "run" not in var.dims:
            variables[name] = var
            continue
        ax = var.dims.index("run")
        values = [p.variables[name].values for p in parts]
        shape = list(var.shape)
        shape[ax] = n
        out = np.empty(shape, dtype=np.result_type(*values))
        for idx, v in zip(where, values, strict=True):
            np.moveaxis(out, ax, 0)[idx] = np.moveaxis(v, ax, 0)
        attrs = _common_attrs([p.variables[name].attrs for p in parts])
        variables[name] = xr.Variable(var.dims, out, attrs, encoding=var.encoding)
    coords = {k: variables[k] for k in first.coords}
    data = {k: variables[k] for k in first.data_vars}
    return xr.Dataset(data, coords=coords, attrs=_common_attrs([p.attrs for p in parts]))


def _concat_runs(parts, combine_attrs: str) -> xr.Dataset:
    """Datasets of disjoint runs along ``run`` (variables without ``run`` taken from the first)."""
    return xr.concat(
        parts,
        dim="run",
        data_vars="minimal",
        coords="minimal",
        compat="override",
        combine_attrs=combine_attrs,
    )


def gather(
    chunks: Sequence[xr.Dataset], n_runs: int | None = None, *, prefix: bool = False
) -> xr.Dataset:
    """Concatenate chunks in run order; the runs must be 0..N-1 exactly once.  ``prefix``:
    the chunks may hold more runs, the first ``n_runs`` are kept (a level of a design that
    sampling.until_ci doubles: its last chunk also holds runs of the next level)."""
    chunks = list(chunks)
    first = [int(c["run"].values[0]) if c.sizes["run"] else 0 for c in chunks]
    chunks = [chunks[i] for i in np.argsort(first, kind="stable")]  # whole chunks first
    out = _concat_runs(chunks, "override")
    order = np.argsort(out["run"].values, kind="stable")
    if np.any(order != np.arange(order.size)):  # runs out of order within a chunk
        out = out.isel(run=order)
    runs = out["run"].values
    if prefix and n_runs is not None and runs.size > n_runs:
        out, runs = out.isel(run=slice(n_runs)), runs[:n_runs]
    if np.any(np.diff(runs) != 1) or runs[0] != 0 or (n_runs is not None and runs.size != n_runs):
        last = (n_runs or runs[-1] + 1) - 1
        raise StudyError(f"gathered chunks do not cover the runs 0..{last} exactly once")
    return out
