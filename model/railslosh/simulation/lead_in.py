"""The lead-in: how a car comes to be running on a track that starts inside a curve.

A car already running in a curve would, if it had run there for ever, sit in the curve's
quasi-static equilibrium.  For the reference cargoes that is wrong: a heavily damped liquid
(the ``damped`` cargo) needs minutes to shift, so started in its curve equilibrium its
liquid stays shifted for the whole run, while a frozen one never shifts -- the damped ->
frozen limit fails (5.8 % of the force range on St. Gallen-Wil).  The lead-in makes every
cargo arrive the same way: the car starts at rest on a straight and runs through a virtual
transition of ``length`` metres over which every track signal (curvature, cant, ...) ramps
linearly from zero to its value at the first station -- a clothoid into the first curve, as
a real line would have.  The lead-in is simulated exactly (the same transition matrices,
first-order hold) but not recorded: the track's first station starts from its end state.
A track that starts straight and level has no lead-in (its first state is rest).
See docs/model.md, "Initial state".
"""

from __future__ import annotations

import numpy as np

DEFAULT_LEAD_IN = 100.0  # m, a typical transition length
#: longest lead-in (m; the schema's model.lead_in maximum): a transition of real lines is
#: at most a few hundred metres, and each lead-in station costs a step of every run
MAX_LEAD_IN = 10_000.0


def check_lead_in(length: float) -> float:
    """``length`` (m) if it is a finite lead-in of 0 .. MAX_LEAD_IN m, else ParameterError."""
    from railslosh.errors import ParameterError

    value = float(length)
    if not 0 <= value <= MAX_LEAD_IN:  # also NaN
        raise ParameterError(
            f"lead_in = {value:g} m: must be a finite length in [0, {MAX_LEAD_IN:g}] m (a "
            "transition into the first curve; docs/model.md, 'Initial state')"
        )
    return value


def needs_lead_in(signals: np.ndarray) -> bool:
    """True if any track signal is non-zero at the first station."""
    return bool(np.any(signals[:, 0] != 0.0))


def lead_in_state(
    system, disc, excitation, x_rest: np.ndarray, length: float, ds: float
) -> np.ndarray:
    """State (N, n) at the first station after the lead-in from rest state ``x_rest``."""
    n_steps = int(round(check_lead_in(length) / ds))
    if n_steps < 1 or not needs_lead_in(excitation.signals):
        return x_rest
    ramp = np.arange(n_steps + 1) / n_steps  # 0 .. 1 on the lead-in stations
    s0 = excitation.signals[:, 0]
    g = excitation.gains  # (N, m, n_signals)
    x = np.asarray(x_rest, dtype=float).copy()
    Phi, G0, G1 = disc.Phi, disc.G0, disc.G1
    u_next = np.einsum("nmc,c->nm", g, s0 * ramp[0])
    for k in range(n_steps):
        u = u_next
        u_next = np.einsum("nmc,c->nm", g, s0 * ramp[k + 1])
        x = (
            np.einsum("nij,nj->ni", Phi, x)
            + np.einsum("nim,nm->ni", G0, u)
            + np.einsum("nim,nm->ni", G1, u_next)
        )
    return x
