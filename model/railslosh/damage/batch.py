"""Rail damage by power laws (the paper's eq. (9)), segment profiles and hot-spot measures.

Damage at rail position s_k: D_k = cars * sum_j (F(s_k - d_j) / n_w)^n, the sum over the
n_w wheels of one side of a car at offsets d_j from the car centre; F is that side's
total force.  Offsets are rounded to the station grid (error <= ds/2).  Only rail
positions that every wheel has passed count ("valid range"); they are grouped into
segments of ``segment_length`` from the start of the valid range (the last partial
segment is dropped).  See docs/damage.md.

Two paths give the same numbers: :func:`damage` from a full ``simulate`` result, and
:func:`damage_batch`, which streams (no N x stations arrays).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from functools import lru_cache

import numpy as np
import xarray as xr

from railslosh import dynamics
from railslosh.constants import KMH
from railslosh.damage.layout import LAYOUTS, AxleLayout, axle_layout, check_exponent
from railslosh.damage.segments import SegmentPlan
from railslosh.errors import ParameterError
from railslosh.quantities import outputs
from railslosh.quantities.inputs import RUN_QUANTITIES
from railslosh.simulation.lead_in import DEFAULT_LEAD_IN
from railslosh.simulation.profile import stream_batch
from railslosh.simulation.response import run_coords
from railslosh.simulation.setup import as_track, check_speed_arguments, prepare_batch
from railslosh.track.curves import track_elements

log = logging.getLogger(__name__)


def _lap(t0: float) -> float:
    return time.perf_counter() - t0


__all__ = [
    "LAYOUTS",
    "RAILS",
    "REFERENCES",
    "AxleLayout",
    "SegmentPlan",
    "axle_layout",
    "check_exponent",
    "damage",
    "damage_batch",
    "measures",
    "stream_measures",
]

RAILS = outputs.RAILS
REFERENCES = outputs.REFERENCES


def measures(ctx: outputs.MeasureContext) -> dict[str, np.ndarray]:
    """Every registered measure of one cargo (:mod:`railslosh.quantities.outputs`)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return {s.name: s.compute(ctx) for s in outputs.measures()}


def _context(
    seg,
    static_seg,
    fmax,
    fmin,
    plan: SegmentPlan,
    *,
    W,
    static_gain=None,
    fmin_station=None,
    unloading_limit=outputs.UNLOADING_LIMIT,
    track=None,
    speed=None,
) -> outputs.MeasureContext:
    return outputs.MeasureContext(
        seg,
        static_seg,
        fmax,
        fmin,
        plan.segment_start() + plan.segment_length / 2,
        static_force=0.5 * np.asarray(W, dtype=float),
        fmin_station=fmin_station,
        static_gain=static_gain,
        unloading_limit=unloading_limit,
        curvature=None if track is None else track.curvature,
        cant=None if track is None else track.cant,
        speed=speed,
        station=None if track is None else track.station,
    )


def invalidate_lift_off(meas: dict) -> np.ndarray:
    """Set the damage measures of runs whose wheels lift off to NaN (the linear model does
    not hold past lift-off); returns the lift-off mask (N,)."""
    lifted = np.asarray(meas["min_force"] < 0).any(axis=1)
    if lifted.any():
        for spec in outputs.measures():
            if not spec.valid_after_lift_off and spec.name in meas:
                meas[spec.name] = np.where(
                    _expand(lifted, meas[spec.name]), np.nan, meas[spec.name]
                )
    return lifted


def _expand(mask, arr):
    return mask.reshape(mask.shape + (1,) * (np.ndim(arr) - 1))


def _static_segment(W, exponent, plan: SegmentPlan) -> np.ndarray:
    n_w = plan.layout.n_wheels
    return plan.layout.cars * n_w * plan.steps_per_segment * (0.5 * W / n_w) ** exponent


def _element_coords(elements) -> dict:
    """The coordinates of the ``element`` dimension (the track's curves and straights)."""
    return {
        "element": ("element", np.arange(len(elements))),
        "element_kind": ("element", elements["kind"].to_numpy(dtype=str)),
        "element_start": (
            "element",
            elements["start"].to_numpy(dtype=float),
            {"units": "m", "long_name": "element start station"},
        ),
        "element_end": (
            "element",
            elements["end"].to_numpy(dtype=float),
            {"units": "m", "long_name": "element end station (the next element's start)"},
        ),
        "element_radius": (
            "element",
            elements["radius_m"].to_numpy(dtype=float),
            {"units": "m", "long_name": "smallest radius of a curve (NaN on a straight)"},
        ),
    }


