"""railslosh.study.analysis.stopping: the decision of a level of sampling.until_ci, the
report's text."""

import json

import numpy as np
import pytest
import xarray as xr
from railslosh.study.analysis.stopping import level_decision, stopping_lines, widest_ci


def _indices(conf, outputs=("a", "b"), refused=None):
    ds = xr.Dataset(
        {"ST_conf": (("output", "parameter"), np.asarray(conf, dtype=float))},
        coords={"output": list(outputs), "parameter": ["p", "q"]},
    )
    ds.attrs.update(conf_level=0.95, refused=json.dumps(refused or {}))
    return ds


def test_the_widest_interval_over_outputs_parameters_and_tracks():
    ind = {"t1": _indices([[0.1, 0.2], [0.05, 0.3]]), "t2": _indices([[0.25, 0.1], [0.1, 0.1]])}
    assert widest_ci(ind) == {"ci": 0.3, "output": "b", "parameter": "q", "track": "t1"}
    d = level_decision(ind, n=64, until_ci=0.3)
    assert not d["met"] and d["n"] == 64  # below, not equal
    assert level_decision(ind, n=64, until_ci=0.31)["met"]


def test_refused_outputs_do_not_count_and_a_missing_interval_never_meets():
    refused = _indices([[0.1, 0.1], [np.nan, np.nan]], refused={"b": "12 runs failed"})
    assert widest_ci({"t": refused})["ci"] == 0.1
    missing = _indices([[0.1, np.nan], [0.1, 0.1]])
    d = level_decision({"t": missing}, n=16, until_ci=0.5)
    assert not d["met"] and d["widest"]["ci"] is None and d["widest"]["parameter"] == "q"
    json.dumps(d)  # the decision file is JSON
    with pytest.raises(ValueError, match="no analysed output"):
        widest_ci({"t": _indices([[np.nan] * 2] * 2, refused={"a": "x", "b": "y"})})


def test_the_report_says_where_it_stopped_and_why():
    levels = [
        level_decision({"t": _indices([[0.9, 0.2], [0.1, 0.1]])}, n=16, until_ci=0.5),
        level_decision({"t": _indices([[0.4, 0.2], [0.1, 0.1]])}, n=32, until_ci=0.5),
    ]
    text = "\n".join(stopping_lines(levels, max_n=128))
    assert "Met the target at n = 32: the widest 95% confidence interval of ST" in text
    assert "0.4000 < until_ci = 0.5, for output `a` (parameter `p`) on track `t`" in text
    assert (
        "| 16 | 0.9000 | a | p | t | no |" in text and "| 32 | 0.4000 | a | p | t | yes |" in text
    )
    levels[1]["met"] = False
    text = "\n".join(stopping_lines(levels, max_n=32))
    assert "Stopped at max_n = 32 without meeting the target" in text and ">= until_ci" in text
