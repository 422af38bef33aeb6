"""The groups of a chunk put back in run order in one pass: the same Dataset as xr.concat
along run followed by sortby("run") (what the runner did before)."""

import numpy as np
import xarray as xr
from railslosh.study.design.runner import _concat_runs, place_runs


def _part(runs, seed, tag):
    rng = np.random.default_rng(seed)
    k = runs.size
    return xr.Dataset(
        {
            "x": ("run", rng.random(k), {"units": "N", "group": tag}),
            "profile": (("run", "rail", "segment"), rng.random((k, 2, 5)).astype("f4")),
            "rail_first": (("rail", "run"), rng.random((2, k))),
            "failure": ("run", np.array(["", "unstable", "x"][:1] * k, dtype=object)),
            "why": ("run", np.array([f"r{r}" * (r % 3 + 1) for r in runs])),
            "stable": ("run", rng.random(k) > 0.5),
            "segment_start": ("segment", np.arange(5.0), {"units": "m"}),
        },
        coords={"run": runs, "seg_id": ("segment", np.arange(5))},
        attrs={"track": "t", "layout": "tank-car", "seed": tag},
    )


def test_place_runs_equals_concat_then_sortby():
    n = 23
    perm = np.random.default_rng(0).permutation(n)
    where = [np.sort(perm[:9]), np.sort(perm[9:10]), np.sort(perm[10:])]
    runs = np.arange(100, 100 + n)
    parts = [_part(runs[idx], i, f"g{i}") for i, idx in enumerate(where)]
    ref = _concat_runs(parts, "drop_conflicts").sortby("run")
    got = place_runs(parts, where, n)
    assert got.identical(ref)
    assert list(got.data_vars) == list(ref.data_vars) and list(got.coords) == list(ref.coords)
    assert "seed" not in got.attrs and got.attrs["layout"] == "tank-car"
    assert "group" not in got["x"].attrs and got["x"].attrs["units"] == "N"
