"""The scenario sweeps of the reproduction and :func:`compute`, which runs them all.

Beyond the paper's own scenarios: the ``modal`` sloshing model, the ``tank-car`` axle
layout, a variant of the track with abrupt curvature changes and the irregular track
(:mod:`.beyond`).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from railslosh.damage.batch import damage, damage_batch, stream_measures
from railslosh.damage.layout import axle_layout
from railslosh.simulation.response import natural_modes, simulate
from railslosh.simulation.setup import as_track
from railslosh.track.geometry import Track
from railslosh.track.speed import apply_speed_limits_option

from .beyond import IrregularStudy
from .beyond import study as irregular_study
from .physics import free_response_log, pendulum_frequency
from .settings import (
    CANT_ROLL,
    DAMPINGS,
    GRID_VARIABLES,
    LAWS,
    REFERENCES,
    SEGMENT_LENGTH,
    SPEEDS_KMH,
    Settings,
    scenario_params,
)
from .tracks import abrupt_track

log = logging.getLogger(__name__)


def scenario_grid(
    track,
    speeds,
    dampings,
    laws=LAWS,
    *,
    sloshing_model: str = "paper",
    layout: str = "paper",
    segment_length: float = SEGMENT_LENGTH,
    reference_ratios: bool = False,
) -> xr.Dataset:
    """One :func:`damage_batch` call over the product speeds x dampings x laws.

    Returns the measures over dims ``(speed, damping, law, rail)``; with
    ``reference_ratios`` also ``hot_spot_ratio_<ref>`` of each reference cargo.
    """
    trk = as_track(track)
    speeds = np.asarray(speeds, dtype=float)
    dampings = np.asarray(dampings, dtype=float)
    laws = np.asarray(laws, dtype=float)
    V, C, N = np.meshgrid(speeds, dampings, laws, indexing="ij")
    params = scenario_params(liquid_damping=C.ravel())
    kw = dict(
        speed_kmh=V.ravel(),
        exponent=N.ravel(),
        segment_length=segment_length,
        sloshing_model=sloshing_model,
        cant_roll=CANT_ROLL,
    )
    d = damage_batch(trk, params, layout=layout, references=REFERENCES, profile=False, **kw)
    if not bool(np.all(d["stable"].values)):
        raise RuntimeError("unstable scenario in the paper reproduction grid")
    rails = list(d["rail"].values)
    dims = ("speed", "damping", "law", "rail")
    data = {
        name: (dims, d[name].values.reshape(V.shape + (len(rails),)), d[name].attrs)
        for name in GRID_VARIABLES
    }
    if reference_ratios:
        lay = axle_layout(layout)
        for ref in REFERENCES:
            meas, *_ = stream_measures(trk, params, cargo=ref, layout=lay, **kw)
            data[f"hot_spot_ratio_{ref}"] = (
                dims,
                meas["hot_spot_ratio"].reshape(V.shape + (2,)),
                {"long_name": f"hot_spot_ratio of the '{ref}' reference cargo"},
            )
    out = xr.Dataset(
        data,
        coords={
            "speed": ("speed", speeds, {"units": "km/h"}),
            "damping": ("damping", dampings, {"units": "N m s/rad"}),
            "law": ("law", laws.astype(int)),
            "rail": ("rail", rails),
        },
    )
    out.attrs.update(
        sloshing_model=sloshing_model, layout=layout, segment_length=segment_length, track=trk.name
    )
    return out


def histories(
    track, speeds=SPEEDS_KMH, *, damping: float = DAMPINGS["medium"], sloshing_model: str = "paper"
) -> xr.Dataset:
    """Force, roll and slosh along the track for the three cargoes, dims (cargo, speed, station)."""
    trk = as_track(track)
    runs = []
    for cargo in ("sloshing", *REFERENCES):
        r = simulate(
            trk,
            scenario_params(liquid_damping=damping),
            speed_kmh=np.asarray(speeds, float),
            cargo=cargo,
            sloshing_model=sloshing_model,
            cant_roll=CANT_ROLL,
        )
        r = r[
            ["force_right", "force_left", "roll", "slosh", "lateral_acceleration", "total_weight"]
        ]
        runs.append(r.rename(run="speed").assign_coords(speed=np.asarray(speeds, float)))
    out = xr.concat(
        runs,
        dim=xr.DataArray(["sloshing", *REFERENCES], dims="cargo", name="cargo"),
        data_vars="all",
        coords="minimal",
        compat="override",
    )
    out.attrs.update(damping=damping, sloshing_model=sloshing_model, track=trk.name, ds=trk.ds)
    return out


def profiles(hist: xr.Dataset, laws=LAWS, *, segment_length: float = SEGMENT_LENGTH) -> xr.Dataset:
    """Segment damage of each cargo and speed of ``hist``
    (via :func:`railslosh.damage.batch.damage`).

    ``relative`` is the damage per segment over that of the static wheel load W/2.
    """
    out = []
    for cargo in hist["cargo"].values:
        per_law = []
        for n in laws:
            sim = hist.sel(cargo=cargo).rename(speed="run")
            sim.attrs["ds"] = hist.attrs["ds"]
            d = damage(sim, exponent=float(n), segment_length=segment_length)
            static = d["damage_total"] / (d["damage_index"] * d.sizes["segment"])
            per_law.append(
                xr.Dataset(
                    {
                        "damage_profile": d["damage_profile"],
                        "relative": d["damage_profile"] / static,
                        "damage_total": d["damage_total"],
                        "hot_spot_ratio": d["hot_spot_ratio"],
                    }
                ).rename(run="speed")
            )
        out.append(xr.concat(per_law, dim=xr.DataArray(list(laws), dims="law", name="law")))
    res = xr.concat(out, dim=xr.DataArray(list(hist["cargo"].values), dims="cargo", name="cargo"))
    return res.assign_coords(speed=hist["speed"].values)


@dataclass
class Reproduction:
    """Everything computed for the figures and the table."""

    settings: Settings
    track: Track
    track_path: str
    free: xr.Dataset  # dims (model, damping, time)
    modes: xr.Dataset  # dims (model, damping, mode); frozen/damped references; pendulum alone
    fill_modes: xr.Dataset  # slosh-mode frequency against fill level, both models
    grids: dict[str, xr.Dataset]  # paper, modal, tank-car, abrupt, point
    hist: xr.Dataset  # dims (cargo, speed, station)
    prof: xr.Dataset  # dims (cargo, law, speed, rail, segment)
    hist_modal: xr.Dataset
    hist_abrupt: xr.Dataset | None
    timings: dict[str, float] = field(default_factory=dict)
    rows: list = field(default_factory=list)  # table rows (table.Row), set by reproduce
    irregular: IrregularStudy | None = None  # the realisations on irregular track (beyond.py)


_MODELS = ("paper", "modal")


def _by_model(datasets: list[xr.Dataset], dampings: np.ndarray) -> xr.Dataset:
    out = xr.concat(datasets, dim=xr.DataArray(list(_MODELS), dims="model", name="model"))
    return out.assign_coords(damping=dampings)


def free_responses(s: Settings, dampings: np.ndarray) -> xr.Dataset:
    """Figure 3's free response of both sloshing models, dims (model, damping, time)."""
    free = [
        free_response_log(
            scenario_params(liquid_damping=dampings),
            sloshing_model=model,
            duration=s.free_duration,
            dt=s.free_dt,
            t_switch=s.free_switch,
            n_log=s.free_log_points,
        ).rename(run="damping")
        for model in _MODELS
    ]
    return _by_model(free, dampings)


