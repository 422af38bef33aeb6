"""Public simulation API: :func:`simulate`, :func:`free_response`, :func:`natural_modes`.

Speeds are given in km/h at this edge (``speed_kmh``) and converted to m/s inside.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from railslosh import dynamics
from railslosh.constants import KMH
from railslosh.errors import ParameterError
from railslosh.memory import check_fits
from railslosh.quantities.inputs import RUN_QUANTITIES
from railslosh.simulation.profile import history_batch
from railslosh.simulation.setup import as_track, prepare, prepare_batch
from railslosh.vehicle.parameters import PARAMETERS

__all__ = [
    "ALL_OUTPUTS",
    "VARIABLE_ATTRS",
    "as_track",
    "free_response",
    "natural_modes",
    "prepare",
    "run_coords",
    "simulate",
]

VARIABLE_ATTRS = {
    "force_right": {
        "units": "N",
        "long_name": "vertical wheel-rail force, all right-side wheels of one car",
    },
    "force_left": {
        "units": "N",
        "long_name": "vertical wheel-rail force, all left-side wheels of one car",
    },
    "roll": {
        "units": "rad",
        "long_name": "roll angle theta of the sprung body about the roll centre "
        "(+ toward the right rail)",
    },
    "slosh": {
        "units": "rad",
        "long_name": "slosh angle phi of the liquid pendulum from the downward vertical "
        "(+ toward the right rail)",
    },
    "lateral_acceleration": {
        "units": "m s-2",
        "long_name": "unbalanced lateral acceleration a = v^2 kappa - g u / e "
        "(+ toward the right rail)",
    },
}
ALL_OUTPUTS = tuple(VARIABLE_ATTRS)


def _check_stable(stable, p, n_runs):
    if n_runs is None and not bool(stable[0]):
        raise ParameterError(
            "the system is unstable for this parameter set (roll stiffness below the gravity "
            "overturning moment: 4 spring_stiffness (spring_track/2)^2 must exceed "
            "g (sprung_mass roll_arm + liquid mass tank_centre_height)); "
            + ", ".join(
                f"{k}={float(v[0]):g}"
                for k, v in p.items()
                if k
                in (
                    "spring_stiffness",
                    "spring_track",
                    "sprung_mass",
                    "roll_arm",
                    "fill_level",
                    "tank_centre_height",
                )
            )
        )


def run_coords(p: Mapping[str, np.ndarray], v_kmh: np.ndarray, n_runs, profile=None) -> dict:
    """Per-run parameter values as variables along ``run`` (or scalars).  With a speed
    ``profile`` (:class:`railslosh.simulation.profile.ProfileRuns`): ``speed_kmh`` is each
    run's mean speed over the line, and ``running_time`` (s) and ``peak_speed_kmh`` are added."""
    out = {}
    for name, vals in p.items():
        spec = PARAMETERS[name]
        data = vals if n_runs is not None else float(vals[0])
        out[name] = xr.Variable(
            ("run",) if n_runs is not None else (),
            data,
            {"units": spec.unit, "long_name": spec.long_name},
        )
    speed = RUN_QUANTITIES["speed_kmh"]
    dims = ("run",) if n_runs is not None else ()

    def per_run(values):
        return values if n_runs is not None else float(values[0])

    long_name = speed.long_name
    if profile is not None:
        long_name = "mean running speed over the line (its length / running time)"
    out["speed_kmh"] = xr.Variable(
        dims, per_run(v_kmh), {"units": speed.unit, "long_name": long_name}
    )
    if profile is not None:
        out["running_time"] = xr.Variable(
            dims,
            per_run(profile.running_time),
            {"units": "s", "long_name": "running time over the line at the speed profile"},
        )
        out["peak_speed_kmh"] = xr.Variable(
            dims,
            per_run(profile.speed.max(axis=1) / KMH),
            {"units": "km/h", "long_name": "highest speed of the run's speed profile"},
        )
    return out