def _to_dataset(
    meas: dict, plan: SegmentPlan, batched: bool, rails=RAILS, elements=None
) -> xr.Dataset:
    rail_idx = [RAILS.index(r) for r in rails]
    start = plan.segment_start()
    coords = {
        "rail": ("rail", list(rails)),
        "segment": ("segment", np.arange(plan.n_segments)),
        "segment_start": ("segment", start, {"units": "m", "long_name": "segment start station"}),
        "segment_centre": (
            "segment",
            start + plan.segment_length / 2,
            {"units": "m", "long_name": "segment centre station"},
        ),
    }
    data = {}
    for name, arr in meas.items():
        if np.ndim(arr) == 1:  # one value per run
            dims = ("run",)
        else:
            if rail_idx != list(range(len(RAILS))):
                arr = np.take(arr, rail_idx, axis=1)
            third = "element" if outputs.spec_of(name).per_element else "segment"
            dims = ("run", "rail", third) if arr.ndim == 3 else ("run", "rail")
            if third == "element" and elements is None:
                raise ValueError(f"{name}: per element, but the track's elements are not given")
        if not batched:
            arr, dims = arr[0], dims[1:]
        data[name] = xr.Variable(dims, arr, outputs.attrs_of(name))
    if elements is not None:
        coords.update(_element_coords(elements))
    out = xr.Dataset(data, coords=coords)
    out.attrs.update(
        {
            "layout": plan.layout.name,
            "cars": plan.layout.cars,
            "wheel_offsets": np.asarray(plan.layout.offsets),
            "segment_length": plan.segment_length,
            "valid_range_start": plan.rail_first * plan.ds,
            "valid_range_end": plan.rail_last * plan.ds,
            "valid_range_note": "rail positions every wheel has passed; whole segments only",
        }
    )
    return out


def damage(
    result: xr.Dataset,
    *,
    exponent,
    layout: str | AxleLayout = "paper",
    segment_length: float = 10.0,
    rails=RAILS,
    cars: int = 1,
) -> xr.Dataset:
    """Damage measures from a full :func:`model.simulate` result (force histories kept)."""
    lay = layout if isinstance(layout, AxleLayout) else axle_layout(layout, cars=cars)
    for r in rails:
        if r not in RAILS:
            raise ParameterError(f"rail '{r}' is not one of: {', '.join(RAILS)}")
    batched = "run" in result.dims
    fr = np.atleast_2d(result["force_right"].values)
    fl = np.atleast_2d(result["force_left"].values)
    n = fr.shape[0]
    e = np.broadcast_to(check_exponent(exponent), (n,))
    ds = float(result.attrs.get("ds", result["station"].values[1] - result["station"].values[0]))
    plan = SegmentPlan(fr.shape[1], ds, lay, segment_length)
    seg = (
        np.stack([plan.segments_from_history(fr, e), plan.segments_from_history(fl, e)], axis=1)
        * lay.cars
    )
    W = np.atleast_1d(result["total_weight"].values)
    fmax = np.stack([fr.max(axis=1), fl.max(axis=1)], axis=1)
    fmin = np.stack([fr.min(axis=1), fl.min(axis=1)], axis=1)
    station = result["station"].values
    fmin_station = np.stack([station[fr.argmin(axis=1)], station[fl.argmin(axis=1)]], axis=1)
    gain = np.atleast_1d(result["static_gain"].values) if "static_gain" in result else None
    ctx = _context(
        seg,
        _static_segment(W, e, plan),
        fmax,
        fmin,
        plan,
        W=W,
        fmin_station=fmin_station,
        static_gain=gain,
    )
    meas = measures(ctx)
    if gain is None:  # a result without the system's quasi-static gain
        meas.pop("overturning_acceleration")
    for name in ("cant_deficiency_max", "cant_deficiency_share", "cant_excess_max"):
        meas.pop(name)  # a force history does not carry the track's curvature and cant
    meas.pop("cant_excess_share")
    meas.pop("damage_element")  # nor the curves and straights
    invalidate_lift_off(meas)
    out = _to_dataset(meas, plan, batched, rails)
    out.attrs["damage_exponent"] = float(e[0]) if np.all(e == e[0]) else "per run"
    return out


@lru_cache(maxsize=16)
def _plan(n_stations: int, ds: float, layout: AxleLayout, segment_length: float) -> SegmentPlan:
    """The segment plan of a track grid, once for all cargoes (and chunks) of a study."""
    return SegmentPlan(n_stations, ds, layout, segment_length)