def modes_of(dampings: np.ndarray) -> xr.Dataset:
    """Natural modes of both sloshing models per damping, with those of the reference cargoes."""
    modes = [
        natural_modes(scenario_params(liquid_damping=dampings), sloshing_model=model).rename(
            run="damping"
        )
        for model in _MODELS
    ]
    modes = _by_model(modes, dampings)
    for ref in REFERENCES:
        for model in _MODELS:
            m = natural_modes(scenario_params(), cargo=ref, sloshing_model=model)
            modes[f"{ref}_{model}_frequency"] = m["undamped_frequency"].rename(mode=f"mode_{ref}")
            modes[f"{ref}_{model}_damping_ratio"] = m["damping_ratio"].rename(mode=f"mode_{ref}")
    return modes


def fill_level_modes(s: Settings) -> xr.Dataset:
    """First sloshing frequency against fill level: coupled and pendulum alone, both models."""
    fills = np.linspace(0.1, 0.9, s.fill_points)
    fill_modes = {}
    for model in _MODELS:
        m = natural_modes(scenario_params(fill_level=fills), sloshing_model=model)
        fill_modes[f"coupled_{model}"] = ("fill_level", m["undamped_frequency"].values[:, 0])
        fill_modes[f"pendulum_{model}"] = ("fill_level", pendulum_frequency(fills, model))
    return xr.Dataset(fill_modes, coords={"fill_level": fills})


def compute(track_path, settings: Settings | None = None) -> Reproduction:
    """Run every scenario of the reproduction (no figures, no files)."""
    s = settings or Settings()
    t0 = time.perf_counter()
    timings = {}

    def tick(name):
        nonlocal t0
        t = time.perf_counter()
        timings[name] = t - t0
        t0 = t
        log.info("%-14s %6.2f s", name, timings[name])

    # the paper's constant speeds whatever limits the track file gives (docs/speed.md)
    trk = apply_speed_limits_option(as_track(track_path), "none", "paper track")
    dampings = np.array(list(DAMPINGS.values()))
    free = free_responses(s, dampings)
    tick("free response")
    modes = modes_of(dampings)
    fill_modes = fill_level_modes(s)
    tick("modes")

    speeds = s.sweep_speeds()
    grids = {"paper": scenario_grid(trk, speeds, s.damping_grid(), reference_ratios=True)}
    tick("paper grid")
    grids["modal"] = scenario_grid(
        trk, speeds, dampings, sloshing_model="modal", reference_ratios=True
    )
    tick("modal grid")
    grids["tank-car"] = scenario_grid(trk, speeds, dampings, layout="tank-car")
    tick("tank-car grid")
    grids["point"] = scenario_grid(
        trk, [SPEEDS_KMH[-1]], dampings, segment_length=trk.ds, reference_ratios=True
    )
    abrupt = abrupt_track(trk)
    hist_abrupt = None
    if abrupt is not None:
        grids["abrupt"] = scenario_grid(abrupt, SPEEDS_KMH, dampings, reference_ratios=True)
        hist_abrupt = histories(abrupt, [SPEEDS_KMH[-1]])
    tick("variants")
    hist = histories(trk)
    prof = profiles(hist)
    hist_modal = histories(trk, sloshing_model="modal")
    tick("histories")
    irregular = irregular_study(trk, speeds)
    tick("irregular")
    return Reproduction(
        s,
        trk,
        str(track_path),
        free,
        modes,
        fill_modes,
        grids,
        hist,
        prof,
        hist_modal,
        hist_abrupt,
        timings,
        irregular=irregular,
    )