def simulate(
    track,
    params: Mapping | None = None,
    *,
    speed_kmh=None,
    speed_profile=None,
    cargo: str = "sloshing",
    sloshing_model: str = "paper",
    hold: str = "foh",
    outputs=ALL_OUTPUTS,
    ds: float | None = None,
    cant_roll: bool = True,
    wheel_offsets=None,
) -> xr.Dataset:
    """Simulate the tank car along ``track``.

    ``params`` maps parameter names (see :data:`railslosh.vehicle.parameters.PARAMETERS`) to
    scalars or 1-D arrays (broadcast to dimension ``run``); ``speed_kmh`` is a scalar or per
    run.
    The car starts in static equilibrium under the track's initial lateral acceleration
    (at rest relative to the car if the track starts straight).  Returns a Dataset over
    ``station`` (and ``run`` when batched) with the requested ``outputs``.  An unstable
    parameter set raises :class:`ParameterError` for a single run; in a batch it gives NaN
    and ``stable = False``.  ``cant_roll``: the cant rolls the car (default; False: the
    paper's assumption, docs/model.md "The cant rolls the car"); ``wheel_offsets`` (m, an
    axle layout's): the car rests on the mean cant under its wheels (default: at one point).

    ``speed_profile`` instead of ``speed_kmh``: the speeds (m/s) at the track's stations,
    (n_runs, n_stations) or (n_stations,), v^2 linear in s between stations (docs/model.md,
    "Variable speed").  A varying run is solved on its own time grid and its outputs are
    interpolated linearly in s to the stations; ``speed`` (m/s) is added along the stations,
    ``running_time`` and ``peak_speed_kmh`` per run, and ``speed_kmh`` is the mean speed.
    """
    unknown = set(outputs) - set(ALL_OUTPUTS)
    if unknown:
        raise ParameterError(
            f"unknown outputs {sorted(unknown)}; allowed: {', '.join(ALL_OUTPUTS)}"
        )
    trk = as_track(track, ds)
    bt = prepare_batch(
        trk,
        params,
        speed_kmh=speed_kmh,
        speed_profile=speed_profile,
        cargo=cargo,
        sloshing_model=sloshing_model,
        hold=hold,
        cant_roll=cant_roll,
        wheel_offsets=wheel_offsets,
    )
    p, v_kmh, n_runs, system, stable = bt.p, bt.v_kmh, bt.n_runs, bt.system, bt.stable
    _check_stable(stable, p, n_runs)
    z, lateral = history_batch(bt)
    z[~stable] = np.nan
    data = {
        "force_right": z[:, 0],
        "force_left": system.total_weight[:, None] - z[:, 0],
        "roll": z[:, 1],
        "slosh": z[:, 2],
        "lateral_acceleration": lateral,
    }
    dims = ("run", "station")
    sel = (lambda a: a) if n_runs is not None else (lambda a: a[0])
    dims = dims if n_runs is not None else ("station",)
    ds_out = xr.Dataset(
        {name: xr.Variable(dims, sel(data[name]), VARIABLE_ATTRS[name]) for name in outputs},
        coords={
            "station": xr.Variable(
                "station", trk.station, {"units": "m", "long_name": "distance along the track"}
            )
        },
    )
    for name, var in run_coords(p, v_kmh, n_runs, bt.profile).items():
        ds_out[name] = var
    if bt.profile is not None:
        ds_out["speed"] = xr.Variable(
            dims,
            sel(bt.profile.speed),
            {"units": "m s-1", "long_name": "speed profile v(s) of the run (v^2 linear in s)"},
        )
        ds_out.attrs["speed_profile_outputs"] = (
            "solved on each varying run's uniform time grid, interpolated linearly in s to the "
            "stations (docs/engine.md, 'Variable speed')"
        )
    ds_out["stable"] = xr.Variable(
        dims[:-1],
        sel(stable),
        {"long_name": "True where the system is asymptotically stable or marginal"},
    )
    ds_out["static_gain"] = xr.Variable(
        dims[:-1],
        sel(dynamics.static_gain(system)),
        {
            "units": "N s2 m-1",
            "long_name": "quasi-static right-side force per unit lateral acceleration",
        },
    )
    ds_out["total_weight"] = xr.Variable(
        dims[:-1],
        sel(system.total_weight),
        {"units": "N", "long_name": "weight of sprung body and liquid"},
    )
    ds_out.attrs.update(
        {
            "cargo": cargo,
            "sloshing_model": sloshing_model,
            "hold": hold,
            "cant_roll": int(bool(cant_roll)),
            "track": trk.name,
            "track_source": str(trk.source),
            "ds": trk.ds,
            "title": "Tank-car response along a track (railslosh)",
        }
    )
    return ds_out


