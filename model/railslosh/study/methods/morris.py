"""Morris elementary-effects screening (SALib)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

from railslosh.errors import StudyError

if TYPE_CHECKING:  # numpy is imported where it is used: the DAG reads this spec
    import numpy as np

NAME = "morris"
#: what the report calls the method's indices
TITLE = "elementary effects (Morris screening)"
#: a design of 2n trajectories does not extend that of n
NESTED = False
#: the indices the report and figures show, each with its CI half-width, the main one last
REPORTED = (("mu_star", "mu_star_conf"),)
INDICES = ("mu", "mu_star", "sigma", "mu_star_conf")
#: the design's attributes (samples.nc) its analysis takes as keywords
DESIGN_KEYS = ("num_levels",)


def check(sampling: Mapping) -> None:
    """What the schema cannot say about ``sampling`` (raises :class:`StudyError`)."""
    if int(sampling["n"]) < 2:
        raise StudyError(f"sampling.n = {int(sampling['n'])}: Morris needs at least 2 trajectories")
    if sampling.get("second_order"):
        raise StudyError(
            "sampling.second_order: only for method sobol "
            "(Morris screening has no second-order indices)"
        )


def runs_per_base(d: int, sampling: Mapping) -> int:
    """Runs per trajectory of ``d`` parameters (one-at-a-time steps)."""
    return d + 1


def covering_n(rows: int, per_base: int) -> None:
    """No smaller design holds a larger one's rows (NESTED is false)."""
    return None


def n_runs(prob: dict, sampling: Mapping) -> int:
    return int(sampling["n"]) * runs_per_base(prob["num_vars"], sampling)


def sample(prob: dict, sampling: Mapping) -> np.ndarray:
    from SALib.sample import morris

    return morris.sample(
        prob,
        int(sampling["n"]),
        num_levels=int(sampling.get("num_levels", 4)),
        seed=int(sampling.get("seed", 0)),
    )


def indices(
    prob: dict,
    X: np.ndarray,
    y: np.ndarray,
    *,
    num_levels: int = 4,
    num_resamples: int = 1000,
    conf_level: float = 0.95,
    seed: int = 0,
) -> dict[str, np.ndarray]:
    import numpy as np
    from SALib.analyze import morris

    res = morris.analyze(
        prob,
        X,
        y,
        num_resamples=num_resamples,
        conf_level=conf_level,
        num_levels=num_levels,
        print_to_console=False,
        seed=int(seed),
    )
    return {k: np.asarray(res[k], dtype=float) for k in INDICES}


def analyse(
    prob,
    X,
    ys: dict,
    names,
    n_base: int,
    second_order: bool,
    analysis: Mapping,
    num_levels: int = 4,
):
    import numpy as np

    d = prob["num_vars"]
    kw = dict(
        num_resamples=int(analysis["num_resamples"]),
        conf_level=float(analysis["conf_level"]),
        seed=int(analysis["seed"]),
    )
    M = {k: np.full((len(names), d), np.nan) for k in INDICES}
    for i, name in enumerate(names):
        res = indices(prob, X, ys[name], num_levels=int(num_levels), **kw)
        for k in M:
            M[k][i] = res[k]
    data = {
        k: (("output", "parameter"), v, {"long_name": f"Morris elementary effects: {k}"})
        for k, v in M.items()
    }
    return data, {}, kw
