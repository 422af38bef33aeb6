"""Sobol indices from a Saltelli/Sobol design (SALib), with bootstrap confidence intervals
and their convergence on the prefixes N/8, N/4, N/2, N of the design."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

from railslosh.errors import StudyError

if TYPE_CHECKING:  # numpy is imported where it is used: the DAG reads this spec
    import numpy as np

NAME = "sobol"
#: what the report calls the method's indices
TITLE = "variance-based (Sobol) indices"
#: the design of 2n base samples extends that of n (scrambled Sobol sequence, one seed)
NESTED = True
#: the indices the report and figures show, each with its CI half-width, the main one last
REPORTED = (("S1", "S1_conf"), ("ST", "ST_conf"))
#: variance-based: a skewed output also gets the moment-independent PAWN index beside ST
VARIANCE_BASED = True
INDEX_NAMES = {
    "S1": "first-order Sobol index",
    "ST": "total-order Sobol index",
    "S1_conf": "half-width of the bootstrap confidence interval of S1",
    "ST_conf": "half-width of the bootstrap confidence interval of ST",
}


def check(sampling: Mapping) -> None:
    """What the schema cannot say about ``sampling`` (raises :class:`StudyError`)."""
    n = int(sampling["n"])
    if n < 2 or n & (n - 1):
        raise StudyError(
            f"sampling.n = {n}: the Sobol sequence needs a power of two (e.g. 256, 512, 1024)"
        )


def runs_per_base(d: int, sampling: Mapping) -> int:
    """Runs per base sample of a design of ``d`` parameters (Saltelli's scheme)."""
    return 2 * d + 2 if sampling.get("second_order", False) else d + 2


def covering_n(rows: int, per_base: int) -> int:
    """The smallest design (base samples) whose first ``rows`` runs are the rows of every
    larger one: a power of two (at least 2)."""
    need = max(2, -(-int(rows) // per_base))
    return 1 << (need - 1).bit_length()


def n_runs(prob: dict, sampling: Mapping) -> int:
    return int(sampling["n"]) * runs_per_base(prob["num_vars"], sampling)


def sample(prob: dict, sampling: Mapping) -> np.ndarray:
    from SALib.sample import sobol

    return sobol.sample(
        prob,
        int(sampling["n"]),
        calc_second_order=bool(sampling.get("second_order", False)),
        scramble=bool(sampling.get("scramble", True)),
        seed=int(sampling.get("seed", 0)),
    )


def indices(
    prob: dict,
    y: np.ndarray,
    *,
    second_order: bool,
    num_resamples: int = 1000,
    conf_level: float = 0.95,
    seed: int = 0,
) -> dict[str, np.ndarray]:
    """SALib's Sobol analysis of one output.  The bootstrap is always seeded: SALib skips
    seeding for a falsy seed (0), so the seed goes in as a Generator."""
    import numpy as np
    from SALib.analyze import sobol

    if np.var(y) == 0:
        d = prob["num_vars"]
        zeros = np.zeros(d)
        out = {"S1": zeros, "S1_conf": zeros, "ST": zeros, "ST_conf": zeros}
        if second_order:
            out.update(S2=np.zeros((d, d)), S2_conf=np.zeros((d, d)))
        return out
    res = sobol.analyze(
        prob,
        y,
        calc_second_order=second_order,
        num_resamples=num_resamples,
        conf_level=conf_level,
        print_to_console=False,
        seed=np.random.default_rng(int(seed)),
    )
    keep = ("S1", "S1_conf", "ST", "ST_conf", "S2", "S2_conf")
    return {k: np.asarray(v) for k, v in res.items() if k in keep}


def indices_of_columns(
    prob: dict, Y: np.ndarray, *, num_resamples: int, conf_level: float = 0.95, seed: int = 0
) -> dict[str, np.ndarray]:
    """:func:`indices` (first-order design) of every column of Y (runs, outputs) at once:
    S1, ST, S1_conf, ST_conf, each (outputs, d).

    The estimators of :mod:`railslosh.study.methods.estimators` (SALib's formulas, all columns and
    resamples in a few matrix products) on the resample rows of
    :func:`railslosh.study.methods.estimators.resample_index`;
    a column that is constant up to rounding (which SALib would divide by a zero or
    rounding-level standard deviation) goes through :func:`indices` itself."""
    import numpy as np

    from railslosh.study.methods import estimators as est

    d = prob["num_vars"]
    Y = np.asarray(Y, dtype=float)
    N = est.n_base(Y.shape[0], d)
    S1, ST = est.sobol_first_total(Y, d)
    r = est.resample_index(N, num_resamples, seed)
    c1, cT = est.sobol_bootstrap(Y, d, conf_level=conf_level, index=r)
    out = {"S1": S1, "ST": ST, "S1_conf": c1, "ST_conf": cT}
    for i in np.flatnonzero(est.zero_variance(Y)):
        res = indices(
            prob,
            Y[:, i],
            second_order=False,
            num_resamples=num_resamples,
            conf_level=conf_level,
            seed=seed,
        )
        for k in out:
            out[k][i] = res[k]
    return out


def convergence_prefixes(n_base: int) -> list[int]:
    """Base-sample counts N/8, N/4, N/2, N (at least 2 each)."""
    return sorted({max(2, n_base // d) for d in (8, 4, 2, 1)})


def analyse(prob, X, ys: dict, names, n_base: int, second_order: bool, analysis: Mapping):
    import numpy as np

    d = prob["num_vars"]
    kw = dict(
        num_resamples=int(analysis["num_resamples"]),
        conf_level=float(analysis["conf_level"]),
        seed=int(analysis["seed"]),
    )
    # the prefixes only show the trend; their CIs need fewer bootstrap resamples
    kw_prefix = {
        **kw,
        "num_resamples": min(kw["num_resamples"], int(analysis["convergence_resamples"])),
    }
    per_base = runs_per_base(d, {"second_order": second_order})
    prefixes = convergence_prefixes(n_base)
    n_out = len(names)
    S = {k: np.full((n_out, d), np.nan) for k in ("S1", "S1_conf", "ST", "ST_conf")}
    S2 = {k: np.full((n_out, d, d), np.nan) for k in ("S2", "S2_conf")}
    conv = {
        k: np.full((n_out, len(prefixes), d), np.nan) for k in ("S1", "ST", "S1_conf", "ST_conf")
    }
    if second_order or prob.get("groups"):  # SALib per output (S2; groups)
        for i, name in enumerate(names):
            y = ys[name]
            res = indices(prob, y, second_order=second_order, **kw)
            for k in S:
                S[k][i] = res[k]
            if second_order:
                for k in S2:
                    S2[k][i] = res[k]
            for j, nb in enumerate(prefixes):
                rj = (
                    res
                    if nb == n_base
                    else indices(prob, y[: nb * per_base], second_order=second_order, **kw_prefix)
                )
                for k in conv:
                    conv[k][i, j] = rj[k]
    else:  # every output and resample at once: the same numbers as the loop above
        Y = np.column_stack([np.asarray(ys[name], dtype=float) for name in names])
        for j, nb in enumerate(prefixes):
            rj = indices_of_columns(prob, Y[: nb * per_base], **(kw if nb == n_base else kw_prefix))
            for k in conv:
                conv[k][:, j] = rj[k]
            if nb == n_base:
                for k in S:
                    S[k][:] = rj[k]
    data, coords = {}, {}
    for k, v in S.items():
        data[k] = (("output", "parameter"), v, {"long_name": INDEX_NAMES[k], "units": "1"})
    if second_order:
        coords["parameter_2"] = prob["names"]
        for k, v in S2.items():
            long = "second-order Sobol index" + (" (CI half-width)" if k.endswith("conf") else "")
            data[k] = (("output", "parameter", "parameter_2"), v, {"long_name": long, "units": "1"})
    coords["base_samples"] = (
        "base_samples",
        prefixes,
        {"long_name": "number of base samples of the design prefix"},
    )
    for k, v in conv.items():
        data[f"{k}_convergence"] = (
            ("output", "base_samples", "parameter"),
            v,
            {"long_name": f"{INDEX_NAMES[k]} on a prefix of the design", "units": "1"},
        )
    return data, coords, kw
