"""Track + parameters to a ready batch, written once for every caller: resolve and broadcast
the parameters, build the continuous system, check stability, discretise on the track's
station grid, form the excitation and start from static equilibrium."""

from __future__ import annotations

from dataclasses import dataclass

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


def _channels(trk, channels, cant_roll=True):
    """The excitation channels: as given, or those of :func:`excitation.default_channels`
    (the design track, its cant's roll with ``cant_roll``, the irregularity when one is
    attached to the track)."""
    if channels is not None:
        return tuple(channels)
    has_irr = irregular.irregularity_of(trk) is not None
    return excitation.default_channels(trk, cant_roll, has_irr)


def prepare_batch(
    track,
    params,
    *,
    speed_kmh,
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
    averaged when it is made); None or a single point at 0: the cant at the car's station."""
    trk = as_track(track)
    if irregularity is not None:
        trk = irregular.attach(trk, irregular.irregularity_for(trk, irregularity))
    felt = trk  # the track as the car feels it
    if cant_roll and wheel_offsets is not None and np.any(np.asarray(wheel_offsets) != 0):
        from dataclasses import replace

        from railslosh.excitation.cant_roll import wheel_average

        felt = replace(trk, cant=wheel_average(trk.cant, trk.ds, wheel_offsets))
    channels = _channels(felt, channels, cant_roll)
    channels += tuple(c for c in extra_channels if c not in channels)
    inputs = excitation.inputs_of(channels)
    p, v_kmh, n_runs, system = prepare(params, speed_kmh, cargo, sloshing_model, inputs)
    stable = dynamics.stable_runs(system)
    v = v_kmh * KMH
    disc = dynamics.discretise(system, trk.ds / v, hold)
    exc = excitation.build(felt, p, v, channels, inputs)
    if check_lead_in(lead_in) > 0:
        x0 = lead_in_state(
            system, disc, exc, np.zeros((system.n_runs, system.n_states)), lead_in, trk.ds
        )
    else:
        x0 = dynamics.equilibrium(system, exc.at(0))
    return Batch(trk, p, v_kmh, n_runs, system, stable, disc, exc, x0)
