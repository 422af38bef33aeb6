"""The sampling and analysis code of the study on functions with known indices."""

import json
import re

import numpy as np
import pytest
import xarray as xr
from railslosh.errors import StudyError, UserError
from railslosh.study.analysis import analyse
from railslosh.study.design import (
    chunk_bounds,
    design,
    gather,
    n_runs_of,
    problem,
    sample_dataset,
)
from railslosh.study.methods.sobol import convergence_prefixes
from railslosh.study.methods.sobol import indices as sobol_indices


def ishigami(X, a=7.0, b=0.1):
    return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])


def ishigami_exact(a=7.0, b=0.1):
    """Closed-form Sobol indices of the Ishigami function on [-pi, pi]^3."""
    pi = np.pi
    V1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    V2 = a**2 / 8
    V13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
    V = V1 + V2 + V13
    return np.array([V1, V2, 0.0]) / V, np.array([V1 + V13, V2, V13]) / V


def test_ishigami_indices_through_project_code():
    spec = {f"x{i}": {"distribution": "uniform", "low": -np.pi, "high": np.pi} for i in (1, 2, 3)}
    prob = problem(spec, check_names=False)
    X = design(prob, {"method": "sobol", "n": 4096, "seed": 7})
    assert X.shape == (n_runs_of(prob, {"n": 4096}), 3)
    res = sobol_indices(prob, ishigami(X), second_order=False, num_resamples=200, seed=1)
    S1, ST = ishigami_exact()
    assert np.allclose(S1, [0.3139, 0.4424, 0.0], atol=1e-3)  # the literature values
    assert np.allclose(ST, [0.5576, 0.4424, 0.2437], atol=1e-3)
    assert np.allclose(res["S1"], S1, atol=0.03)
    assert np.allclose(res["ST"], ST, atol=0.03)
    assert np.all(res["S1_conf"] < 0.05)


def test_linear_model_indices_are_squared_weights():
    """y = sum c_i x_i with independent uniform x_i: S1 = ST = c_i^2 / sum c^2."""
    c = np.array([1.0, 2.0, 0.5])
    spec = {f"x{i}": {"distribution": "uniform", "low": 0.0, "high": 1.0} for i in range(3)}
    prob = problem(spec, check_names=False)
    X = design(prob, {"method": "sobol", "n": 2048, "seed": 3, "second_order": True})
    res = sobol_indices(prob, X @ c, second_order=True, num_resamples=100, seed=2)
    expect = c**2 / np.sum(c**2)
    assert np.allclose(res["S1"], expect, atol=0.01)
    assert np.allclose(res["ST"], expect, atol=0.01)
    assert np.nanmax(np.abs(res["S2"])) < 0.02


def test_analyse_refuses_missing_runs_and_says_where():
    spec = {
        "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.9},
        "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
    }
    prob = problem(spec)
    samples = sample_dataset(prob, {"n": 8, "seed": 1})
    n = samples.sizes["run"]
    y = samples["speed_kmh"].values.copy()
    y[[3, 5]] = np.nan
    runs = xr.Dataset(
        {
            "hot_spot_ratio": (("run", "rail"), np.stack([y, y], 1)),
            "fill_level": ("run", samples["fill_level"].values),
            "speed_kmh": ("run", samples["speed_kmh"].values),
            "failure": ("run", np.where(np.isnan(y), "unstable system", "")),
        },
        coords={"rail": ["right", "left"], "run": np.arange(n)},
    )
    with pytest.raises(StudyError, match=r"2 of 32 runs \(6.2 %\).*unstable.*Where: .*speed_kmh"):
        analyse(runs, samples, [{"quantity": "hot_spot_ratio"}], {"num_resamples": 10})


def _region_study(n=256):
    spec = {
        "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.9},
        "speed_kmh": {"distribution": "uniform", "low": 60, "high": 120},
        "liquid_damping": {"distribution": "uniform", "low": 1e3, "high": 5e3},
    }
    prob = problem(spec)
    samples = sample_dataset(prob, {"n": n, "seed": 4})
    v, f = samples["speed_kmh"].values, samples["fill_level"].values
    lifted = (v > 96) & (f > 0.6)  # a known failure region
    ratio = np.where(lifted, np.nan, v / 60 + f)
    unload = 0.4 + 0.5 * (v - 60) / 60 * f  # defined for every run, skewed by the square below
    runs = xr.Dataset(
        {
            "hot_spot_ratio": (("run", "rail"), np.stack([ratio, ratio], 1)),
            "unloading_ratio": (("run", "rail"), np.stack([unload, unload**6], 1)),
            "failure": ("run", np.where(lifted, "wheel lift-off on the left rail at 12 m", "")),
            **{k: ("run", samples[k].values) for k in prob["names"]},
        },
        coords={"rail": ["right", "left"], "run": np.arange(v.size)},
    )
    return prob, samples, runs, lifted


