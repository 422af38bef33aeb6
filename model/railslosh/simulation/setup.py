"""Track + parameters to a ready batch, written once for every caller: resolve and broadcast
the parameters, build the continuous system, check stability, discretise on the track's
station grid, form the excitation and start from static equilibrium."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from railslosh import dynamics, excitation
from railslosh.constants import KMH
from railslosh.errors import ParameterError
from railslosh.excitation import irregular
from railslosh.quantities.inputs import RUN_QUANTITIES
from railslosh.simulation.lead_in import DEFAULT_LEAD_IN, check_lead_in, lead_in_state
from railslosh.vehicle.parameters import resolve


def as_track(track, ds: float | None = None):
    """Accept a Track, a path to a track file (or a prepared ``.nc``), or a
    (station, curvature[, cant]) tuple."""
    from railslosh.track.geometry import Track, track_from_arrays
    from railslosh.track.readers import load_track

    if isinstance(track, Track):
        return track
    if isinstance(track, tuple | list):
        station, curvature, *rest = track
        cant = rest[0] if rest else None
        station = np.asarray(station, dtype=float)
        step = float(ds) if ds is not None else float(np.median(np.diff(station)))
        return track_from_arrays(station, curvature, cant, name="arrays", ds=step)
    if str(track).endswith(".nc"):
        from railslosh.track.store import read_track_netcdf

        return read_track_netcdf(track)
    return load_track(track, **({} if ds is None else {"ds": ds}))


def _speeds(speed_kmh, n_runs):
    v = np.asarray(speed_kmh, dtype=float)
    if v.ndim > 1:
        raise ParameterError("speed_kmh must be a scalar or a 1-D array")
    if np.any(RUN_QUANTITIES["speed_kmh"].out_of_range(v)):
        raise ParameterError(
            f"speed_kmh must lie in {RUN_QUANTITIES['speed_kmh'].allowed()}, got "
            f"{np.ravel(v)[np.flatnonzero(RUN_QUANTITIES['speed_kmh'].out_of_range(np.ravel(v)))[0]]:g}"
        )
    if v.ndim == 1:
        if n_runs is not None and v.shape[0] != n_runs:
            raise ParameterError(
                f"speed_kmh has {v.shape[0]} values but the parameters have {n_runs} runs"
            )
        n_runs = v.shape[0]
    return v, n_runs


def prepare(
    params, speed_kmh, cargo="sloshing", sloshing_model="paper", inputs=dynamics.DEFAULT_INPUTS
):
    """Resolve parameters and speeds to N runs and build the continuous system with the
    system ``inputs``.

    Returns ``(p, v_kmh, n_runs, system)``; ``n_runs`` is None for a single scenario."""
    p, n_runs = resolve(params)
    v_kmh, n_runs = _speeds(speed_kmh, n_runs)
    n = n_runs or 1
    p = {k: np.broadcast_to(v, (n,)).astype(float) for k, v in p.items()}
    v_kmh = np.broadcast_to(v_kmh, (n,)).astype(float)
    system = dynamics.build_system(p, cargo, sloshing_model, inputs)
    return p, v_kmh, n_runs, system


@dataclass(frozen=True)
class Batch:
    """N runs ready for the engine on one track."""

    track: object
    p: dict
    v_kmh: np.ndarray  # (N,)
    n_runs: int | None  # None: a single scenario
    system: dynamics.System
    stable: np.ndarray  # (N,) bool
    disc: dynamics.Discrete
    excitation: excitation.Excitation
    x0: np.ndarray  # (N, n) state at the first station
    #: the speed profiles (:class:`railslosh.simulation.profile.ProfileRuns`), None at
    #: constant speed (``speed_kmh``); ``v_kmh`` is then each run's mean speed
    profile: object = None


def _channels(trk, channels, cant_roll=True):
    """The excitation channels: as given, or those of :func:`excitation.default_channels`
    (the design track, its cant's roll with ``cant_roll``, the irregularity when one is
    attached to the track)."""
    if channels is not None:
        return tuple(channels)
    has_irr = irregular.irregularity_of(trk) is not None
    return excitation.default_channels(trk, cant_roll, has_irr)


def check_speed_arguments(speed_kmh, speed_profile) -> None:
    """Exactly one of ``speed_kmh`` and ``speed_profile`` (ParameterError otherwise)."""
    if (speed_kmh is None) == (speed_profile is None):
        raise ParameterError(
            "give exactly one of speed_kmh (a constant speed per run, km/h) and speed_profile "
            "(the speeds at the track's stations, m/s, (n_runs, n_stations) or (n_stations,))"
            + (", not both" if speed_kmh is not None else "")
        )


def _profile_speeds(trk, params, speed_profile):
    """(speed (N, K) m/s, speed_kmh for :func:`prepare`: a constant row's 3.6 v, a varying
    row's mean speed) of a checked profile."""
    from railslosh.engine.profile import check_profile, grid
    from railslosh.memory import check_fits
    from railslosh.simulation.profile import constant_rows

    _, n_params = resolve(params)
    v = check_profile(speed_profile, trk.n_stations, n_params)
    batched = v.ndim == 2 or n_params is not None
    n = v.shape[0] if v.ndim == 2 else (n_params or 1)
    check_fits(  # the profile, its copy for the measures and the varying rows' (N x K each)
        3 * 8.0 * n * trk.n_stations,
        f"speed profiles of {n} runs x {trk.n_stations} stations",
        "run fewer runs at a time (a smaller chunk_size)",
    )
    rows = np.atleast_2d(v)
    if n_params is not None and rows.shape[0] == 1:
        rows = np.broadcast_to(rows, (n_params, rows.shape[1]))
    rows = np.ascontiguousarray(rows, dtype=float)
    const = constant_rows(rows)
    kmh = rows[:, 0] * 3.6  # a constant row is the run at speed_kmh = 3.6 v
    if (~const).any():
        g = grid(rows[~const], trk.ds)
        kmh = kmh.copy()
        kmh[~const] = g.mean_speed / KMH
    else:
        g = None
    return rows, (kmh if batched else kmh[0]), const, g


def prepare_batch(
    track,
    params,
    *,
    speed_kmh=None,
    speed_profile=None,
    cargo="sloshing",
    sloshing_model="paper",
    hold="foh",
    channels=None,
    irregularity=None,
    lead_in: float = DEFAULT_LEAD_IN,
    cant_roll: bool = True,
    extra_channels=(),
    wheel_offsets=None,
) -> Batch:
    """Everything the engine needs for N runs on ``track``.  On a track that starts straight
    and level the car starts at rest; on one that starts in a curve it arrives through a
    lead-in of ``lead_in`` metres from rest on a straight (:mod:`railslosh.simulation.lead_in`);
    ``lead_in=0`` starts it in the static equilibrium of the first station instead.

    ``irregularity`` (an :class:`~railslosh.excitation.irregular.Irregularity`, a spectrum
    spec such as ``{"spectrum": "fra", "class": 4, "seed": 7}`` or a measured CSV path) is
    attached to the track first.  ``channels`` default: ``lateral``, plus ``irregularity``
    when the track carries one.  The system gets exactly the inputs the channels drive, so
    a curvature-only batch is the one-input system (the compiled streaming kernel's).

    ``extra_channels``: channels of :data:`railslosh.excitation.CHANNELS` added to those
    (a study's ``model.channels``).
    ``cant_roll`` (default True): the cant and the cross-level roll the car through the
    plane's roll psi = (u + c) / e (docs/model.md, "The cant rolls the car"); False is the
    paper's assumption (the design cant only as the in-plane gravity -g u / e, the
    cross-level by psi'' = v^2 c'' / e), the computation of before, unchanged.
    ``wheel_offsets`` (m, the axle layout's): with ``cant_roll`` the car rests on the mean
    cant under its wheels (:func:`excitation.cant_roll.wheel_average`; the irregularity is
    averaged when it is made); None or a single point at 0: the cant at the car's station.

    ``speed_profile`` instead of ``speed_kmh``: the speeds (m/s) at the track's stations,
    (N, K) or (K,) for every run, v^2 linear in s between stations (docs/model.md,
    "Variable speed"); a row of equal values is the constant-speed run at 3.6 v km/h, the
    others are solved on their own time grids (``Batch.profile``)."""
    check_speed_arguments(speed_kmh, speed_profile)
    trk = as_track(track)
    if irregularity is not None:
        trk = irregular.attach(trk, irregular.irregularity_for(trk, irregularity))
    felt = trk  # the track as the car feels it
    if cant_roll and wheel_offsets is not None and np.any(np.asarray(wheel_offsets) != 0):
        from railslosh.excitation.cant_roll import wheel_average

        felt = replace(trk, cant=wheel_average(trk.cant, trk.ds, wheel_offsets))
    channels = _channels(felt, channels, cant_roll)
    channels += tuple(c for c in extra_channels if c not in channels)
    inputs = excitation.inputs_of(channels)
    if speed_profile is not None:
        rows, speed_kmh, const, grid = _profile_speeds(trk, params, speed_profile)
        if grid is not None and hold != "foh":
            raise ParameterError(
                f"hold '{hold}' with a varying speed_profile: the variable-speed solution is "
                "exact for the first-order hold only (hold='foh'; docs/model.md, 'Variable "
                "speed')"
            )
    p, v_kmh, n_runs, system = prepare(params, speed_kmh, cargo, sloshing_model, inputs)
    stable = dynamics.stable_runs(system)
    v = v_kmh * KMH
    dt = trk.ds / v
    if speed_profile is not None and grid is not None:
        dt = dt.copy()
        dt[~const] = grid.dt
    disc = dynamics.discretise(system, dt, hold)
    exc = excitation.build(felt, p, v, channels, inputs)
    if check_lead_in(lead_in) > 0:
        x0 = lead_in_state(
            system, disc, exc, np.zeros((system.n_runs, system.n_states)), lead_in, trk.ds
        )
    else:
        x0 = dynamics.equilibrium(system, exc.at(0))
    profile = None
    if speed_profile is not None:
        profile = _profile_runs(
            trk, felt, p, rows, const, grid, system, hold, channels, inputs, lead_in, x0,
            cargo, sloshing_model,
        )  # fmt: skip
    return Batch(trk, p, v_kmh, n_runs, system, stable, disc, exc, x0, profile)


def _profile_runs(
    trk, felt, p, rows, const, grid, system, hold, channels, inputs, lead_in, x0, cargo,
    sloshing_model,
):  # fmt: skip
    """The :class:`~railslosh.simulation.profile.ProfileRuns` of a batch; the varying rows'
    initial states written into ``x0``."""
    from railslosh.simulation import profile as sp

    n = system.n_runs
    idx = np.flatnonzero(~const)
    running_time = np.empty(n)
    running_time[const] = (trk.n_stations - 1) * trk.ds / rows[const, 0]
    pexc = None
    if idx.size:
        running_time[idx] = grid.running_time
        p_v = {k: np.asarray(a)[idx] for k, a in p.items()}
        pexc = excitation.build_profile(felt, p_v, channels, inputs)
        if pexc.feed_terms is not None:  # the force per rad/s^2 of psi'' (its feedthrough)
            s_psi = dynamics.build_system(
                p_v, cargo, sloshing_model, ("lateral_acceleration", "track_roll_acceleration")
            )
            pexc = replace(pexc, feed_gain=np.ascontiguousarray(s_psi.Dz[:, 0, 1]))
        x0[idx] = sp.initial_state(
            sp.take(system, idx, n), hold, felt, p_v, rows[idx, 0], pexc, grid, channels,
            inputs, lead_in, trk.ds,
        )  # fmt: skip
    return sp.ProfileRuns(rows, ~const, idx, grid, pexc, running_time)