def _mask_unstable(values: dict, bad: np.ndarray, keep: tuple = ()) -> None:
    """NaN for the runs ``bad`` in every array of ``values`` (in place), copying only an
    array that is read-only or shares memory with another one or with ``keep``."""
    done = []
    for k, v in values.items():
        v = np.asarray(v, dtype=float)
        if bad.any():
            if not v.flags.writeable or any(np.may_share_memory(v, o) for o in (*done, *keep)):
                v = v.copy()
            v[bad] = np.nan
        values[k] = v
        done.append(v)


class _LazyMeasures(Mapping):
    """A cargo's measures, each computed on first access (a reference cargo's: only those
    the comparisons use), with the unstable runs NaN."""

    def __init__(self, ctx: outputs.MeasureContext, stable: np.ndarray):
        self._ctx, self._bad, self._done = ctx, ~stable, {}
        self._names = [s.name for s in outputs.measures()]

    def __getitem__(self, name):
        if name not in self._done:
            if name not in self._names:
                raise KeyError(name)
            with np.errstate(divide="ignore", invalid="ignore"):
                one = {name: outputs.OUTPUTS[name].compute(self._ctx)}
            c = self._ctx  # the context stays as it is: a result sharing its memory is copied
            _mask_unstable(one, self._bad, (c.segment_damage, c.static_segment, c.fmax, c.fmin))
            self._done[name] = one[name]
        return self._done[name]

    def __iter__(self):
        return iter(self._names)

    def __len__(self):
        return len(self._names)


def _speeds(bt) -> np.ndarray:
    """The runs' speeds for the measures: (N,) m/s at constant speed, (N, K) at the stations
    with a speed profile (a constant row as its constant-speed run has it)."""
    v = bt.v_kmh * KMH
    if bt.profile is None or bt.profile.idx.size == 0:
        return v
    out = np.array(bt.profile.speed, dtype=float)
    ci = bt.profile.constant_idx
    out[ci] = np.asarray(v)[ci, None]
    return out


def stream_measures(
    track,
    params,
    *,
    speed_kmh=None,
    exponent,
    cargo="sloshing",
    layout: AxleLayout,
    segment_length=10.0,
    sloshing_model="paper",
    hold="foh",
    backend="auto",
    unloading_limit=outputs.UNLOADING_LIMIT,
    lead_in=DEFAULT_LEAD_IN,
    lazy: bool = False,
    cant_roll: bool = True,
    channels=(),
    speed_profile=None,
    batch_out: list | None = None,
):
    """Streaming simulation + damage for one cargo:
    (measures dict, stable (N,), plan, p, v_kmh, n_runs).

    ``lazy``: the measures as a mapping that computes each on first access.
    ``speed_profile`` (m/s at the stations) instead of ``speed_kmh``: see
    :func:`railslosh.simulation.setup.prepare_batch`; ``v_kmh`` is then each run's mean
    speed.  ``batch_out``, a list, receives the batch."""
    bt = prepare_batch(
        track,
        params,
        speed_kmh=speed_kmh,
        speed_profile=speed_profile,
        cargo=cargo,
        sloshing_model=sloshing_model,
        hold=hold,
        lead_in=lead_in,
        cant_roll=cant_roll,
        wheel_offsets=layout.offsets,
        extra_channels=channels,
    )
    trk, system, stable = bt.track, bt.system, bt.stable
    e = np.broadcast_to(check_exponent(exponent), (system.n_runs,)).astype(float)
    plan = _plan(int(trk.curvature.size), float(trk.ds), layout, float(segment_length))
    if batch_out is not None:
        batch_out.append(bt)
    seg, fmax, fmin = stream_batch(
        bt,
        e,
        1.0 / layout.n_wheels,
        plan.bin_of_step,
        plan.n_bins,
        backend=backend,
        targets=plan.bin_targets,  # the kernel sums the bins into the segments
        n_out=plan.n_segments,
    )
    if layout.cars != 1:
        seg *= layout.cars
    ctx = _context(
        seg,
        _static_segment(system.total_weight, e, plan),
        fmax,
        fmin,
        plan,
        W=system.total_weight,
        static_gain=dynamics.static_gain(system),
        unloading_limit=unloading_limit,
        track=trk,
        speed=_speeds(bt),
    )
    if lazy:
        return _LazyMeasures(ctx, stable), stable, plan, bt.p, bt.v_kmh, bt.n_runs
    meas = measures(ctx)
    _mask_unstable(meas, ~stable)  # all computed: the context may change now
    return meas, stable, plan, bt.p, bt.v_kmh, bt.n_runs


