"""The along-rail answer in blocks of segments: the numbers of the whole computation, and
blocks whose memory stays within the budget."""

import tracemalloc

import numpy as np
import pytest
import xarray as xr
from railslosh.io.netcdf import write_netcdf
from railslosh.study.analysis import field_blocks as fb
from railslosh.study.analysis.rail_field import along_rail
from railslosh.track.geometry import track_from_arrays
from SALib.sample import sobol as salib_sample

TOL = 1e-12
NAMES = ["fill_level", "liquid_damping", "speed_kmh"]
ANALYSIS = {"convergence_resamples": 40, "conf_level": 0.95, "seed": 7}


def study(n_base=64, n_seg=250, seed=3):
    """A Sobol design of 3 parameters, runs.nc-like profiles on n_seg 10 m segments (ln
    relative damage linear in x1, x2 with an interaction on the right rail; a constant
    segment and a stretch of identical segments, so that hot spots and top places tie) and
    the samples' attributes the field reads."""
    prob = {"num_vars": 3, "names": NAMES, "bounds": [[0.0, 1.0]] * 3}
    X = salib_sample.sample(prob, n_base, calc_second_order=False, seed=seed)
    start = 5.0 + 10.0 * np.arange(n_seg)
    centre = start + 5.0
    a, b = np.sin(centre / 150.0)[None], np.cos(centre / 200.0)[None]
    right = a * X[:, [0]] + b * X[:, [1]] + 0.3 * X[:, [2]] * X[:, [0]]
    left = 0.5 * a * X[:, [0]] + X[:, [2]]
    left[:, 7] = 0.2
    right[:, 100:106] = right[:, [100]]  # six equal segments: ties of the top places
    static = 1e6 * (1 + X[:, 2])
    dp = np.exp(np.stack([right, left], axis=1)) * static[:, None, None]
    total = dp.sum(axis=-1)
    runs = xr.Dataset(
        {
            "damage_profile": (("run", "rail", "segment"), dp.astype(np.float32)),
            "damage_total": (("run", "rail"), total),
            "damage_index": (("run", "rail"), total / (static[:, None] * n_seg)),
        },
        coords={
            "run": np.arange(len(X)),
            "rail": ["right", "left"],
            "segment": np.arange(n_seg),
            "segment_start": ("segment", start),
            "segment_centre": ("segment", centre),
        },
        attrs={"segment_length": 10.0},
    )
    samples = xr.Dataset(
        attrs={"sampling_method": "sobol", "problem": __import__("json").dumps(prob)}
    )
    knots = np.array([0.0, 600.0, 700.0, 1200.0, 1300.0, 10.0 * n_seg + 10.0])
    track = track_from_arrays(knots, [0.0, 0.0, 1 / 400, 1 / 400, 0.0, 0.0], ds=1.0)
    return runs, samples, track


def assert_same(whole: xr.Dataset, blocked: xr.Dataset, tol=TOL):
    """Every variable and coordinate equal: numbers within tol (relative, or absolute
    below 1: the indices and probabilities are of order 1), NaN where NaN, the rest
    exactly; the attributes equal."""
    assert set(whole.variables) == set(blocked.variables)
    for name in whole.variables:
        x, y = whole[name].values, blocked[name].values
        assert whole[name].dims == blocked[name].dims, name
        if x.dtype.kind == "f":
            assert np.array_equal(np.isnan(x), np.isnan(y)), name
            ok = ~np.isnan(x)
            err = np.abs(x[ok] - y[ok]) / np.maximum(1.0, np.abs(x[ok]))
            assert err.max(initial=0.0) <= tol, (name, err.max())
        else:
            assert np.array_equal(x, y), name
    assert whole.attrs == blocked.attrs


@pytest.fixture(scope="module")
def case():
    runs, samples, track = study()
    whole = along_rail(runs, samples, track, analysis=ANALYSIS, ci_segments=9)
    assert whole.attrs["refused"] == ""
    assert whole.attrs["top_k"] == 3  # ceil(1 % of 250): the tied stretch matters
    return runs, samples, track, whole


