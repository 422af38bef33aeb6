"""The damage power by periods (railslosh.engine.localpoly, kernels_local): the error bound holds,
and the bins equal the per-station sums (compiled per-station kernel, numpy fallback, numpy's **
on the reference forces) on smooth and irregular track, for both layouts, non-integer exponents,
with and without the fallback of a power per station."""

import numpy as np
import pytest
from railslosh.damage.batch import SegmentPlan, axle_layout
from railslosh.engine import backend as engine_backend
from railslosh.engine import localpoly
from railslosh.engine import stream as engine
from railslosh.engine.stream import sum_into_targets
from railslosh.simulation.setup import prepare_batch

numba_only = pytest.mark.skipif(not engine_backend.numba_available(), reason="numba not installed")
DS = 0.5
FRA4 = {"spectrum": "fra", "class": 4, "band": [3, 150], "seed": 7}


@pytest.mark.parametrize("degree", [8, localpoly.DEGREE, 13])
def test_interpolant_error_is_within_the_bound(degree):
    n = np.r_[np.arange(1.0, 10.01, 0.25), np.random.default_rng(0).uniform(1.0, 10.0, 400)]
    delta = localpoly.radius(n, degree)
    assert np.all(delta > 0) and np.all(delta <= localpoly.MAX_RADIUS)
    b = localpoly.bound(n, delta, degree)
    assert np.all(b <= localpoly.TOL * (1 + 1e-9))
    c = localpoly.coefficients(n, delta, degree)
    eps = np.linspace(-1.0, 1.0, 2001)[None, :] * delta[:, None]
    exact = (1.0 + eps) ** n[:, None]
    err = np.abs(localpoly.evaluate(c[:, None, :], eps) - exact) / exact
    assert np.all(err.max(axis=1) <= b), (err.max(axis=1) / b).max()


def test_radius_grows_with_the_degree_and_integer_exponents_are_exact():
    n = np.array([1.0, 2.0, 3.0, 3.5, 4.0])
    d = localpoly.radius(n)
    assert localpoly.radius(3.5, localpoly.DEGREE + 2) > d[3]  # truncation-limited
    # integer n <= K: C(n, K+1) = 0, only the rounding allowance limits delta
    assert np.all(localpoly._binom_abs(n[[0, 1, 2, 4]], localpoly.DEGREE + 1) == 0)
    assert np.all(d[[0, 1, 2, 4]] > d[3])


def track(radius=300.0, cant=0.05):
    s = np.cumsum([0, 60, 40, 120, 40, 40, 120, 40, 60.0])
    k = np.array([0, 0, 1, 1, 0, 0, -1, -1, 0]) / radius
    station = np.arange(0.0, s[-1] + DS / 2, DS)
    kappa = np.interp(station, s, k)
    return station, kappa, cant * np.abs(kappa) * radius


def batch(n_runs, speeds, irregular, radius=300.0, seed=0):
    rng = np.random.default_rng(seed)
    params = {
        "fill_level": rng.uniform(0.2, 0.9, n_runs),
        "liquid_damping": rng.uniform(1e3, 1e4, n_runs),
    }
    bt = prepare_batch(
        track(radius),
        params,
        speed_kmh=np.linspace(*speeds, n_runs),
        irregularity=FRA4 if irregular else None,
        cant_roll=False,  # the paper's formulation: 1 input smooth, 2 irregular (the kernels')
    )
    expo = rng.uniform(1.0, 10.0, n_runs)
    expo[:3] = (3.0, 3.5, 4.0)  # an integer exponent and the typical ones
    return bt, expo


def run(bt, expo, plan, **kw):
    info = {}
    args = (bt.system, bt.disc, bt.x0, bt.excitation, expo, 1.0 / plan.layout.n_wheels)
    out = engine.stream(*args, plan.bin_of_step, plan.n_bins, info=info, **kw)
    return out, info


