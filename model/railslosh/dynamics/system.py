"""Equations of motion and state space of the tank car, with m input channels.

Generalised coordinates q = [phi, theta] (slosh angle of the pendulum about the
tank axis from the downward vertical, roll of the sprung body about the roll
centre), both positive toward +y (the right rail).  The state is interleaved as
in the paper's eq. (6): y = [phi, phi', theta, theta'].  For the ``frozen``
reference cargo the liquid is locked to the tank (phi = -theta) and the state is
y = [theta, theta'].

The inputs the model knows are :data:`INPUTS`:

* ``lateral_acceleration`` a (m/s^2, + toward the right rail), the in-plane lateral
  acceleration that drives the body and the liquid through their inertia (curvature, cant,
  alignment, the in-plane gravity of the cross-level);
* ``track_roll_acceleration`` psi'' (rad/s^2), the angular acceleration of the track plane
  (psi = cross-level / contact arm, + raising the right rail) about the track centre line
  at rail level; the coordinates are relative to that plane (docs/model.md, "Track
  irregularities");
* ``track_roll`` psi (rad) and ``track_roll_rate`` psi' (rad/s), the same roll of the track
  plane given by its angle and rate instead of its acceleration ("the cant rolls the car",
  docs/model.md): a piecewise-linear psi (a linear cant ramp) has Dirac impulses in psi'',
  which no sampled input represents, but psi itself is piecewise linear, which the
  first-order hold integrates exactly.  With these inputs the state is shifted,
  x = y - (A B_psi) psi - B_psi psi' (B_psi the column of psi''), so that
  x' = A x + B_a a + (A^2 B_psi) psi: no psi'' anywhere, and psi' only in the outputs
  (:attr:`System.state_shift`).

A system is built for the inputs a batch needs (``inputs``, default the lateral
acceleration alone), so a curvature-only batch stays a one-input system.  What makes up
each input is the business of :mod:`railslosh.excitation`.  A new input of the equations is
one more column of E (the forcing of M q'' + C q' + K q) and of Ga (its direct moment in the
force output), added in :func:`second_order`.

All functions are batched over a leading ``run`` axis of length N.  See
docs/model.md for the derivation and the mapping to the paper's equations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railslosh.constants import GRAVITY
from railslosh.errors import ParameterError
from railslosh.vehicle.parameters import CARGOS, Derived, derive

# output rows of the state-space output equation
OUTPUTS = ("force_right", "roll", "slosh")
# input channels of the equations of motion (the possible columns of B, Dz, E), in order
INPUTS = ("lateral_acceleration", "track_roll_acceleration", "track_roll", "track_roll_rate")
#: the inputs that give the plane's roll by angle and rate (a shifted state, see above)
PLANE_INPUTS = ("track_roll", "track_roll_rate")
# the inputs of a system built without naming them (curvature and cant only)
DEFAULT_INPUTS = ("lateral_acceleration",)


@dataclass(frozen=True)
class System:
    """Continuous-time linear system x' = A x + B u, z = Cz x + Dz u + z0 (batched over runs)
    with the m inputs u of :data:`INPUTS`.

    ``z`` rows are :data:`OUTPUTS`; force_left = total_weight - force_right.
    """

    cargo: str
    A: np.ndarray  # (N, n, n)
    B: np.ndarray  # (N, n, m)
    Cz: np.ndarray  # (N, 3, n)
    Dz: np.ndarray  # (N, 3, m)
    z0: np.ndarray  # (N, 3)   static offsets (force_right at rest = W/2)
    M: np.ndarray  # (N, d, d) mass matrix of the coordinates used (d = 2 or 1)
    C: np.ndarray  # (N, d, d)
    K: np.ndarray  # (N, d, d)
    E: np.ndarray  # (N, d, m) forcing of each input
    total_weight: np.ndarray  # (N,)
    derived: Derived
    inputs: tuple[str, ...] = DEFAULT_INPUTS  # names of the m input columns
    #: (N, n, m) or None: the physical state is y = x + state_shift u (non-zero only for
    #: the columns of :data:`PLANE_INPUTS`); None: x is the physical state
    state_shift: np.ndarray | None = None

    @property
    def n_states(self) -> int:
        return self.A.shape[-1]

    @property
    def n_runs(self) -> int:
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.B.shape[-1]


def _b(x, n):
    return np.broadcast_to(np.asarray(x, dtype=float), (n,))


def check_inputs(inputs) -> tuple[str, ...]:
    """The input names as a tuple, each one of :data:`INPUTS`, no repeats."""
    names = tuple(inputs)
    for name in names:
        if name not in INPUTS:
            raise ParameterError(f"system input '{name}' is not one of: {', '.join(INPUTS)}")
    if not names or len(set(names)) != len(names):
        raise ParameterError(f"system inputs {names} must be a non-empty list without repeats")
    return names


def second_order(
    p: dict[str, np.ndarray], cargo: str, sloshing_model: str = "paper", inputs=DEFAULT_INPUTS
):
    """Mass, damping, stiffness and forcing of M q'' + C q' + K q = E u, and the
    force-output coefficients, for N runs and the m ``inputs`` u (names of :data:`INPUTS`).

    Returns ``(M, C, K, E, Gq, Ga, Gacc, derived)`` with E (N, d, m), Ga (N, m) and the
    right-side wheel force F_R = W/2 + (Gq . q + Ga . u + Gacc . q'') / b.
    """
    if cargo not in CARGOS:
        raise ParameterError(f"cargo '{cargo}' is not one of: {', '.join(CARGOS)}")
    inputs = check_inputs(inputs)
    if any(u in PLANE_INPUTS for u in inputs):
        raise ParameterError(
            f"second_order: {', '.join(PLANE_INPUTS)} are not forcings of M q'' + C q' + K q "
            "(build_system shifts the state for them)"
        )
    n = max(np.size(v) for v in p.values())
    d = derive(p, sloshing_model)
    mB, rc, Ip = _b(p["sprung_mass"], n), _b(p["roll_arm"], n), _b(p["roll_inertia"], n)
    L, c = _b(p["tank_centre_height"], n), _b(p["roll_centre_height"], n)
    m, mp, m0, ell = (
        _b(x, n) for x in (d.liquid_mass, d.pendulum_mass, d.fixed_liquid_mass, d.pendulum_length)
    )
    k_th, c_th = _b(d.roll_stiffness, n), _b(d.roll_damping, n)
    c_liq = _b(p["damped_liquid_damping"] if cargo == "damped" else p["liquid_damping"], n)
    g = GRAVITY
    hc = c + rc  # height of the sprung body's centre of gravity over the rails
    H = c + L - ell  # height of the pendulum mass over the rails
    ha = c + L  # height of the tank axis (fixed liquid mass) over the rails

    M = np.empty((n, 2, 2))
    M[:, 0, 0] = mp * ell**2
    M[:, 0, 1] = M[:, 1, 0] = mp * L * ell
    M[:, 1, 1] = Ip + m * L**2
    C = np.empty((n, 2, 2))
    C[:, 0, 0] = C[:, 0, 1] = C[:, 1, 0] = c_liq
    C[:, 1, 1] = c_th + c_liq
    K = np.zeros((n, 2, 2))
    K[:, 0, 0] = mp * g * ell
    K[:, 1, 1] = k_th - mB * g * rc - m * g * L
    # moments about the left contact point (docs/model.md, eq. F_R)
    Gq = np.stack([g * mp * ell, g * (mB * rc + m * L)], axis=-1)
    Gacc = np.stack([-mp * H * ell, -(Ip + mB * rc * c) - m0 * ha * L - mp * H * L], axis=-1)
    columns = {
        # lateral acceleration: the d'Alembert forces of body and liquid
        "lateral_acceleration": lambda: (
            np.stack([mp * ell, mB * rc + m * L], axis=-1),
            mB * hc + m0 * ha + mp * H,
        ),
        # roll acceleration psi'' of the track plane about the rail-level centre line, in
        # coordinates relative to the plane: each mass at height z is accelerated by z psi''
        # toward -y, so the forcing is -Gacc psi'' and the force output gains J0 psi'', J0
        # the inertia of the car about the rail-level centre line (docs/model.md)
        "track_roll_acceleration": lambda: (
            -Gacc,
            (Ip - mB * rc**2) + mB * hc**2 + m0 * ha**2 + mp * H**2,
        ),
    }
    cols = [columns[name]() for name in inputs]
    E = np.stack([e for e, _ in cols], axis=-1)  # (n, 2, m)
    Ga = np.stack([ga for _, ga in cols], axis=-1)  # (n, m)

    if cargo == "frozen":
        # liquid locked to the tank wall: phi = -theta, q = T theta with T = [-1, 1].  A rigid
        # liquid also turns about its own centroid: its inertia about the tank axis is
        # rho L J (J the segment's polar moment), of which the locked pendulum carries only
        # m_p l^2; the rest is added to the roll inertia and to the inertial couple of the
        # force output (docs/model.md, "The frozen reference"), and it turns with the track
        # plane too (the roll-acceleration column)
        dI = _b(d.liquid_axis_inertia, n) - mp * ell**2
        T = np.array([-1.0, 1.0])
        M = (np.einsum("i,nij,j->n", T, M, T) + dI)[:, None, None]
        C = c_th[:, None, None].copy()  # T^T C T: the liquid damping acts on phi + theta = 0
        K = np.einsum("i,nij,j->n", T, K, T)[:, None, None]
        E = np.einsum("ndm,d->nm", E, T)[:, None, :]
        Gq = (Gq @ T)[:, None]
        Gacc = (Gacc @ T - dI)[:, None]
        if "track_roll_acceleration" in inputs:
            j = inputs.index("track_roll_acceleration")
            E[:, 0, j] += dI
            Ga[:, j] += dI
    return M, C, K, E, Gq, Ga, Gacc, d


def build_system(
    p: dict[str, np.ndarray],
    cargo: str = "sloshing",
    sloshing_model: str = "paper",
    inputs=DEFAULT_INPUTS,
) -> System:
    """State-space form (the paper's eqs. (5)-(7)) with the force output (eq. (4)), for the
    m ``inputs`` (names of :data:`INPUTS`, in the order of the columns of B and Dz).

    With ``track_roll`` and/or ``track_roll_rate`` among the inputs the state is the shifted
    x = y - S u (S = :attr:`System.state_shift`: A B_psi for psi, B_psi for psi', B_psi the
    column of psi''); the other columns are those of the system without them, bit for bit."""
    inputs = check_inputs(inputs)
    if not any(u in PLANE_INPUTS for u in inputs):
        return _state_space(p, cargo, sloshing_model, inputs)
    base = tuple(u for u in inputs if u not in PLANE_INPUTS)
    aux = base + (() if "track_roll_acceleration" in base else ("track_roll_acceleration",))
    s = _state_space(p, cargo, sloshing_model, aux)
    n, ns = s.A.shape[:2]
    Bp = s.B[:, :, aux.index("track_roll_acceleration")]  # (N, n): the column of psi''
    ABp = np.einsum("nij,nj->ni", s.A, Bp)
    B = np.zeros((n, ns, len(inputs)))
    Dz = np.zeros((n, 3, len(inputs)))
    E = np.zeros((n, s.E.shape[1], len(inputs)))
    S = np.zeros((n, ns, len(inputs)))
    for j, name in enumerate(inputs):
        if name == "track_roll":  # x' gets A^2 B_psi psi, y = x + A B_psi psi (+ B_psi psi')
            B[:, :, j] = np.einsum("nij,nj->ni", s.A, ABp)
            Dz[:, :, j] = np.einsum("noj,nj->no", s.Cz, ABp)
            S[:, :, j] = ABp
        elif name == "track_roll_rate":  # outputs only (a step at a kink of the ramp)
            Dz[:, :, j] = np.einsum("noj,nj->no", s.Cz, Bp)
            S[:, :, j] = Bp
        else:
            i = aux.index(name)
            B[:, :, j], Dz[:, :, j], E[:, :, j] = s.B[:, :, i], s.Dz[:, :, i], s.E[:, :, i]
    return System(
        cargo, s.A, B, s.Cz, Dz, s.z0, s.M, s.C, s.K, E, s.total_weight, s.derived, inputs, S
    )


def _state_space(p, cargo, sloshing_model, inputs) -> System:
    M, C, K, E, Gq, Ga, Gacc, d = second_order(p, cargo, sloshing_model, inputs)
    n, dof, n_in = E.shape
    Minv = np.linalg.inv(M)
    MK = Minv @ K
    MC = Minv @ C
    ns = 2 * dof
    A = np.zeros((n, ns, ns))
    B = np.zeros((n, ns, n_in))
    for i in range(dof):
        A[:, 2 * i, 2 * i + 1] = 1.0
        for j in range(dof):
            A[:, 2 * i + 1, 2 * j] = -MK[:, i, j]
            A[:, 2 * i + 1, 2 * j + 1] = -MC[:, i, j]
    for u in range(n_in):  # one input column at a time (the same operations for every m)
        B[:, 1::2, u] = np.einsum("nij,nj->ni", Minv, E[:, :, u])
    b = np.broadcast_to(np.asarray(p["contact_arm"], dtype=float), (n,))
    W = np.broadcast_to(d.total_weight, (n,)).astype(float)
    # F_R = W/2 + (Gq q + Ga u + Gacc q'')/b with q'' = rows 2i+1 of (A y + B u)
    acc_rows = A[:, 1::2, :]  # (n, dof, ns)
    Cf = np.zeros((n, ns))
    Cf[:, 0::2] += Gq
    Cf += np.einsum("ni,nij->nj", Gacc, acc_rows)
    Cf /= b[:, None]
    Cz = np.zeros((n, 3, ns))
    Dz = np.zeros((n, 3, n_in))
    z0 = np.zeros((n, 3))
    Cz[:, 0, :] = Cf
    for u in range(n_in):
        Dz[:, 0, u] = (Ga[:, u] + np.einsum("ni,ni->n", Gacc, B[:, 1::2, u])) / b
    z0[:, 0] = W / 2.0
    if cargo == "frozen":
        Cz[:, 1, 0] = 1.0
        Cz[:, 2, 0] = -1.0
    else:
        Cz[:, 1, 2] = 1.0
        Cz[:, 2, 0] = 1.0
    return System(cargo, A, B, Cz, Dz, z0, M, C, K, E, W, d, inputs)


def equilibrium(system: System, u0) -> np.ndarray:
    """Static equilibrium state (N, n) under constant inputs u0 (N, m); a scalar or (N,) u0
    is the first input (the lateral acceleration) with the others zero."""
    u0 = np.asarray(u0, dtype=float)
    if u0.ndim < 2:
        first = np.broadcast_to(u0, (system.n_runs,))[:, None]
        u0 = np.concatenate([first, np.zeros((system.n_runs, system.n_inputs - 1))], axis=1)
    rhs = system.E[:, :, 0] * u0[:, 0, None]
    for u in range(1, system.n_inputs):
        rhs = rhs + system.E[:, :, u] * u0[:, u, None]
    q = np.linalg.solve(system.K, rhs[..., None])[..., 0]
    x = np.zeros((system.n_runs, system.n_states))
    x[:, 0::2] = q
    if system.state_shift is not None:  # the shifted state x = y - S u of the plane's roll
        x = x - np.einsum("nim,nm->ni", system.state_shift, u0)
    return x


def static_gain(system: System) -> np.ndarray:
    """Quasi-static right-side force per unit lateral acceleration (N per m/s^2), (N,): the
    force output in the equilibrium under a = 1 m/s^2, less the static W/2."""
    j = system.inputs.index("lateral_acceleration")
    if j == 0:
        x = equilibrium(system, 1.0)
    else:
        u0 = np.zeros((system.n_runs, system.n_inputs))
        u0[:, j] = 1.0
        x = equilibrium(system, u0)
    return (system.Cz[:, 0] * x).sum(axis=-1) + system.Dz[:, 0, j]
