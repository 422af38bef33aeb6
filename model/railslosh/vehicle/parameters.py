"""Vehicle parameters (the paper's Table 1; registry in :mod:`railslosh.quantities.inputs`),
their validation and broadcasting, and the derived quantities.

One name per quantity, used alike in Python, the CLI (``--set NAME=VALUE``),
the study configuration and the NetCDF attributes.  All values are SI.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from railslosh.constants import GRAVITY
from railslosh.errors import ParameterError
from railslosh.quantities.inputs import PARAMETERS, ParameterSpec, defaults
from railslosh.vehicle.sloshing import (  # noqa: F401
    centroid_distance,
    modal_pendulum,
    segment_half_angle,
    segment_polar_moment,
)

CARGOS = ("sloshing", "frozen", "damped")
SLOSHING_MODELS = ("paper", "modal")


#: run quantities of a study that have a flag of their own on the command line
RUN_FLAGS = {"speed_kmh": "--speed-kmh", "damage_exponent": "--damage-exponent"}


def parse_assignment(text: str) -> tuple[str, float]:
    """Parse ``NAME=VALUE`` from the CLI; raise ParameterError with the allowed names."""
    if "=" not in text:
        raise ParameterError(f"--set expects NAME=VALUE, got '{text}'")
    name, _, raw = text.partition("=")
    name = name.strip()
    if name in RUN_FLAGS:
        raise ParameterError(
            f"--set {name}: {name} is a run quantity, not a vehicle parameter; give it with "
            f"{RUN_FLAGS[name]} (railslosh simulate)"
        )
    _spec(name)
    try:
        value = float(raw)
    except ValueError:
        raise ParameterError(
            f"parameter '{name}' needs a number, got '{raw}' "
            f"(allowed: {PARAMETERS[name].allowed()})"
        ) from None
    return name, value


def _spec(name: str) -> ParameterSpec:
    try:
        return PARAMETERS[name]
    except KeyError:
        raise ParameterError(
            f"unknown parameter '{name}'; known parameters: {', '.join(PARAMETERS)}"
        ) from None


def resolve(params: Mapping[str, object] | None = None) -> tuple[dict[str, np.ndarray], int | None]:
    """Merge ``params`` over the defaults, validate, and broadcast to a ``run`` dimension.

    Returns ``(values, n_runs)``: every value is a float array of shape ``(n_runs,)``
    if any given value is a 1-D array, else a 0-d array and ``n_runs`` is None.
    """
    merged: dict[str, object] = defaults()
    for name, value in (params or {}).items():
        _spec(name)
        merged[name] = value
    arrays: dict[str, np.ndarray] = {}
    n_runs: int | None = None
    for name, value in merged.items():
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                f"parameter '{name}' needs a number or a 1-D array of numbers, got {value!r}"
            ) from None
        if arr.ndim > 1:
            raise ParameterError(
                f"parameter '{name}' must be a scalar or 1-D array, got shape {arr.shape}"
            )
        if arr.ndim == 1:
            if n_runs is not None and arr.shape[0] != n_runs:
                raise ParameterError(
                    f"parameter '{name}' has {arr.shape[0]} values "
                    f"but other parameters have {n_runs}"
                )
            n_runs = arr.shape[0]
        PARAMETERS[name].check(arr)
        arrays[name] = arr
    if n_runs is not None:
        arrays = {k: np.broadcast_to(v, (n_runs,)).astype(float) for k, v in arrays.items()}
    return arrays, n_runs


# --- tank geometry: segment_half_angle and centroid_distance live in railslosh.vehicle.sloshing ---


@dataclass(frozen=True)
class Derived:
    """Quantities derived from the parameters (arrays broadcast like the inputs)."""

    roll_stiffness: np.ndarray  # K_theta = 4 k_s (SW/2)^2, N m/rad
    roll_damping: np.ndarray  # C_theta = 4 c_s (SW/2)^2, N m s/rad
    liquid_mass: np.ndarray  # m = rho V f, kg
    centroid_distance: np.ndarray  # r_d, m
    pendulum_mass: np.ndarray  # sloshing mass m_p, kg
    pendulum_length: np.ndarray  # l, m (hinge at the tank axis)
    fixed_liquid_mass: np.ndarray  # m_0 = m - m_p, rigidly at the tank axis, kg
    tank_length: np.ndarray  # V / (pi r^2), m
    total_weight: np.ndarray  # (m_B + m) g, N
    liquid_axis_inertia: np.ndarray  # rho * tank_length * J: the rigid liquid about the tank axis


def derive(p: Mapping[str, np.ndarray], sloshing_model: str = "paper") -> Derived:
    if sloshing_model not in SLOSHING_MODELS:
        raise ParameterError(
            f"sloshing_model '{sloshing_model}' is not one of: {', '.join(SLOSHING_MODELS)}"
        )
    half = p["spring_track"] / 2.0
    tank_length = p["tank_capacity"] / (np.pi * p["tank_radius"] ** 2)
    k_theta = 4.0 * p["spring_stiffness"] * half**2
    c_theta = 4.0 * p["spring_damping"] * half**2
    m = p["liquid_density"] * p["tank_capacity"] * p["fill_level"]
    r_d = centroid_distance(p["fill_level"], p["tank_radius"])
    if sloshing_model == "paper":
        m_p, length = m, r_d
    else:
        mp = modal_pendulum(p["fill_level"])
        m_p = m * mp.mass_fraction
        length = p["tank_radius"] * mp.length_ratio
    return Derived(
        roll_stiffness=k_theta,
        roll_damping=c_theta,
        liquid_mass=m,
        centroid_distance=r_d,
        pendulum_mass=np.asarray(m_p, dtype=float),
        pendulum_length=np.asarray(length, dtype=float),
        fixed_liquid_mass=np.asarray(m - m_p, dtype=float),
        tank_length=tank_length,
        total_weight=(p["sprung_mass"] + m) * GRAVITY,
        liquid_axis_inertia=p["liquid_density"]
        * tank_length
        * segment_polar_moment(p["fill_level"], p["tank_radius"]),
    )