@pytest.mark.parametrize("width", [1, 7, 64, 249, 250, 1000])
def test_blocks_of_segments_give_the_whole_numbers(case, width):
    """Blocks of 1, 7 (does not divide 250), 64, 249 (a last block of one), all and more
    segments: every variable of field.nc within 1e-12 of the whole computation (bit-equal
    except the aggregated indices, whose sums over segments are added in another order)."""
    runs, samples, track, whole = case
    blocked = along_rail(
        runs, samples, track, analysis=ANALYSIS, ci_segments=9, block_segments=width
    )
    assert_same(whole, blocked)


def test_a_budget_and_a_lazily_read_file_give_the_whole_numbers(case, tmp_path):
    """runs.nc as rule gather writes it (float32 profiles in HDF5 chunks), opened lazily and
    read a block at a time within a budget of ~8 segments per block: the numbers of the
    whole computation on the loaded file."""
    runs, samples, track, _ = case
    path = write_netcdf(
        runs, tmp_path / "runs.nc", single_precision=("damage_profile",), bulky=("damage_profile",)
    )
    with xr.open_dataset(path) as lazy:
        budget = fb.block_bytes(runs.sizes["run"], 2, 8) / 2**20
        blocked = along_rail(
            lazy, samples, track, analysis=ANALYSIS, ci_segments=9, block_mib=budget
        )
        assert not lazy["damage_profile"].variable._in_memory  # never read whole
    with xr.open_dataset(path) as f:
        whole = along_rail(f.load(), samples, track, analysis=ANALYSIS, ci_segments=9)
    assert_same(whole, blocked)


def test_p_hot_spot_and_p_top_still_sum_to_one_and_k(case):
    runs, samples, track, _ = case
    out = along_rail(runs, samples, track, analysis=ANALYSIS, block_segments=7)
    np.testing.assert_allclose(out["p_hot_spot"].sum("segment"), 1.0, rtol=1e-12)
    np.testing.assert_allclose(out["p_top"].sum("segment"), out.attrs["top_k"], rtol=1e-12)


def test_blocked_refusal_is_the_whole_message(case):
    runs, samples, track, _ = case
    bad = runs.copy(deep=True)
    bad["damage_profile"][5, 0, 17] = np.nan
    bad["damage_profile"][9, 1, 3] = 0.0
    whole = along_rail(bad, samples, track, analysis=ANALYSIS)
    blocked = along_rail(bad, samples, track, analysis=ANALYSIS, block_mib=1e-3)
    assert "2 of 320 runs" in whole.attrs["refused"]
    assert blocked.attrs["refused"] == whole.attrs["refused"]


@pytest.mark.parametrize(
    ("n_run", "n_seg", "mib"),
    [(320, 250, 0.05), (16_384, 50_000, 512), (2048, 3001, 7.3), (10, 10, 1e6), (8, 4096, 0.5)],
)
def test_block_plans_cover_everything_within_the_budget(n_run, n_seg, mib):
    budget = mib * 2**20
    for blocks, per_item in (
        (fb.segment_blocks(n_run, 2, n_seg, budget), fb.block_bytes(n_run, 2, 1)),
        (fb.run_blocks(n_run, 2, n_seg, budget), fb.block_bytes(1, 2, n_seg)),
    ):
        n = n_seg if per_item == fb.block_bytes(n_run, 2, 1) else n_run
        assert blocks[0][0] == 0 and blocks[-1][1] == n
        assert all(b0 == a1 for (_, a1), (b0, _) in zip(blocks, blocks[1:], strict=False))
        widths = {b - a for a, b in blocks[:-1]}
        assert len(widths) <= 1  # equal blocks, the last one shorter
        for a, b in blocks:
            assert (b - a) * per_item <= budget or b - a == 1  # a budget below one item: 1


def test_the_blocked_job_allocates_within_its_budget():
    """The numpy memory a blocked computation allocates (tracemalloc sees numpy's buffers)
    stays within the block budget plus what the outputs themselves take, where the whole
    computation needs several times the float64 profile."""
    runs, samples, track = study(n_base=64, n_seg=2000)
    values = runs["damage_profile"].size
    budget = 1 * 2**20  # 1 MiB: ~ 1/40 of the whole computation's working set
    assert fb.BYTES_PER_VALUE * values > 30 * budget
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        out = along_rail(runs, samples, track, analysis=ANALYSIS, block_mib=budget / 2**20)
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    output = sum(v.nbytes for v in out.variables.values())
    assert peak <= budget + 4 * output, (peak, budget, output)
    assert peak < 8 * values  # less than the float64 profile once
