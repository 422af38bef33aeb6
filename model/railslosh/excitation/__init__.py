"""What drives the car: excitation channels, each one module and one registry entry.

A channel module has ``NAME``, ``INPUTS`` (the system inputs of
:data:`railslosh.dynamics.INPUTS` it drives), ``SIGNALS`` (the track signals it reads),
``signals(track) -> {signal: (K,)}`` and ``gains(p, v) -> {(input, signal): (N,)}``.

The inputs of run i at station k are then  u_ijk = sum_c gains[i, j, c] * signals[c, k]:
per-run gains times track signals that all runs share, so memory stays
O(runs x inputs x signals + signals x stations) and the engine forms the inputs on the fly.
The sum runs left to right over the signals in registry order (the engine's kernels do the
same, so the streaming and reference paths agree bit for bit).

Adding a channel: write ``excitation/<name>.py`` with the four members above and list it
in :data:`CHANNELS`; a new system input also needs its column in
:func:`railslosh.dynamics.system.second_order`.

Channels: ``lateral`` (curvature and the cant's in-plane gravity, :mod:`.lateral`),
``cant_roll`` (the roll of the track plane by the design cant, :mod:`.cant_roll`) and
``irregularity`` (cross-level and alignment attached to the track, :mod:`.irregular`), or
``irregularity_roll`` (the same, its cross-level rolling the plane like the cant,
:mod:`.irregular_roll`).  :func:`default_channels` picks them for a track: the cant and the
cross-level roll the car (``cant_roll=True``, the default) or they do not (the paper's
assumption for the design cant).  A batch's system has exactly the
inputs its channels drive (:func:`inputs_of`, in the order of
:data:`railslosh.dynamics.INPUTS`): curvature and cant alone give the one-input system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railslosh.dynamics.system import INPUTS
from railslosh.errors import ParameterError
from railslosh.excitation import cant_roll as cant_roll_channel
from railslosh.excitation import irregular, irregular_roll, lateral

CHANNELS = {
    lateral.NAME: lateral,
    cant_roll_channel.NAME: cant_roll_channel,
    irregular.NAME: irregular,
    irregular_roll.NAME: irregular_roll,
}
DEFAULT_CHANNELS = (lateral.NAME,)


def _channel(name):
    if name not in CHANNELS:
        raise ParameterError(f"excitation '{name}' is not one of: {', '.join(CHANNELS)}")
    return CHANNELS[name]


def default_channels(track, cant_roll: bool = True, irregularity: bool = False) -> tuple:
    """The channels of a track: ``lateral``; with ``cant_roll`` also ``cant_roll`` where the
    track has cant and ``irregularity_roll`` for an attached irregularity, without it the
    paper's formulation (the design cant's roll left out, the cross-level by psi'':
    ``irregularity``).  A track without cant keeps the one-input system."""
    out = [lateral.NAME]
    if cant_roll and np.any(np.asarray(track.cant) != 0.0):
        out.append(cant_roll_channel.NAME)
    if irregularity:
        out.append(irregular_roll.NAME if cant_roll else irregular.NAME)
    return tuple(out)


def inputs_of(channels) -> tuple[str, ...]:
    """The system inputs that ``channels`` drive, in the order of :data:`INPUTS`."""
    driven = {inp for name in channels for inp in _channel(name).INPUTS}
    return tuple(inp for inp in INPUTS if inp in driven)


@dataclass(frozen=True)
class Excitation:
    """Track signals (n_signals, K) shared by all runs and per-run gains (N, m, n_signals)."""

    inputs: tuple[str, ...]
    signal_names: tuple[str, ...]
    signals: np.ndarray  # (n_signals, K)
    gains: np.ndarray  # (N, m, n_signals)

    @property
    def n_stations(self) -> int:
        return self.signals.shape[1]

    def at(self, k: int) -> np.ndarray:
        """Inputs (N, m) at station k."""
        s = self.signals[:, k]
        u = self.gains[:, :, 0] * s[0]
        for c in range(1, s.shape[0]):
            u = u + self.gains[:, :, c] * s[c]
        return u

    def series(self) -> np.ndarray:
        """Inputs (N, m, K) at every station (allocates N x m x K: single scenarios only)."""
        g, s = self.gains, self.signals
        u = g[:, :, 0, None] * s[0][None, None, :]
        for c in range(1, s.shape[0]):
            u = u + g[:, :, c, None] * s[c][None, None, :]
        return u


def build(
    track, p: dict[str, np.ndarray], v: np.ndarray, channels=DEFAULT_CHANNELS, inputs=None
) -> Excitation:
    """The excitation of N runs (parameters ``p``, speeds ``v`` in m/s) on ``track`` for the
    system ``inputs`` (default: those the channels drive, :func:`inputs_of`)."""
    inputs = inputs_of(channels) if inputs is None else tuple(inputs)
    sig: dict[str, np.ndarray] = {}
    gain: dict[tuple[str, str], np.ndarray] = {}
    for name in channels:
        ch = _channel(name)
        for inp in ch.INPUTS:
            if inp not in inputs:
                raise ParameterError(f"excitation '{name}' drives '{inp}', which the model lacks")
        sig.update(ch.signals(track))
        for key, g in ch.gains(p, v).items():
            gain[key] = gain[key] + g if key in gain else g
    names = tuple(sig)
    n = np.size(v)
    G = np.zeros((n, len(inputs), len(names)))
    for (inp, s), g in gain.items():
        G[:, inputs.index(inp), names.index(s)] = g
    S = np.ascontiguousarray(np.stack([sig[s] for s in names]), dtype=float)
    return Excitation(tuple(inputs), names, S, G)


#: how a signal is read between stations at variable speed: linear interpolation, or the
#: value of the interval (the slope of a piecewise-linear signal)
SIGNAL_MODES = ("linear", "interval")
#: the speed terms of a gain at variable speed: c0 + c1 v + c2 v^2 + c3 v'
SPEED_TERMS = ("1", "v", "v^2", "v'")


@dataclass(frozen=True)
class ProfileExcitation:
    """The excitation at variable speed (docs/model.md, "Variable speed"): the inputs of run
    i at time t are u_ij(t) = sum_c (sum_p terms[p, j, c, i] w_p(t)) signal_c(s_i(t)), with
    w = (1, v, v^2, v') of the run's speed profile and the signals read at the car's station
    s_i(t): linearly interpolated (``mode`` 0) or the value of the interval (``mode`` 1)."""

    inputs: tuple[str, ...]
    signal_names: tuple[str, ...]
    signals: np.ndarray  # (n_signals, K)
    mode: np.ndarray  # (n_signals,) int64: 0 linear, 1 interval
    terms: np.ndarray  # (4, m, n_signals, N)
    #: the regular part of psi'' = v' (u + c)' / e where the plane's roll enters by angle and
    #: rate (its force feedthrough, output only): speed terms (4, n_signals, N), or None
    feed_terms: np.ndarray | None = None
    #: its force per rad/s^2 (N,), set by the set-up from the system (Dz of psi'')
    feed_gain: np.ndarray | None = None
    #: the signals sample smooth functions (the track's curvature was estimated from plan-view
    #: points, ``Track.estimated``): the engine corrects only their genuine kinks
    #: (:func:`railslosh.engine.profile.kinked_stations`)
    smooth: bool = False

    def entries(self):
        """The non-zero speed terms (the same for every run): (input, signal, term) indices
        (nnz,) each and their values (nnz, N), in (input, signal, term) order."""
        nz = np.argwhere(np.any(self.terms != 0.0, axis=-1))  # (nnz, 3): term, input, signal
        order = np.lexsort((nz[:, 0], nz[:, 2], nz[:, 1]))
        p, q, c = nz[order].T
        vals = np.ascontiguousarray(self.terms[p, q, c])
        as_i = [np.ascontiguousarray(a, dtype=np.int64) for a in (q, c, p)]
        return (*as_i, vals)

    def at(self, sigma: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        """Inputs (N, m) at fractional stations ``sigma`` (N,) with speeds ``v`` and
        accelerations ``vdot`` (N,): the operations of the compiled kernel, in its order
        (the non-zero terms only, :meth:`entries`)."""
        K = self.signals.shape[1]
        j = np.minimum(np.floor(sigma).astype(np.int64), K - 2)
        w = sigma - j
        lo = self.signals[:, j]  # (nsig, N)
        hi = self.signals[:, j + 1]
        val = np.where(self.mode[:, None] == 0, lo + w * (hi - lo), lo)
        weights = (np.ones_like(v), v, v * v, vdot)
        u = np.zeros((self.terms.shape[1], np.size(v)))
        for q, c, p, tv in zip(*self.entries(), strict=True):
            u[q] = (tv * weights[p]) * val[c] + u[q]
        return u.T


#: the key of a channel's speed terms for the regular part of psi'' (output only, see
#: :class:`ProfileExcitation`)
FEEDTHROUGH = "track_roll_acceleration_feedthrough"


def build_profile(track, p: dict[str, np.ndarray], channels=DEFAULT_CHANNELS, inputs=None):
    """The :class:`ProfileExcitation` of N runs on ``track`` (each channel's
    ``profile_signals`` and ``speed_terms``); a channel without them cannot run at variable
    speed (ParameterError)."""
    inputs = inputs_of(channels) if inputs is None else tuple(inputs)
    sig: dict[str, tuple] = {}
    terms: dict[tuple[str, str], list] = {}
    n = int(np.size(p["contact_arm"]))
    for name in channels:
        ch = _channel(name)
        if not (hasattr(ch, "profile_signals") and hasattr(ch, "speed_terms")):
            raise ParameterError(
                f"excitation '{name}' has no speed terms (profile_signals, speed_terms): it "
                "cannot run at a variable speed profile; give speed_kmh"
            )
        for inp in ch.INPUTS:
            if inp not in inputs:
                raise ParameterError(f"excitation '{name}' drives '{inp}', which the model lacks")
        sig.update(ch.profile_signals(track))  # (the same name: the same signal)
        for key, cs in ch.speed_terms(p).items():
            cs = [np.broadcast_to(np.asarray(c, dtype=float), (n,)) for c in cs]
            if key in terms:
                cs = [a + b for a, b in zip(terms[key], cs, strict=True)]
            terms[key] = cs
    names = tuple(sig)
    T = np.zeros((4, len(inputs), len(names), n))
    F = np.zeros((4, len(names), n))
    feed = False
    for (inp, s), cs in terms.items():
        for q in range(4):
            if inp == FEEDTHROUGH:
                F[q, names.index(s)] = cs[q]
                feed = True
            else:
                T[q, inputs.index(inp), names.index(s)] = cs[q]
    S = np.ascontiguousarray(np.stack([sig[s][0] for s in names]), dtype=float)
    mode = np.array([SIGNAL_MODES.index(sig[s][1]) for s in names], dtype=np.int64)
    feed_terms = F if feed else None
    return ProfileExcitation(tuple(inputs), names, S, mode, T, feed_terms, smooth=track.estimated)