def test_failed_region_is_described_and_other_outputs_are_analysed():
    from railslosh.study.design.validity import failure_region

    prob, samples, runs, lifted = _region_study()
    text = failure_region(runs, prob["names"], lifted)
    assert text.startswith(("speed_kmh > ", "fill_level > "))
    assert "speed_kmh > 9" in text and "fill_level > 0.6" in text
    # each condition holds for 90 % of the failed runs, both together for ~80 %, and the
    # rule leaves out nearly all the others
    m = re.search(r"in (\d+) % of the failed runs \((\d+) % of the others\)", text)
    assert 70 <= int(m.group(1)) <= 95 and int(m.group(2)) <= 5
    outs = [
        {"quantity": "hot_spot_ratio"},
        {"quantity": "unloading_ratio", "rail": "right"},
        {"quantity": "unloading_ratio", "rail": "left"},
    ]
    ind = analyse(runs, samples, outs, {"num_resamples": 20, "convergence_resamples": 10})
    refused = json.loads(ind.attrs["refused"])
    assert list(refused) == ["hot_spot_ratio_right"]
    assert "wheel lift-off" in refused["hot_spot_ratio_right"]
    assert np.all(np.isnan(ind["ST"].sel(output="hot_spot_ratio_right")))
    st = ind["ST"].sel(output="unloading_ratio_right")
    assert st.sel(parameter="liquid_damping") < 0.02 < st.sel(parameter="speed_kmh")
    # the sixth power is skewed: it also gets the moment-independent PAWN index
    sk = ind["skewness"]
    assert abs(float(sk.sel(output="unloading_ratio_left"))) > ind.attrs["skewness_threshold"]
    pawn = ind["pawn_median"].sel(output="unloading_ratio_left")
    assert np.all(np.isfinite(pawn)) and pawn.sel(parameter="liquid_damping") < pawn.sel(
        parameter="speed_kmh"
    )
    if abs(float(sk.sel(output="unloading_ratio_right"))) <= ind.attrs["skewness_threshold"]:
        assert np.all(np.isnan(ind["pawn_median"].sel(output="unloading_ratio_right")))


def test_config_errors_name_the_key():
    with pytest.raises(UserError, match="parameters.fill_lvl"):
        problem(
            {
                "fill_lvl": {"distribution": "uniform", "low": 0.3, "high": 0.9},
                "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
            }
        )
    with pytest.raises(UserError, match=r"parameters.fill_level.*fill_level"):
        problem(
            {
                "fill_level": {"distribution": "uniform", "low": 0.3, "high": 1.2},
                "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
            }
        )
    with pytest.raises(UserError, match="power of two"):
        design(
            problem(
                {
                    "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.9},
                    "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
                }
            ),
            {"n": 100},
        )


def test_prefixes_and_chunks():
    assert convergence_prefixes(1024) == [128, 256, 512, 1024]
    assert chunk_bounds(10, 4) == [(0, 4), (4, 8), (8, 10)]
    parts = [
        xr.Dataset({"v": ("run", np.arange(a, b) * 2.0)}, coords={"run": np.arange(a, b)})
        for a, b in chunk_bounds(10, 4)
    ]
    out = gather(parts[::-1])
    assert out["v"].values.tolist() == (np.arange(10) * 2.0).tolist()
    with pytest.raises(StudyError, match="exactly once"):
        gather(parts[:2], n_runs=10)
    with pytest.raises(StudyError, match="exactly once"):
        gather([parts[0], parts[2]])


def test_run_chunk_records_failed_runs_with_reasons():
    from railslosh.study.design import run_chunk

    samples = xr.Dataset(
        {
            "fill_level": ("run", [0.5, 1.2, 0.5]),
            "spring_stiffness": ("run", [5e6, 5e6, 1e4]),
            "speed_kmh": ("run", [50.0, 50.0, 50.0]),
        },
        coords={"run": [0, 1, 2]},
    )
    station = np.arange(0, 600.5, 0.5)
    kappa = np.interp(station, [0, 100, 160, 600], [0, 0, 1 / 300, 1 / 300])
    res = run_chunk((station, kappa), samples, 0, 3)
    assert res["stable"].values.tolist() == [True, False, False]
    assert "fill_level" in str(res["failure"].values[1])
    assert "unstable" in str(res["failure"].values[2])
    hsr = res["hot_spot_ratio"].sel(rail="right").values
    assert np.isfinite(hsr[0]) and np.all(np.isnan(hsr[1:]))
    assert res["fill_level"].values[1] == 1.2  # the sampled value is kept, not the substitute