@numba_only
# the paper layout: a long track, tens of seconds (slow); the tank car the same code, shorter
@pytest.mark.parametrize("layout", [pytest.param("paper", marks=pytest.mark.slow), "tank-car"])
@pytest.mark.parametrize("irregular", [False, True], ids=["smooth", "irregular"])
def test_bins_equal_the_per_station_sums(layout, irregular):
    bt, expo = batch(70, (30.0, 140.0), irregular)  # 2 blocks, the second padded
    assert bt.system.n_inputs == (2 if irregular else 1)  # the general kernel / the fused one
    plan = SegmentPlan(bt.excitation.n_stations, DS, axle_layout(layout), 10.0)
    (bins, fmax, fmin), info = run(bt, expo, plan, backend="numba", power="local")
    assert info["damage_power"] == "local"
    # both ways taken: periods by the polynomial and by a power per station (the fast runs lift
    # a wheel; on irregular track most blocks switch to the per-station power, kernels_local)
    assert 0 < info["fallback"] < info["periods"] / (1 if irregular else 2), info
    (b_st, fx_st, fn_st), i_st = run(bt, expo, plan, backend="numba", power="station")
    assert i_st["damage_power"] == "station"
    (b_np, fx_np, fn_np), _ = run(bt, expo, plan, backend="numpy")
    np.testing.assert_array_equal(fmax, fx_st)  # the forces are untouched
    np.testing.assert_array_equal(fmin, fn_st)
    np.testing.assert_array_equal(fmax, fx_np)
    assert np.all((bins == 0) == (b_np == 0))
    np.testing.assert_allclose(bins, b_st, rtol=1e-12, atol=0)
    np.testing.assert_allclose(bins, b_np, rtol=1e-12, atol=0)
    # segment damage against numpy's ** on the same forces (engine.forces; those agree with
    # engine.history to ~1e-13, test_stream, which near lift-off is more than 1e-9 in F^n)
    z = engine.forces(bt.system, bt.disc, bt.x0, bt.excitation)
    W = bt.system.total_weight[:, None]
    for rail, F in enumerate((z, W - z)):
        ref = plan.segments_from_history(F, expo)
        seg = sum_into_targets(bins[:, rail], plan.bin_targets, plan.n_segments)
        np.testing.assert_allclose(seg, ref, rtol=1e-9, atol=1e-300)


@numba_only
def test_fallback_bins_are_exact_where_every_period_falls_back():
    """Speeds that lift a wheel on a tight curve: periods with F <= 0 cannot use the polynomial
    (their range includes 0); a single run with an exponent of 10 (small delta) on irregular
    track falls back in most periods."""
    bt, expo = batch(8, (120.0, 160.0), True, radius=150.0, seed=3)
    expo[:] = 9.7
    plan = SegmentPlan(bt.excitation.n_stations, DS, axle_layout("paper"), 10.0)
    (bins, *_), info = run(bt, expo, plan, backend="numba", power="local")
    (b_st, *_), _ = run(bt, expo, plan, backend="numba", power="station")
    assert info["fallback"] > info["periods"] / 2, info
    np.testing.assert_allclose(bins, b_st, rtol=1e-12, atol=0)


def test_power_option_is_checked():
    bt, expo = batch(3, (40.0, 60.0), False)
    plan = SegmentPlan(bt.excitation.n_stations, DS, axle_layout("paper"), 10.0)
    with pytest.raises(ValueError):
        run(bt, expo, plan, power="binomial")
    _, info = run(bt, expo, plan, backend="numpy")
    assert info == {"damage_power": "station"}


@numba_only
def test_dependency_hash_is_current():
    """kernels.py inlines lanes.py, llvm.py and constants.py, kernels_local.py those and kernels.py
    and localpoly.py, which numba's cache does not see: after changing one of them, set the
    module's DEPENDS to sources.digest(module.INLINES)."""
    from railslosh.engine import kernels, kernels_local, sources

    assert kernels.DEPENDS == sources.digest(kernels.INLINES)
    assert kernels_local.DEPENDS == kernels_local.depends()
