"""A study's outputs: the quantities of the output registry that get indices, by rail and
transform (``log``), and the check that every run of the design has a value."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from railslosh.errors import StudyError
from railslosh.quantities import outputs as registry

TRANSFORMS = ("none", "log")


def quantities() -> list[str]:
    """Quantities a study can analyse (the registry's per-run ones)."""
    return registry.analysable_names()


def output_name(spec: Mapping) -> str:
    q = spec["quantity"]
    rail = spec.get("rail", "right")
    tr = spec.get("transform", "none")
    return f"{'log_' if tr == 'log' else ''}{q}_{rail}"


def output_values(runs: xr.Dataset, spec: Mapping) -> np.ndarray:
    q = spec["quantity"]
    allowed = quantities()
    if q not in allowed:
        raise StudyError(f"outputs: quantity '{q}' is not one of {', '.join(allowed)}")
    if q not in runs:
        raise StudyError(
            f"outputs: quantity '{q}' is not in the results "
            "(is its reference cargo in model.references?)"
        )
    var = runs[q]
    y = (var.sel(rail=spec.get("rail", "right")) if "rail" in var.dims else var).values
    y = y.astype(float)
    if spec.get("transform", "none") == "log":
        with np.errstate(divide="ignore", invalid="ignore"):
            y = np.log(y)
    return y


def check_complete(runs: xr.Dataset, y: np.ndarray, label: str, prob: dict) -> None:
    """Refuse to analyse a design with missing runs: say how many, where in the parameter
    space and why, and what to do."""
    from railslosh.study.design.validity import failure_region

    bad = ~np.isfinite(y)
    if not bad.any():
        return
    reasons = sorted(set(runs["failure"].values[bad].tolist())) if "failure" in runs else []
    kinds = sorted({r.split(" at ")[0] for r in reasons if r})
    why = "; ".join(kinds) or "undefined output (e.g. log of a non-positive value)"
    raise StudyError(
        f"{label}: {int(bad.sum())} of {y.size} runs ({100 * bad.mean():.1f} %) have no value; "
        f"Sobol indices need every run of the design. Why: {why}. Where: "
        f"{failure_region(runs, prob['names'], bad)}. "
        "Narrow the parameter ranges there (config parameters), or analyse an output that is "
        "defined for every run (unloading_ratio, lift_off, unsafe, peak_force, min_force)."
    )
