"""Sensitivity methods, one module each (as in SALib): a method module has

* ``NAME``;
* ``check(sampling)``: raise :class:`railslosh.study.design.problem.StudyError` for a bad
  ``sampling`` section;
* ``n_runs(prob, sampling)``: the design's number of runs, without drawing it;
* ``sample(prob, sampling)``: the design matrix (runs x parameters), from SALib;
* ``analyse(prob, X, ys, names, n_base, second_order, analysis)``: the indices of the
  outputs ``ys`` (dict name -> (runs,) values) as ``(data_vars, coords)`` for a Dataset.

Adding a method: write ``methods/<name>.py`` and list it in :data:`METHODS`.
"""

from railslosh.errors import StudyError
from railslosh.study.methods import morris, sobol

METHODS = {sobol.NAME: sobol, morris.NAME: morris}


def method_of(sampling) -> object:
    name = sampling.get("method", "sobol")
    if name not in METHODS:
        raise StudyError(f"sampling.method = '{name}' is not one of {', '.join(METHODS)}")
    return METHODS[name]
