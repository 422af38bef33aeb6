"""Sensitivity methods, one module each (as in SALib): a method module has

* ``NAME``;
* ``check(sampling)``: raise :class:`railslosh.study.design.problem.StudyError` for a bad
  ``sampling`` section;
* ``n_runs(prob, sampling)``: the design's number of runs, without drawing it;
* ``sample(prob, sampling)``: the design matrix (runs x parameters), from SALib;
* ``analyse(prob, X, ys, names, n_base, second_order, analysis)``: the indices of the
  outputs ``ys`` (dict name -> (runs,) values) as ``(data_vars, coords)`` for a Dataset.

The spec (the names, ``check``, ``runs_per_base``, ``covering_n``) is read when the DAG
is built, so a method module imports numpy, SALib and the rest inside its functions.

Adding a method: write ``methods/<name>.py`` and list it in :data:`METHODS` (the schema's
``sampling.method`` enum is checked against it).
"""

from collections.abc import Mapping
from types import ModuleType

from railslosh.errors import StudyError
from railslosh.study.methods import morris, sobol

METHODS = {sobol.NAME: sobol, morris.NAME: morris}


def method_of(sampling: Mapping) -> ModuleType:
    name = sampling.get("method", "sobol")
    if name not in METHODS:
        raise StudyError(f"sampling.method = '{name}' is not one of {', '.join(METHODS)}")
    return METHODS[name]


def method_of_indices(ind) -> ModuleType:
    """The method that computed an indices Dataset (its ``method`` attribute)."""
    return method_of({"method": ind.attrs.get("method", "sobol")})
