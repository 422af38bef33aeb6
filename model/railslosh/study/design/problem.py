"""The SALib problem of a study: sampled parameters, their distributions and supports,
checked against the registry of :mod:`railslosh.quantities.inputs`."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from railslosh.errors import StudyError, UserError
from railslosh.quantities.inputs import INPUTS

DISTRIBUTIONS = {
    "uniform": ("unif", ("low", "high")),
    "loguniform": ("logunif", ("low", "high")),
    "normal": ("norm", ("mean", "sd")),
    "truncnormal": ("truncnorm", ("low", "high", "mean", "sd")),
    "triangular": ("triang", ("low", "high", "peak")),
}


def unit_of(name: str) -> str:
    return INPUTS[name].unit


def long_name_of(name: str) -> str:
    return INPUTS[name].long_name


def problem(parameters: Mapping[str, Mapping], *, check_names: bool = True) -> dict:
    """SALib problem from the config's ``parameters`` mapping (validated).

    ``check_names=False`` admits any names (for analytic test functions)."""
    names, bounds, dists = [], [], []
    for name, spec in parameters.items():
        where = f"parameters.{name}"
        if check_names and name not in INPUTS:
            raise StudyError(f"{where}: unknown parameter; allowed: {', '.join(INPUTS)}")
        dist = spec.get("distribution", "uniform")
        if dist not in DISTRIBUTIONS:
            raise StudyError(
                f"{where}.distribution: '{dist}' is not one of {', '.join(DISTRIBUTIONS)}"
            )
        salib_name, keys = DISTRIBUTIONS[dist]
        try:
            b = [float(spec[k]) for k in keys]
        except KeyError as exc:
            raise StudyError(
                f"{where}: distribution '{dist}' needs keys {', '.join(keys)} (missing {exc})"
            ) from None
        if dist in ("uniform", "loguniform", "truncnormal", "triangular") and not b[0] < b[1]:
            raise StudyError(f"{where}: needs low < high, got {b[0]:g} and {b[1]:g}")
        if dist == "loguniform" and b[0] <= 0:
            raise StudyError(f"{where}: loguniform needs low > 0")
        if dist == "triangular":
            b[2] = (b[2] - b[0]) / (b[1] - b[0])  # SALib wants the peak as a fraction of the width
        names.append(name)
        bounds.append(b)
        dists.append(salib_name)
        if check_names:
            _check_range(name, dist, b, where)
    if len(names) < 2:
        raise StudyError("parameters: a sensitivity study needs at least two sampled parameters")
    return {"num_vars": len(names), "names": names, "bounds": bounds, "dists": dists}


def _check_range(name, dist, b, where):
    """The support of the distribution must lie in the parameter's allowed range."""
    if dist in ("normal",):
        return  # unbounded: runs outside the range are caught per run
    lo, hi = b[0], b[1]
    try:
        INPUTS[name].check(np.array([lo, hi]))
    except UserError as exc:
        raise StudyError(f"{where}: {exc}") from None