def damage_batch(
    track,
    params=None,
    *,
    speed_kmh=None,
    speed_profile=None,
    exponent,
    layout: str | AxleLayout = "paper",
    cars: int = 1,
    segment_length: float = 10.0,
    references=REFERENCES,
    sloshing_model: str = "paper",
    hold: str = "foh",
    backend: str = "auto",
    profile: bool = True,
    unloading_limit: float = outputs.UNLOADING_LIMIT,
    lead_in: float = DEFAULT_LEAD_IN,
    cant_roll: bool = True,
    channels=(),
) -> xr.Dataset:
    """Streaming damage study of N runs: measures of the sloshing cargo, and
    ``sloshing_effect_<ref>`` and ``peak_increment_<ref>`` (percent) against each
    reference cargo in ``references``.  ``channels``: excitation channels added to the
    track's own (:func:`railslosh.simulation.setup.prepare_batch`'s ``extra_channels``).
    ``speed_profile`` (m/s at the stations, (N, K) or (K,)) instead of ``speed_kmh``: each
    run at its speed profile (docs/model.md, "Variable speed"); ``speed_kmh`` in the result
    is then the run's mean speed, with ``running_time`` and ``peak_speed_kmh``."""
    check_speed_arguments(speed_kmh, speed_profile)
    lay = layout if isinstance(layout, AxleLayout) else axle_layout(layout, cars=cars)
    for ref in references:
        if ref not in REFERENCES:
            raise ParameterError(f"reference '{ref}' is not one of: {', '.join(REFERENCES)}")
    kw = dict(
        speed_kmh=speed_kmh,
        speed_profile=speed_profile,
        exponent=exponent,
        layout=lay,
        segment_length=segment_length,
        sloshing_model=sloshing_model,
        hold=hold,
        backend=backend,
        unloading_limit=unloading_limit,
        lead_in=lead_in,
        cant_roll=cant_roll,
        channels=tuple(channels),
    )
    trk = as_track(track)
    t0 = time.perf_counter()
    held = []
    meas, stable, plan, p, v_kmh, n_runs = stream_measures(
        trk, params, cargo="sloshing", batch_out=held, **kw
    )
    n = int(np.size(v_kmh))
    log.info(
        "%d runs x %d stations, the sloshing cargo in %.1f s; its %d reference cargoes next",
        n,
        trk.n_stations,
        _lap(t0),
        len(references),
    )
    batched = n_runs is not None
    invalidate_lift_off(meas)
    extra = {}
    for ref in references:
        rm, rstable, *_ = stream_measures(trk, params, cargo=ref, lazy=True, **kw)
        stable = stable & rstable
        ref_lifted = np.asarray(rm["min_force"] < 0).any(axis=1)  # the reference's wheels
        with np.errstate(divide="ignore", invalid="ignore"):
            for spec in outputs.comparisons():
                value = spec.compute(meas, rm)
                if not spec.valid_after_lift_off and ref_lifted.any():
                    value = np.where(_expand(ref_lifted, value), np.nan, value)
                extra[f"{spec.name}_{ref}"] = value
    if not profile:
        meas.pop("damage_profile")
    elements = track_elements(held[0].track.station, held[0].track.curvature)
    out = _to_dataset({**meas, **extra}, plan, batched, elements=elements)
    # added in one merge (one per variable costs ~1 ms each)
    more = run_coords(p, v_kmh, n_runs, held[0].profile)
    more["damage_exponent"] = xr.Variable(
        ("run",) if batched else (),
        np.broadcast_to(exponent, (len(stable),)) if batched else float(np.asarray(exponent)),
        {
            "units": RUN_QUANTITIES["damage_exponent"].unit,
            "long_name": RUN_QUANTITIES["damage_exponent"].long_name,
        },
    )
    more["stable"] = xr.Variable(
        ("run",) if batched else (),
        stable if batched else bool(stable[0]),
        {"long_name": "True where the sloshing and all reference systems are stable"},
    )
    out.update(more)
    out.attrs.update(
        {
            "track": trk.name,
            "ds": trk.ds,
            "sloshing_model": sloshing_model,
            "hold": hold,
            "references": list(references),
            "unloading_limit": unloading_limit,
            "lead_in": lead_in,
            "cant_roll": int(bool(cant_roll)),
        }
    )
    return out