def test_morris_screening_ranks_a_linear_model():
    """y = 10 x_a + 1 x_b on [0, 1]^2: mu* equals the slope of each input."""
    spec = {
        "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.9},
        "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
    }
    prob = problem(spec)
    samples = sample_dataset(prob, {"method": "morris", "n": 20, "seed": 3})
    assert samples.sizes["run"] == n_runs_of(prob, {"method": "morris", "n": 20})
    f = (samples["fill_level"].values - 0.3) / 0.6
    v = (samples["speed_kmh"].values - 30) / 40
    y = 10 * f + 1 * v
    runs = xr.Dataset(
        {"hot_spot_ratio": (("run", "rail"), np.stack([y, y], 1))},
        coords={"rail": ["right", "left"], "run": np.arange(y.size)},
    )
    ind = analyse(runs, samples, [{"quantity": "hot_spot_ratio"}], {"num_resamples": 20})
    mu_star = ind["mu_star"].sel(output="hot_spot_ratio_right").values
    assert mu_star == pytest.approx([10.0, 1.0], rel=1e-9)


def test_liquid_model_as_a_categorical_factor():
    """sloshing_model_factor < 0.5 runs the paper's pendulum, >= 0.5 the modal one: each run
    equals the same run with the model fixed, and the factor gets indices."""
    from railslosh.study.design.runner import run_chunk
    from railslosh.track.geometry import track_from_arrays

    station = np.arange(0.0, 800.5, 0.5)
    kappa = np.interp(station, [0, 100, 160, 500, 560, 800], [0, 0, 1 / 229, 1 / 229, 0, 0])
    track = track_from_arrays(station, kappa, None, name="c", ds=0.5)
    spec = {
        "speed_kmh": {"distribution": "uniform", "low": 40, "high": 70},
        "sloshing_model_factor": {"distribution": "uniform", "low": 0, "high": 1},
    }
    samples = sample_dataset(problem(spec), {"n": 8, "seed": 2})
    runs = run_chunk(track, samples, 0, samples.sizes["run"])
    assert runs["run"].values.tolist() == list(range(samples.sizes["run"]))
    factor = samples["sloshing_model_factor"].values
    for model in ("paper", "modal"):
        idx = np.flatnonzero((factor >= 0.5) == (model == "modal"))
        alone = run_chunk(
            track, samples.isel(run=idx), 0, idx.size, model={"sloshing_model": model}
        )
        np.testing.assert_array_equal(
            runs["damage_total"].isel(run=idx).values, alone["damage_total"].values
        )
    ind = analyse(
        runs,
        samples,
        [{"quantity": "hot_spot_ratio"}],
        {"num_resamples": 20, "convergence_resamples": 10},
    )
    assert (
        float(ind["ST"].sel(output="hot_spot_ratio_right", parameter="sloshing_model_factor"))
        > 0.001
    )


@pytest.mark.parametrize("compressible", [False, True])
def test_bulky_float32_profiles_round_trip(tmp_path, compressible):
    """runs.nc's damage profiles: float32 in HDF5 chunks of whole runs, zlib only where it
    halves them (random profiles: raw; smooth ones: zlib); the rest always zlib."""
    import netCDF4
    from railslosh.io.netcdf import BULKY_CHUNK_ROWS, write_netcdf

    rng = np.random.default_rng(0)
    n = BULKY_CHUNK_ROWS + 100
    prof = rng.lognormal(size=(n, 2, 7))
    if compressible:
        prof = np.round(prof, 1)
    ds = xr.Dataset(
        {
            "damage_profile": (("run", "rail", "segment"), prof),
            "damage_index": (("run", "rail"), rng.random((n, 2))),
        },
        coords={"run": np.arange(n), "rail": ["right", "left"]},
    )
    path = write_netcdf(
        ds, tmp_path / "runs.nc", single_precision=("damage_profile",), bulky=("damage_profile",)
    )
    with netCDF4.Dataset(path) as nc:
        var = nc["damage_profile"]
        assert var.dtype == np.float32 and var.filters()["zlib"] == compressible
        assert var.chunking() == [BULKY_CHUNK_ROWS, 2, 7]
        assert nc["damage_index"].filters()["zlib"]
    with xr.open_dataset(path) as back:
        np.testing.assert_array_equal(
            back["damage_profile"].values, ds["damage_profile"].values.astype(np.float32)
        )
        np.testing.assert_array_equal(back["damage_index"].values, ds["damage_index"].values)
