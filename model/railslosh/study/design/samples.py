"""Designs of a study: the SALib design matrix, the design as a Dataset, its chunks."""

from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np
import xarray as xr

from railslosh.study.design.problem import StudyError, long_name_of, unit_of
from railslosh.study.methods import method_of


def design(prob: dict, sampling: Mapping) -> np.ndarray:
    """The design matrix X (runs x parameters) from SALib."""
    method_of(sampling).check(sampling)
    return method_of(sampling).sample(prob, sampling)


def n_runs_of(prob: dict, sampling: Mapping) -> int:
    """Number of runs the design will have, without drawing it."""
    method_of(sampling).check(sampling)
    return method_of(sampling).n_runs(prob, sampling)


def sample_dataset(prob: dict, sampling: Mapping, config: Mapping | None = None) -> xr.Dataset:
    X = design(prob, sampling)
    data = {}
    for i, name in enumerate(prob["names"]):
        data[name] = xr.Variable(
            "run",
            X[:, i],
            {
                "units": unit_of(name),
                "long_name": long_name_of(name),
                "distribution": prob["dists"][i],
                "distribution_parameters": np.asarray(prob["bounds"][i], dtype=float),
            },
        )
    ds = xr.Dataset(data, coords={"run": np.arange(X.shape[0])})
    ds.attrs.update(
        {
            "title": "Sensitivity-study design (railslosh)",
            "sampling_method": sampling.get("method", "sobol"),
            "base_samples": int(sampling["n"]),
            "second_order": int(bool(sampling.get("second_order", False))),
            "scramble": int(bool(sampling.get("scramble", True))),
            "seed": int(sampling.get("seed", 0)),
            "num_levels": int(sampling.get("num_levels", 4)),
            "problem": json.dumps(prob),
        }
    )
    return ds


def problem_of(samples: xr.Dataset) -> dict:
    return json.loads(samples.attrs["problem"])


def chunk_bounds(n_runs: int, chunk_size: int) -> list[tuple[int, int]]:
    if chunk_size < 1:
        raise StudyError("chunk_size must be >= 1")
    return [(s, min(s + chunk_size, n_runs)) for s in range(0, n_runs, chunk_size)]


def n_chunks(n_runs: int, chunk_size: int) -> int:
    return len(chunk_bounds(n_runs, chunk_size))


def design_rows(parameters: Mapping, sampling: Mapping, start: int, stop: int) -> xr.Dataset:
    """Rows [start, stop) of the design (the runs of one chunk), as :func:`sample_dataset`.

    For a NESTED method (Sobol: a design of N base samples is the prefix of the design of
    every larger power of two, scrambled Sobol sequence, the same seed, no skipped points)
    the rows are drawn from the smallest design that covers them (the method's
    ``covering_n``) and do not depend on ``sampling["n"]`` (which may be absent).  Morris
    trajectories are not prefixes: their design is drawn with ``sampling["n"]``."""
    from railslosh.study.design.problem import problem

    prob = problem(parameters)
    spec = dict(sampling)
    method = method_of(spec)
    if method.NESTED:
        spec["n"] = method.covering_n(stop, method.runs_per_base(prob["num_vars"], spec))
    ds = sample_dataset(prob, spec).isel(run=slice(int(start), int(stop)))
    if ds.sizes["run"] != stop - start:
        raise StudyError(f"the design has no rows {start}..{stop - 1}")
    ds.attrs.pop("base_samples", None)
    ds.attrs["rows"] = f"{start}..{stop - 1}"
    return ds
