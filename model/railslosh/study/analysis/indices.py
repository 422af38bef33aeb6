"""Sensitivity indices of a study's outputs, by the method its design was drawn for."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.study.design.outputs import check_complete, output_name, output_values
from railslosh.study.design.samples import problem_of
from railslosh.study.methods import METHODS

#: outputs more skewed than this also get a moment-independent index (PAWN): a variance
#: driven by a tail can mislead the variance-based indices
SKEWNESS_THRESHOLD = 1.0

#: the analysis section's defaults (the configuration schema's, checked by the tests)
ANALYSIS_DEFAULTS = {
    "num_resamples": 500,
    "convergence_resamples": 100,
    "conf_level": 0.95,
    "seed": 1,
}


def analyse(
    runs: xr.Dataset,
    samples: xr.Dataset,
    outputs: Sequence[Mapping],
    analysis: Mapping,
    *,
    value_of=output_values,
    name_of=output_name,
) -> xr.Dataset:
    """Indices of every output (and, for Sobol, their convergence on prefixes of the design).

    ``value_of(runs, spec)`` and ``name_of(spec)`` read an output's values and name it (by
    default the per-track registry's, :mod:`railslosh.study.design.outputs`; the network's
    outputs: :mod:`railslosh.study.analysis.network`)."""
    analysis = {**ANALYSIS_DEFAULTS, **analysis}
    prob = problem_of(samples)
    method = samples.attrs["sampling_method"]
    n_base = int(samples.attrs["base_samples"])
    second = bool(samples.attrs["second_order"])
    names = [name_of(s) for s in outputs]
    ys, refused, constant = {}, {}, {}
    for name, spec in zip(names, outputs, strict=True):
        y = value_of(runs, spec)
        try:
            check_complete(runs, y, f"output '{name}'", prob)
        except StudyError as exc:  # analyse the others; say why this one is not
            refused[name] = str(exc)
            continue
        if is_constant(y):  # a flag that never fires: no variance to apportion
            constant[name] = float(y[0])
            refused[name] = (
                f"constant: {float(y[0]):g} in every one of the {y.size} runs (no variance: "
                "no indices)"
            )
            continue
        ys[name] = y
    if not ys:
        raise StudyError(" | ".join(refused.values()))
    done = [n for n in names if n in ys]
    X = np.stack([samples[n].values for n in prob["names"]], axis=1)
    spec = METHODS[method]
    # the design's settings the method's analysis needs (Morris: its grid levels)
    extra = {k: samples.attrs[k] for k in getattr(spec, "DESIGN_KEYS", ()) if k in samples.attrs}
    data, coords, kw = spec.analyse(prob, X, ys, done, n_base, second, analysis, **extra)
    out = xr.Dataset(data, coords={"output": done, "parameter": prob["names"], **coords})
    if getattr(spec, "VARIANCE_BASED", False):  # skewed outputs: a moment-independent index
        import scipy.stats  # (0.5 s to import: only where an analysis needs it)

        skew = {n: float(scipy.stats.skew(ys[n])) for n in done}
        out["skewness"] = (
            "output",
            [skew[n] for n in done],
            {"long_name": "sample skewness of the output", "units": "1"},
        )
        pawn = np.full((len(done), prob["num_vars"]), np.nan)
        for i, n in enumerate(done):
            if abs(skew[n]) > SKEWNESS_THRESHOLD:
                pawn[i] = pawn_median(prob, X, ys[n], seed=int(analysis["seed"]))
        out["pawn_median"] = (
            ("output", "parameter"),
            pawn,
            {
                "long_name": "PAWN index (median KS distance; moment-independent), "
                f"for outputs whose |skewness| exceeds {SKEWNESS_THRESHOLD:g}",
                "units": "1",
            },
        )
    out = out.reindex(output=names)  # refused outputs: NaN, with the reason in 'refused'
    out.attrs.update(
        {
            "title": "Sensitivity indices (railslosh)",
            "method": method,
            "base_samples": n_base,
            "num_resamples": kw["num_resamples"],
            "conf_level": kw["conf_level"],
            "bootstrap_seed": kw["seed"],
            "outputs": json.dumps(list(outputs)),
            "refused": json.dumps(refused),
            "constant": json.dumps(constant),
            "skewness_threshold": SKEWNESS_THRESHOLD,
        }
    )
    return out


def is_constant(y: np.ndarray) -> bool:
    """True if ``y`` is constant up to rounding: ``ptp(y) <= 4 eps max|y|`` (the criterion of
    :func:`railslosh.study.methods.estimators.zero_variance`, without standardising ``y``)."""
    hi, lo = float(np.max(y)), float(np.min(y))
    return hi - lo <= 4 * np.finfo(float).eps * max(abs(hi), abs(lo))


def pawn_median(prob: dict, X: np.ndarray, y: np.ndarray, *, seed: int, slices: int = 10):
    """SALib's PAWN (median over the conditioning slices) on the same runs."""
    from SALib.analyze import pawn

    res = pawn.analyze(
        {k: prob[k] for k in ("num_vars", "names", "bounds")}, X, y, S=slices, seed=seed
    )
    return np.asarray(res["median"], dtype=float)


def indices_table(ind: xr.Dataset):
    """Tidy pandas table: one row per output and parameter."""
    cols = [k for k, v in ind.data_vars.items() if v.dims == ("output", "parameter")]
    cols = [k for k in cols if k != "pawn_median"]  # (PAWN: only for skewed outputs)
    df = ind[cols].to_dataframe().reset_index()
    return df[["output", "parameter", *cols]]
