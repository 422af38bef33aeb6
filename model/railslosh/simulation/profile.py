"""Runs at a variable speed profile: which rows of a batch vary, their time grids, excitation
and initial state, and running a batch whose rows are constant or varying (docs/model.md,
"Variable speed"; docs/engine.md).

A row of ``speed_profile`` whose values are all equal is the constant-speed run at
``speed_kmh = 3.6 v`` (the same computation, bit for bit); the others are solved on their
own uniform time grids (:mod:`railslosh.engine.profile`).  A batch may mix both: its
constant rows go to the constant-speed engine, its varying rows to the profile engine, and
the results are put back in the runs' order.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, is_dataclass, replace

import numpy as np

from railslosh import dynamics, excitation
from railslosh.engine import profile as eprof
from railslosh.simulation.lead_in import lead_in_state


@dataclass(frozen=True)
class ProfileRuns:
    """The speed profiles of a batch: ``speed`` (N, K) m/s for every run (a constant row
    repeats its speed), ``varies`` (N,) bool, and for the varying rows ``idx`` their time
    grids ``grid`` and ``excitation`` (a :class:`railslosh.excitation.ProfileExcitation`)."""

    speed: np.ndarray  # (N, K) m/s
    varies: np.ndarray  # (N,) bool
    idx: np.ndarray  # (n_varying,) int: the varying rows
    grid: eprof.ProfileGrid  # of the varying rows
    excitation: object  # ProfileExcitation of the varying rows
    running_time: np.ndarray  # (N,) s, every run

    @property
    def constant_idx(self) -> np.ndarray:
        return np.flatnonzero(~self.varies)


def constant_rows(speed: np.ndarray) -> np.ndarray:
    """(N,) bool: rows whose speeds are all equal."""
    return np.all(speed == speed[:, :1], axis=1)


def take(obj, idx, n: int):
    """A dataclass (System, Discrete, Excitation, ...) with its per-run arrays (leading
    dimension n, or last for the profile excitation's terms) taken at ``idx``."""
    kw = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == n and f.name != "signals":
            kw[f.name] = v[idx]
        elif is_dataclass(v) and not isinstance(v, type):
            kw[f.name] = take(v, idx, n)
    return replace(obj, **kw)


def take_profile_excitation(pexc, idx):
    return replace(pexc, terms=np.ascontiguousarray(pexc.terms[..., idx]))


def initial_state(system, hold, felt, p, v0, pexc, g, channels, inputs, lead_in, ds):
    """The state (n, ns) at t = 0 of the varying rows: a run that starts from rest (v0 = 0)
    stands in its static equilibrium; a run that starts moving arrives as a constant-speed
    run at v0 would (the lead-in at v0, :mod:`railslosh.simulation.lead_in`)."""
    u0 = pexc.at(*eprof.Kinematics(g).at(0))
    x = dynamics.equilibrium(system, u0)
    moving = np.flatnonzero(v0 > 0)
    if moving.size:
        n = system.n_runs
        sys_m = take(system, moving, n)
        p_m = {k: np.asarray(a)[moving] for k, a in p.items()}
        disc0 = dynamics.discretise(sys_m, ds / v0[moving], hold)
        exc0 = excitation.build(felt, p_m, v0[moving], channels, inputs)
        if lead_in > 0:
            xm = lead_in_state(
                sys_m, disc0, exc0, np.zeros((moving.size, sys_m.n_states)), lead_in, ds
            )
        else:
            xm = dynamics.equilibrium(sys_m, exc0.at(0))
        if sys_m.state_shift is not None:  # the same physical state, shifted by the t = 0 input
            xm = xm + np.einsum("nim,nm->ni", sys_m.state_shift, exc0.at(0) - u0[moving])
        x[moving] = xm
    return x


def stream_batch(bt, exponent, scale, bin_of_step, n_bins, *, backend, targets, n_out):
    """:func:`railslosh.engine.stream.stream` over a batch with or without profiles."""
    from railslosh.engine.stream import stream

    pr = bt.profile
    args = (bin_of_step, n_bins)
    kw = dict(backend=backend, targets=targets, n_out=n_out)
    e = np.broadcast_to(np.asarray(exponent, dtype=float), (bt.system.n_runs,))
    sc = np.broadcast_to(np.asarray(scale, dtype=float), (bt.system.n_runs,))
    if pr is None or pr.idx.size == 0:
        return stream(bt.system, bt.disc, bt.x0, bt.excitation, e, sc, *args, **kw)
    n = bt.system.n_runs
    n_cols = n_bins if targets is None else int(n_out)
    bins = np.empty((n, 2, n_cols))
    fmax = np.empty((n, 2))
    fmin = np.empty((n, 2))
    ci = pr.constant_idx
    if ci.size:
        parts = [take(o, ci, n) for o in (bt.system, bt.disc, bt.excitation)]
        r = stream(parts[0], parts[1], bt.x0[ci], parts[2], e[ci], sc[ci], *args, **kw)
        bins[ci], fmax[ci], fmin[ci] = r
    vi = pr.idx
    r = eprof.stream_profile(
        take(bt.system, vi, n),
        take(bt.disc, vi, n),
        bt.x0[vi],
        pr.excitation,
        pr.grid,
        e[vi],
        sc[vi],
        *args,
        **kw,
    )
    bins[vi], fmax[vi], fmin[vi] = r
    return bins, fmax, fmin


def history_batch(bt) -> tuple[np.ndarray, np.ndarray]:
    """(z (N, 3, K), lateral acceleration (N, K)) on the station grid for a batch with or
    without profiles.  A varying row is solved on its time grid and its outputs are
    interpolated linearly in s back to the stations (docs/engine.md)."""
    from railslosh.engine.history import history

    pr = bt.profile
    K = bt.excitation.n_stations
    if pr is None or pr.idx.size == 0:
        return history(bt.system, bt.disc, bt.x0, bt.excitation), bt.excitation.series()[:, 0]
    n = bt.system.n_runs
    z = np.empty((n, 3, K))
    a = np.empty((n, K))
    ci = pr.constant_idx
    if ci.size:
        parts = [take(o, ci, n) for o in (bt.system, bt.disc, bt.excitation)]
        z[ci] = history(parts[0], parts[1], bt.x0[ci], parts[2])
        a[ci] = parts[2].series()[:, 0]
    h = time_history(bt)
    station = np.arange(K) * bt.track.ds
    for i, r in enumerate(pr.idx):
        live = np.isfinite(h["time"][i])
        s = h["station"][i, live]
        for q, name in enumerate(("force_right", "roll", "slosh")):
            z[r, q] = np.interp(station, s, h[name][i, live])
        a[r] = np.interp(station, s, h["lateral_acceleration"][i, live])
    return z, a


def time_history(bt) -> dict:
    """The outputs of the varying rows on their time grids
    (:func:`railslosh.engine.profile.history_profile`), rows in the order of ``profile.idx``."""
    pr = bt.profile
    n = bt.system.n_runs
    vi = pr.idx
    return eprof.history_profile(
        take(bt.system, vi, n), take(bt.disc, vi, n), bt.x0[vi], pr.excitation, pr.grid
    )