def free_response(
    params: Mapping | None = None,
    *,
    initial_slosh_rate: float = 0.1,
    duration: float = 200.0,
    dt: float = 1e-3,
    cargo: str = "sloshing",
    sloshing_model: str = "paper",
) -> xr.Dataset:
    """Free response from rest with phi'(0) = initial_slosh_rate (the paper's Figure 3)."""
    if not (np.isfinite(duration) and duration > 0 and np.isfinite(dt) and 0 < dt <= duration):
        raise ParameterError("duration and dt must be positive with dt <= duration (s)")
    p, v_kmh, n_runs, system = prepare(params, 1.0, cargo, sloshing_model)
    _, stable = dynamics.stability(system)
    _check_stable(stable, p, n_runs)
    disc = dynamics.discretise(system, dt, "zoh")
    n_steps = int(round(duration / dt)) + 1
    check_fits(  # the states and outputs of every step are kept
        8.0 * system.n_runs * n_steps * (2 * system.n_states + system.Cz.shape[1] + 1),
        f"duration {duration:g} s at dt {dt:g} s ({n_steps:.3g} time steps)",
        "shorten --duration or raise --dt",
    )
    x = np.zeros((system.n_runs, system.n_states))
    if cargo == "frozen":
        x[:, 1] = -initial_slosh_rate  # phi' = -theta'
    else:
        x[:, 1] = initial_slosh_rate
    states = np.empty((system.n_runs, n_steps, system.n_states))
    for k in range(n_steps):
        states[:, k] = x
        x = np.einsum("nij,nj->ni", disc.Phi, x)
    z = np.einsum("noj,nkj->nok", system.Cz, states)
    time = np.arange(n_steps) * dt
    dims = ("run", "time") if n_runs is not None else ("time",)
    sel = (lambda a: a) if n_runs is not None else (lambda a: a[0])
    out = xr.Dataset(
        {
            "roll": xr.Variable(dims, sel(z[:, 1]), VARIABLE_ATTRS["roll"]),
            "slosh": xr.Variable(dims, sel(z[:, 2]), VARIABLE_ATTRS["slosh"]),
        },
        coords={"time": xr.Variable("time", time, {"units": "s", "long_name": "time"})},
    )
    for name, var in run_coords(p, v_kmh, n_runs).items():
        if name != "speed_kmh":
            out[name] = var
    out.attrs.update(
        {
            "cargo": cargo,
            "sloshing_model": sloshing_model,
            "initial_slosh_rate": initial_slosh_rate,
            "title": "Free response of roll and slosh (railslosh)",
        }
    )
    return out


def natural_modes(
    params: Mapping | None = None, *, cargo: str = "sloshing", sloshing_model: str = "paper"
) -> xr.Dataset:
    """Natural frequencies (Hz) and damping ratios of each mode, lowest first."""
    p, v_kmh, n_runs, system = prepare(params, 1.0, cargo, sloshing_model)
    m = dynamics.modes(system)
    dims = ("run", "mode") if n_runs is not None else ("mode",)
    sel = (lambda a: a) if n_runs is not None else (lambda a: a[0])
    nm = m.undamped_frequency_hz.shape[1]
    out = xr.Dataset(
        {
            "undamped_frequency": xr.Variable(
                dims,
                sel(m.undamped_frequency_hz),
                {"units": "Hz", "long_name": "undamped natural frequency"},
            ),
            "damped_frequency": xr.Variable(
                dims,
                sel(m.frequency_hz),
                {"units": "Hz", "long_name": "damped natural frequency (0 if over-damped)"},
            ),
            "damping_ratio": xr.Variable(
                dims, sel(m.damping_ratio), {"units": "1", "long_name": "modal damping ratio"}
            ),
        },
        coords={"mode": np.arange(1, nm + 1)},
    )
    out.attrs.update({"cargo": cargo, "sloshing_model": sloshing_model})
    return out
