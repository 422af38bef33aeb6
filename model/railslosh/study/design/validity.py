"""Validity of a study's runs: where in the parameter space runs fail or lose their wheels'
contact, described so that a user knows which ranges to narrow."""

from __future__ import annotations

import numpy as np
import xarray as xr


def _condition(name: str, bad: np.ndarray, good: np.ndarray):
    """(direction, threshold, specificity) of the one-sided rule that holds for 90 % of the
    failed runs; specificity is the share of the valid runs the rule leaves out."""
    if good.size == 0:
        return ">", float(np.min(bad)), 0.0
    if np.median(bad) >= np.median(good):
        thr = float(np.quantile(bad, 0.1))
        return ">", thr, float(np.mean(good <= thr))
    thr = float(np.quantile(bad, 0.9))
    return "<", thr, float(np.mean(good >= thr))


def _holds(values, op, thr):
    return values > thr if op == ">" else values < thr


def failure_region(runs: xr.Dataset, names, bad: np.ndarray, what: str = "failed") -> str:
    """'speed_kmh > 96.3 with fill_level > 0.61 in 83 % of the failed runs (4 % of the
    others)': the two one-sided conditions on sampled parameters that best set the failed
    runs apart."""
    if not bad.any():
        return ""
    rules = []
    for name in names:
        v = runs[name].values.astype(float)
        op, thr, spec = _condition(name, v[bad], v[~bad])
        rules.append((spec, name, op, thr, v))
    rules.sort(key=lambda r: -r[0])
    chosen = rules[:2] if len(rules) > 1 else rules
    inside = np.ones(bad.size, dtype=bool)
    for _, _, op, thr, v in chosen:
        inside &= _holds(v, op, thr)
    text = " with ".join(f"{name} {op} {thr:.4g}" for _, name, op, thr, _ in chosen)
    share_bad = 100.0 * np.mean(inside[bad])
    share_good = 100.0 * np.mean(inside[~bad]) if (~bad).any() else 0.0
    return f"{text} in {share_bad:.0f} % of the {what} runs ({share_good:.0f} % of the others)"


def summary(runs: xr.Dataset) -> dict:
    """Counts and shares of failed, invalid (lift-off) and unsafe runs, per rail where it
    applies."""
    n = runs.sizes["run"]
    out = {"runs": n}
    valid = runs["valid"].values if "valid" in runs else runs["stable"].values
    stable = runs["stable"].values
    out["failed"] = int((~stable.astype(bool)).sum())
    out["invalid"] = int((~valid.astype(bool)).sum())
    for q in ("lift_off", "unsafe"):
        if q in runs:
            for rail in runs["rail"].values:
                v = runs[q].sel(rail=rail).values
                out[f"{q}_{rail}"] = int(np.nansum(v > 0))
    out["share_invalid"] = out["invalid"] / n if n else 0.0
    return out
