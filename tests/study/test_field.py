"""Indices along the rail, hot spots, plan view and maps: numbers against SALib and closed forms."""

import json
import math
import warnings

import numpy as np
import pytest
import xarray as xr
from railslosh.errors import StudyError
from railslosh.study.analysis.geojson import RAIL_OFFSET, segments_geojson
from railslosh.study.analysis.hotspots import (
    hot_spot_stats,
    mean_top_shares,
    quantiles_over_runs,
    static_damage,
    top_hot_spots,
)
from railslosh.study.analysis.rail_field import along_rail
from railslosh.study.analysis.segment_indices import MIN_LOG_SD, ci_selection, field_indices
from railslosh.study.methods import estimators as est
from railslosh.study.report.maps import plot_along_track, plot_dominant_map, plot_map
from railslosh.track.geometry import track_from_arrays
from railslosh.track.planview import heading, plan_from_lonlat, plan_view, plan_view_dataset
from SALib.analyze import sobol as salib_sobol
from SALib.sample import sobol as salib_sample
from SALib.test_functions import Ishigami
from scipy.special import fresnel

TOL = 1e-12
NAMES = ["fill_level", "liquid_damping", "speed_kmh"]


def top_shares(D: np.ndarray, k: int) -> np.ndarray:
    """The dense reference of :func:`mean_top_shares`: per run and rail, each segment's share
    of the k largest places (last axis = segment).

    Segments above the k-th largest value get 1; the t segments equal to it share the
    remaining ``k - (number above)`` places equally; so every row sums to k."""
    n = D.shape[-1]
    if not 1 <= k <= n:
        raise ValueError(f"top {k} of {n} segments is not possible")
    vk = np.partition(D, n - k, axis=-1)[..., n - k : n - k + 1]  # the k-th largest value
    above = D > vk
    tied = D == vk
    left = k - above.sum(axis=-1, keepdims=True)
    return above + tied * (left / tied.sum(axis=-1, keepdims=True))


def salib(prob, y, seed, R=100, second=False):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return salib_sobol.analyze(
            prob, y, calc_second_order=second, num_resamples=R, conf_level=0.95, seed=seed
        )


def design(n=256, d=3, seed=3, bounds=None, second=False):
    prob = {
        "num_vars": d,
        "names": NAMES[:d] if d <= 3 else [f"x{i}" for i in range(d)],
        "bounds": bounds or [[0.0, 1.0]] * d,
    }
    return prob, salib_sample.sample(prob, n, calc_second_order=second, seed=seed)


def toy_runs(X, nseg=60, length=10.0, static=None):
    """runs.nc-like Dataset: ln damage = 20 + a_s x1 + b_s x2 (+ interaction) on the right,
    0.5 a_s x1 + x3 on the left; segment 7 of the left rail is constant."""
    start = 5.0 + length * np.arange(nseg)
    centre = start + length / 2
    a, b = np.sin(centre / 150.0)[None], np.cos(centre / 200.0)[None]
    right = 20 + a * X[:, [0]] + b * X[:, [1]] + 0.3 * X[:, [2]] * X[:, [0]]
    left = 20 + 0.5 * a * X[:, [0]] + X[:, [2]]
    left[:, 7] = 20.0
    dp = np.exp(np.stack([right, left], axis=1))
    runs = xr.Dataset(
        {"damage_profile": (("run", "rail", "segment"), dp)},
        coords={
            "run": np.arange(len(X)),
            "rail": ["right", "left"],
            "segment": np.arange(nseg),
            "segment_start": ("segment", start),
            "segment_centre": ("segment", centre),
        },
        attrs={"segment_length": length},
    )
    for i, name in enumerate(NAMES[: X.shape[1]]):
        runs[name] = ("run", X[:, i])
    if static is not None:  # as damage/batch stores it: damage_index = total / (static n_seg)
        runs["damage_total"] = (("run", "rail"), dp.sum(axis=-1))
        runs["damage_index"] = runs["damage_total"] / (static[:, None] * nseg)
    return runs


# ------------------------------------------------------------------- estimators vs SALib


@pytest.mark.parametrize("second", [False, True])
def test_estimators_equal_salib_on_many_outputs(second):
    prob, X = design(bounds=[[-np.pi, np.pi]] * 3, second=second)
    rng = np.random.default_rng(1)
    Y = np.column_stack(
        [
            Ishigami.evaluate(X),
            X[:, 0] ** 2 + rng.normal(size=len(X)),
            np.exp(X[:, 1]) + 0.3 * X[:, 2] * X[:, 0],
            rng.normal(size=len(X)),
            1e6 + 1e-3 * X[:, 1],
        ]
    )
    S1, ST = est.sobol_first_total(Y, 3, second)
    c1, cT = est.sobol_bootstrap(Y, 3, 100, 0.95, seed=11, calc_second_order=second)
    worst = 0.0
    for k in range(Y.shape[1]):
        ref = salib(prob, Y[:, k], 11, second=second)
        for mine, key in ((S1[k], "S1"), (ST[k], "ST"), (c1[k], "S1_conf"), (cT[k], "ST_conf")):
            worst = max(worst, np.max(np.abs(mine - ref[key])))
    assert worst < TOL


def test_ishigami_close_to_analytic_and_blocks_do_not_matter():
    prob, X = design(n=2048, bounds=[[-np.pi, np.pi]] * 3, seed=5)
    y = Ishigami.evaluate(X)
    S1, ST = est.sobol_first_total(y, 3)
    np.testing.assert_allclose(S1, [0.3139, 0.4424, 0.0], atol=0.03)
    np.testing.assert_allclose(ST, [0.5576, 0.4424, 0.2437], atol=0.03)
    Y = np.column_stack([y, y**2, np.cos(y)])
    big = est.sobol_bootstrap(Y, 3, 50, 0.9, seed=2)
    small = est.sobol_bootstrap(Y, 3, 50, 0.9, seed=2, max_elements=5000)  # many blocks
    np.testing.assert_allclose(small, big, rtol=0, atol=1e-13)


def test_resample_index_is_salibs_draw():
    # SALib given np.random.default_rng(seed) draws rng.integers(N, size=(N, R)): every
    # seed, 0 included, is reproducible
    for seed in (7, 0):
        np.testing.assert_array_equal(
            est.resample_index(64, 10, seed),
            np.random.default_rng(seed).integers(64, size=(64, 10)),
        )
    np.testing.assert_array_equal(est.resample_index(64, 10, None), est.resample_index(64, 10, 0))


def test_constant_output_gives_zero_and_is_flagged():
    _, X = design(n=64)
    Y = np.column_stack([np.full(len(X), 3.7), X[:, 0] + X[:, 1]])
    S1, ST = est.sobol_first_total(Y, 3)
    c1, cT = est.sobol_bootstrap(Y, 3, 20, seed=1)
    assert np.all(S1[0] == 0) and np.all(ST[0] == 0) and np.all(c1[0] == 0) and np.all(cT[0] == 0)
    assert est.sobol_pieces(Y, 3).degenerate.tolist() == [True, False]
    with pytest.raises(StudyError, match="NaN or infinite"):
        est.sobol_first_total(np.where(np.arange(len(X))[:, None] == 5, np.nan, Y), 3)
    with pytest.raises(StudyError, match="not a Saltelli/Sobol design"):
        est.sobol_first_total(Y[:-1], 3)


def test_one_pass_pieces_equal_the_separate_functions_in_any_layout():
    """first_total_pieces (columns or rows) = sobol_first_total + sobol_pieces; the
    aggregate from given pieces and rows = the aggregate from Y; to the last bit."""
    prob, X = design(n=128, d=3, seed=6)
    rng = np.random.default_rng(2)
    Y = np.column_stack([Ishigami.evaluate(X), X[:, 0] + rng.normal(size=len(X)), X @ [1, 2, 3]])
    Y = np.column_stack([Y, np.full(len(X), 2.5), 1e6 + 1e-9 * X[:, 1]] + [Y * k for k in range(9)])
    S1, ST = est.sobol_first_total(Y, 3)
    p = est.sobol_pieces(Y, 3)
    rows = est.rows_of(Y)
    np.testing.assert_array_equal(rows, Y.T)
    for layout in (est.first_total_pieces(Y, 3), est.first_total_pieces(rows, 3, transposed=True)):
        np.testing.assert_array_equal(layout[0], S1)
        np.testing.assert_array_equal(layout[1], ST)
        for mine, ref in zip(layout[2], p, strict=True):
            np.testing.assert_array_equal(mine, ref)
    r = est.resample_index(128, 30, 4)
    ref = est.aggregated_indices(Y, 3, index=r)
    for kw in ({"pieces": p}, {"pieces": p, "max_elements": 3000}):
        got = est.aggregated_indices(rows, 3, index=r, transposed=True, **kw)
        small = "max_elements" in kw  # other column blocks: the same numbers to rounding
        for key in ref:
            if small:
                np.testing.assert_allclose(got[key], ref[key], rtol=1e-12, atol=1e-15)
            else:
                np.testing.assert_array_equal(got[key], ref[key])
    assert est.zero_variance(Y).tolist() == p.degenerate.tolist()


# ------------------------------------------------------------------------- field indices


def test_field_indices_equal_salib_per_segment():
    prob, X = design()
    runs = toy_runs(X)
    f = field_indices(runs, prob, num_resamples=100, conf_level=0.95, seed=5)
    assert f["S1"].dims == ("rail", "segment", "parameter")
    for v in f.variables.values():
        assert "long_name" in v.attrs
    worst = 0.0
    for rail in ("right", "left"):
        for s in (0, 3, 17, 42, 59):
            y = np.log(runs["damage_profile"].sel(rail=rail).isel(segment=s).values)
            ref = salib(prob, y, 5)
            for key in ("S1", "ST", "S1_conf", "ST_conf"):
                worst = max(
                    worst, np.max(np.abs(f[key].sel(rail=rail).isel(segment=s).values - ref[key]))
                )
    assert worst < TOL
    # the constant segment: flagged, its indices masked (NaN), no weight in the aggregate
    z = f.sel(rail="left").isel(segment=7)
    assert bool(z["zero_variance"]) and bool(z["indices_masked"])
    assert np.all(np.isnan(z["S1"])) and np.all(np.isnan(z["ST_conf"]))
    assert float(z["log_damage_sd"]) == 0.0
    assert int(f["zero_variance"].sum()) == 1 and int(f["indices_masked"].sum()) == 1


def test_ci_subsample_is_deterministic_and_exact():
    prob, X = design(n=64)
    runs = toy_runs(X, nseg=30)
    full = field_indices(runs, prob, num_resamples=50, seed=9)
    sub = field_indices(runs, prob, num_resamples=50, seed=9, ci_segments=4)
    sel = ci_selection(30, 4)
    assert sel.tolist() == [0, 10, 19, 29]
    assert sub["ci_computed"].values.sum() == 4
    # the subset and the whole are different array operations: numpy may sum them in
    # another order (it does on AVX2 and AVX-512), so equal to a few units of rounding
    rtol = 32 * np.finfo(float).eps
    np.testing.assert_allclose(
        sub["S1_conf"].isel(segment=sel), full["S1_conf"].isel(segment=sel), rtol=rtol, atol=0
    )
    assert np.isnan(sub["ST_conf"].isel(segment=1)).all()
    # always all segments
    np.testing.assert_allclose(sub["S1_agg_conf"], full["S1_agg_conf"], rtol=rtol, atol=0)
    # deterministic: the same call twice is the same computation, bit for bit
    again = field_indices(runs, prob, num_resamples=50, seed=9, ci_segments=4)
    np.testing.assert_array_equal(again["S1_conf"], sub["S1_conf"])


def test_aggregated_index_closed_form_and_analytic_value():
    """Y_s = a_s x1 + b_s x2, x ~ U(0, 1): S1_1,s = a_s^2 / (a_s^2 + b_s^2), and the
    aggregate is sum a_s^2 / sum (a_s^2 + b_s^2) (additive: ST = S1, x3 inert)."""
    prob, X = design(n=1024, seed=4)
    nseg = 25
    a = np.linspace(0.2, 2.0, nseg)
    b = np.linspace(1.5, 0.1, nseg)
    Y = X[:, [0]] * a + X[:, [1]] * b
    dp = np.exp(np.stack([Y, 2 * Y], axis=1))
    runs = toy_runs(X, nseg=nseg).assign(damage_profile=(("run", "rail", "segment"), dp))
    f = field_indices(runs, prob, num_resamples=60, seed=3)
    # 1. the stored aggregate is the closed form sum_s V_s S_s / sum_s V_s, with V_s the
    #    estimators' variance of the A and B runs and S_s SALib's per-segment index
    step = prob["num_vars"] + 2
    V = np.array([np.var(np.r_[Y[0::step, s], Y[step - 1 :: step, s]]) for s in range(nseg)])
    ref = [salib(prob, Y[:, s], 3) for s in range(nseg)]
    for key in ("S1", "ST"):
        S = np.array([r[key] for r in ref])
        closed = (V[:, None] * S).sum(axis=0) / V.sum()
        np.testing.assert_allclose(f[f"{key}_agg"].sel(rail="right"), closed, rtol=0, atol=TOL)
        np.testing.assert_allclose(f[f"{key}_agg"].sel(rail="left"), closed, rtol=0, atol=TOL)
    np.testing.assert_allclose(f["log_damage_variance"].sel(rail="right"), V, rtol=1e-12)
    # 2. close to the analytic value
    exact = np.array([np.sum(a**2), np.sum(b**2), 0.0]) / np.sum(a**2 + b**2)
    np.testing.assert_allclose(f["S1_agg"].sel(rail="right"), exact, atol=0.02)
    np.testing.assert_allclose(f["ST_agg"].sel(rail="right"), exact, atol=0.02)
    # 3. its bootstrap: the same closed form on every resample of SALib's draw
    r = est.resample_index(1024, 60, 3)
    A, B, AB = est.split(Y, 3)
    mu = Y.mean(axis=0)
    reps = []
    for k in range(r.shape[1]):
        Ak, Bk, ABk = A[r[:, k]], B[r[:, k]], AB[:, r[:, k]]
        num = np.mean((Bk - mu)[None] * (ABk - Ak[None]), axis=1).sum(axis=1)
        reps.append(num / np.var(np.r_[Ak, Bk], axis=0).sum())
    half = 1.959963984540054 * np.std(reps, axis=0, ddof=1)
    np.testing.assert_allclose(f["S1_agg_conf"].sel(rail="right"), half, rtol=1e-9, atol=1e-14)


def test_failed_runs_are_refused_with_a_clear_message():
    prob, X = design(n=64)
    runs = toy_runs(X, nseg=10)
    dp = runs["damage_profile"].values.copy()
    dp[5, 0, 3] = np.nan
    dp[9, 1, :] = 0.0
    runs["damage_profile"] = (("run", "rail", "segment"), dp)
    runs["failure"] = ("run", np.where(np.arange(len(X)) == 5, "unstable system", ""))
    with pytest.raises(StudyError, match=r"2 of 320 runs .*unstable system.*fill_level"):
        field_indices(runs, prob, seed=1)
    with pytest.raises(StudyError):
        hot_spot_stats(runs, static=1.0)


# ------------------------------------------------------------------------------ hot spots


def test_hot_spot_probabilities_ties_quantiles_and_static():
    rng = np.random.default_rng(0)
    n_run, n_seg = 400, 150
    D = np.round(rng.uniform(1, 4, size=(n_run, 2, n_seg)))  # many ties
    D[:10] = 2.0  # whole-profile ties: every segment gets 1/n_seg
    static = rng.uniform(0.5, 1.5, n_run)
    prob, X = design(n=128)
    runs = toy_runs(X[:n_run], nseg=n_seg, static=static)
    runs["damage_profile"] = (("run", "rail", "segment"), D)
    runs["damage_total"] = (("run", "rail"), D.sum(axis=-1))
    runs["damage_index"] = runs["damage_total"] / (static[:, None] * n_seg)
    np.testing.assert_allclose(
        static_damage(runs), np.broadcast_to(static[:, None], (n_run, 2)), rtol=1e-14
    )
    h = hot_spot_stats(runs, threshold=3.0)
    np.testing.assert_allclose(h["p_hot_spot"].sum("segment"), 1.0, rtol=0, atol=1e-12)
    k = math.ceil(0.01 * n_seg)
    assert h.attrs["top_k"] == k == 2
    np.testing.assert_allclose(h["p_top"].sum("segment"), k, rtol=0, atol=1e-12)
    rel = D / static[:, None, None]
    np.testing.assert_allclose(
        h["relative_damage_quantile"], np.quantile(rel, [0.05, 0.5, 0.95], axis=0), rtol=1e-15
    )
    np.testing.assert_allclose(h["relative_damage_mean"], rel.mean(axis=0), rtol=1e-14)
    np.testing.assert_allclose(h["p_exceed"], (rel > 3.0).mean(axis=0))
    # the shares by hand: run 0, right rail
    row = D[0, 0]
    tied = row == row.max()
    np.testing.assert_allclose(top_shares(D[:1, :1], 1)[0, 0], tied / tied.sum())
    assert top_shares(np.array([[3.0, 5.0, 5.0, 5.0, 1.0]]), 2).tolist() == [
        [0, 2 / 3, 2 / 3, 2 / 3, 0]
    ]
    # scalar and (run, rail) static give the same relative damage
    h2 = hot_spot_stats(runs, static=np.broadcast_to(static[:, None], (n_run, 2)))
    np.testing.assert_allclose(h2["relative_damage_mean"], h["relative_damage_mean"], rtol=1e-14)


def test_top_hot_spots_table_and_dominant_parameter():
    prob, X = design(n=64)
    runs = toy_runs(X, nseg=40)
    f = field_indices(runs, prob, num_resamples=20, seed=2)
    h = hot_spot_stats(runs, static=np.exp(20.0), field=f)
    dom = h["dominant_parameter"].sel(rail="right").values
    expect = np.array(NAMES)[f["ST"].sel(rail="right").argmax(dim="parameter").values]
    assert (dom == expect).all()
    assert h["dominant_parameter"].sel(rail="left").values[7] == ""  # constant segment
    t = top_hot_spots(h, "right", k=5)
    assert len(t) == 5 and (np.diff(t["p_hot_spot"]) <= 0).all()
    best = int(np.argmax(h["p_hot_spot"].sel(rail="right").values))
    assert t["segment"][0] == best and t["station"][0] == h["segment_centre"].values[best]
    assert {
        "relative_damage_p05",
        "relative_damage_p50",
        "relative_damage_p95",
        "dominant_parameter",
    } <= set(t.columns)


def test_quantiles_over_runs_are_numpys_to_the_last_bit():
    rng = np.random.default_rng(8)
    levels = [0.0, 1e-9, 0.05, 0.25, 1 / 3, 0.5, 0.5 + 1e-12, 2 / 3, 0.95, 0.999999, 1.0]
    for n in (1, 2, 3, 7, 100, 1001, 20000):
        x = rng.lognormal(size=(n, 2, 5))
        x[:, 1] = np.round(x[:, 1] * 3) / 3 + 0.1  # many ties
        x[:, 0, 4] = 2.0  # a constant column
        for q in (levels, [0.05, 0.5, 0.95], rng.random(4), [1.0, 0.0]):
            np.testing.assert_array_equal(quantiles_over_runs(x, q), np.quantile(x, q, axis=0))


def test_mean_top_shares_equal_the_dense_mean_to_the_last_bit():
    rng = np.random.default_rng(9)
    for n_run, n_seg, levels in ((50, 12, 3), (300, 40, 6), (64, 7, 1), (200, 30, 0)):
        D = rng.normal(size=(n_run, 2, n_seg))
        if levels:
            D = np.round(rng.uniform(0, levels, (n_run, 2, n_seg)))  # ties everywhere
        D[3, 1, :] = D[3, 1, 0]  # a whole profile tied
        for k in sorted({1, 2, 5, n_seg}):
            ref = top_shares(D, k).mean(axis=0)
            np.testing.assert_array_equal(mean_top_shares(D, k), ref)
            np.testing.assert_array_equal(
                mean_top_shares(D.astype(np.float32), k),
                top_shares(D.astype(np.float32).astype(float), k).mean(0),
            )
    with pytest.raises(StudyError, match="not possible"):
        mean_top_shares(D, n_seg + 1)


def _small_study(n=64, nseg=14, seed=7):
    """A study's runs.nc, samples.nc and track for along_rail(): float32 damage profile with
    ties (for the hot spots), static damage from damage_total / damage_index."""
    prob, X = design(n=n, d=3, seed=seed)
    rng = np.random.default_rng(seed)
    runs = toy_runs(X, nseg=nseg)
    dp = runs["damage_profile"].values * np.exp(rng.normal(0, 0.2, (len(X), 2, nseg)))
    dp[::5, 0, 4] = dp[::5, 0, 9] = dp[::5, 0].max(axis=-1)  # tied hot spots
    dp = dp.astype(np.float32)
    runs["damage_profile"] = (("run", "rail", "segment"), dp)
    static = np.exp(19.5 + 0.1 * X[:, 0])
    runs["damage_total"] = (("run", "rail"), dp.astype(float).sum(axis=-1))
    runs["damage_index"] = runs["damage_total"] / (static[:, None] * nseg)
    samples = xr.Dataset(
        attrs={"sampling_method": "sobol", "second_order": 0, "problem": json.dumps(prob)}
    )
    track = track_from_arrays([0, 60, 100, 160], [0, 0, 1 / 300, 1 / 300], ds=0.5, name="toy")
    return prob, runs, samples, track


def test_spatial_equals_a_straightforward_reference():
    """along_rail() against SALib column by column, the closed-form aggregate and the dense
    hot-spot statistics (NumPy's quantile, top_shares' mean) on a small study."""
    prob, runs, samples, track = _small_study()
    R, seed, conf, thr = 40, 3, 0.9, 1.1
    analysis = {"convergence_resamples": R, "conf_level": conf, "seed": seed}
    out = along_rail(runs, samples, track, analysis=analysis, threshold=thr, ci_segments=5)
    assert out.attrs["refused"] == ""
    D = runs["damage_profile"].values.astype(float)
    rel = D / static_damage(runs)[:, :, None]
    Y = np.log(rel)
    n_run, _, nseg = D.shape
    sel = ci_selection(nseg, 5)
    np.testing.assert_array_equal(out["ci_computed"], np.isin(np.arange(nseg), sel))
    step = prob["num_vars"] + 2
    for i, rail in enumerate(("right", "left")):
        o = out.sel(rail=rail)
        V, S = np.zeros(nseg), {"S1": [], "ST": []}
        for s in range(nseg):
            ref = salib(prob, Y[:, i, s], seed, R=R)
            ref_conf = salib_sobol.analyze(
                prob,
                Y[:, i, s],
                calc_second_order=False,
                num_resamples=R,
                conf_level=conf,
                seed=seed,
            )
            for key in ("S1", "ST"):
                np.testing.assert_allclose(o[key].isel(segment=s), ref[key], rtol=0, atol=TOL)
                S[key].append(ref[key])
                conf_s = o[f"{key}_conf"].isel(segment=s).values
                if s in sel:
                    np.testing.assert_allclose(conf_s, ref_conf[f"{key}_conf"], rtol=0, atol=TOL)
                else:
                    assert np.isnan(conf_s).all()
            V[s] = np.var(np.r_[Y[0::step, i, s], Y[step - 1 :: step, i, s]])
        np.testing.assert_allclose(o["log_damage_variance"], V, rtol=1e-12)
        for key in ("S1", "ST"):
            closed = (V[:, None] * np.array(S[key])).sum(axis=0) / V.sum()
            np.testing.assert_allclose(o[f"{key}_agg"], closed, rtol=0, atol=TOL)
        dominant = np.array(prob["names"])[o["ST"].values.argmax(axis=-1)]
        assert o["dominant_parameter"].values.tolist() == dominant.tolist()
    np.testing.assert_array_equal(out["log_damage_mean"], Y.mean(axis=0))
    np.testing.assert_array_equal(out["relative_damage_mean"], rel.mean(axis=0))
    np.testing.assert_array_equal(
        out["relative_damage_quantile"], np.quantile(rel, [0.05, 0.5, 0.95], axis=0)
    )
    np.testing.assert_array_equal(out["p_hot_spot"], top_shares(D, 1).mean(axis=0))
    np.testing.assert_array_equal(out["p_top"], top_shares(D, math.ceil(0.01 * nseg)).mean(0))
    np.testing.assert_array_equal(out["p_exceed"], (rel > thr).mean(axis=0))
    assert 0 < float(out["p_hot_spot"].max()) < 1  # the tied hot spots share
    # the hot spots from the given relative damage = the hot spots computed from static
    h = hot_spot_stats(runs, threshold=thr)
    h_rel = hot_spot_stats(runs, threshold=thr, relative=rel)
    xr.testing.assert_identical(h, h_rel)
    with pytest.raises(StudyError, match="relative must be finite"):
        hot_spot_stats(runs, relative=np.where(rel > 2, np.nan, rel))


# ----------------------------------------------------------------------------- plan view


def test_plan_view_circle_closes_and_turns_left():
    R = 250.0
    s = np.linspace(0, 2 * np.pi * R, 9)
    x, y = plan_view(s, np.full_like(s, 1 / R))
    assert np.hypot(x[-1], y[-1]) < 1e-6 * R
    np.testing.assert_allclose(np.hypot(x, y - R), R, rtol=1e-12)  # centre (0, R): left
    xr_, yr_ = plan_view(s, np.full_like(s, -1 / R))
    np.testing.assert_allclose(yr_, -y, atol=1e-9)
    np.testing.assert_allclose(heading(s, np.full_like(s, 1 / R))[-1], 2 * np.pi, rtol=1e-14)


def test_plan_view_clothoid_is_fresnel_and_matches_track_geometry():
    R, L = 300.0, 180.0
    A2 = R * L  # kappa = s / A^2
    s = np.array([0.0, 40.0, 95.0, L])  # piecewise-linear kappa: exact with few knots
    x, y = plan_view(s, s / A2)
    a = np.sqrt(np.pi * A2)
    S, C = fresnel(s / a)
    np.testing.assert_allclose(x, a * C, rtol=0, atol=1e-9)
    np.testing.assert_allclose(y, a * S, rtol=0, atol=1e-9)
    # a circular arc: the Track's arc-chord plan view is exact too, and agrees
    tr = track_from_arrays([0, 600], [1 / 500, 1 / 500], ds=0.5)
    px, py = plan_view(tr.station, tr.curvature)
    assert np.max(np.hypot(px - tr.x, py - tr.y)) < 1e-9
    # with curvature steps the Track replaces each one-ds ramp by an arc (not exact):
    # the two agree to its O(ds^2 |dkappa|) error only
    tr = track_from_arrays(
        [0, 100, 100, 400, 400, 600], [0, 0, 1 / 500, 1 / 500, -1 / 800, -1 / 800], ds=0.5
    )
    px, py = plan_view(tr.station, tr.curvature)
    assert np.max(np.hypot(px - tr.x, py - tr.y)) < 1e-4


# ---------------------------------------------------------------------------- maps


def _distance_to_polyline(p, x, y):
    """Shortest distance from each point p (n, 2) to the polyline (x, y)."""
    a = np.column_stack((x[:-1], y[:-1]))
    d = np.column_stack((np.diff(x), np.diff(y)))
    out = []
    for q in p:
        t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
        out.append(np.min(np.hypot(*(a + t[:, None] * d - q).T)))
    return np.array(out)


def _plan():
    st = np.linspace(0, 620, 1241)
    kap = np.interp(st, [0, 100, 200, 400, 500, 620], [0, 0, 1 / 300, 1 / 300, 0, 0])
    return st, kap, plan_view_dataset(st, kap)


def _shape(feature):
    from shapely.geometry import shape

    return shape(feature["geometry"])


def test_geojson_lines_follow_the_plan_and_carry_the_statistics(tmp_path):
    prob, X = design(n=32)
    st, kap, plan = _plan()
    runs = toy_runs(X, nseg=60)
    f = field_indices(runs, prob, num_resamples=20, seed=2, plan=plan)
    h = hot_spot_stats(runs, static=np.exp(20.0), field=f, threshold=2.0)
    path = tmp_path / "segments.geojson"
    # a local plan has no place on the Earth: no GeoJSON without a georeference
    with pytest.raises(StudyError, match="origin"):
        segments_geojson(h, f, plan)
    origin = {"lon": 9.3767, "lat": 47.4245, "bearing_deg": 30.0}
    fc = segments_geojson(h, f, plan, path=path, origin=origin)
    assert json.loads(path.read_text()) == fc
    assert "crs" not in fc and len(fc["features"]) == 120  # RFC 7946: WGS84 lon/lat
    # read back with geopandas and turned into the plan's frame: the tmerc plane of the
    # origin, rotated by the bearing (x = E sin b + N cos b, y = -E cos b + N sin b)
    import geopandas as gpd

    gdf = gpd.read_file(path)
    assert gdf.crs.to_epsg() == 4326 and len(gdf) == 120
    tm = f"+proj=tmerc +lat_0={origin['lat']} +lon_0={origin['lon']} +k=1 +ellps=WGS84 +units=m"
    b = np.radians(origin["bearing_deg"])

    def local(geom):
        c = np.asarray(gpd.GeoSeries([geom], crs=4326).to_crs(tm).iloc[0].coords)
        E, N = c[:, 0], c[:, 1]
        return np.c_[E * np.sin(b) + N * np.cos(b), -E * np.cos(b) + N * np.sin(b)]

    x, y = plan["x"].values, plan["y"].values
    centre = segments_geojson(h, f, plan, rail_offset=0.0, origin=origin)
    for k, (feat0, feat) in enumerate(zip(centre["features"], fc["features"], strict=True)):
        p0 = local(_shape(feat0))
        p = local(gdf.geometry.iloc[k])
        assert feat["properties"]["segment"] == gdf["segment"].iloc[k]
        assert np.max(_distance_to_polyline(p0, x, y)) < 2e-3  # 8 decimals of a degree: ~1 mm
        dist = _distance_to_polyline(p, x, y)
        np.testing.assert_allclose(dist, RAIL_OFFSET, atol=3e-3)
        # right rail on the right of the running direction: cross(tangent, offset) < 0
        t = np.diff(p0, axis=0)[0]
        o = p[0] - p0[0]
        side = np.sign(t[0] * o[1] - t[1] * o[0])
        assert side == (-1 if feat["properties"]["rail"] == "right" else 1)
        pr = feat["properties"]
        hs = h.sel(rail=pr["rail"]).isel(segment=pr["segment"])
        fs = f.sel(rail=pr["rail"]).isel(segment=pr["segment"])
        assert [pr["station_start"], pr["station_end"]] == [
            float(hs["segment_start"]),
            float(hs["segment_end"]),
        ]
        assert pr["p_hot_spot"] == float(hs["p_hot_spot"]) and pr["p_exceed"] == float(
            hs["p_exceed"]
        )
        assert pr["relative_damage_p95"] == float(hs["relative_damage_quantile"].sel(quantile=0.95))
        assert pr["dominant_parameter"] == str(hs["dominant_parameter"].values)
        # GeoJSON has no NaN: a masked index is null
        assert [pr[f"ST_{n}"] for n in NAMES] == [
            None if np.isnan(v) else v for v in fs["ST"].values.tolist()
        ]
        assert pr["indices_masked"] == bool(fs["indices_masked"])
    # endpoints at the segment ends: arc length of each centreline feature = 10 m
    p = local(_shape(centre["features"][30]))
    assert abs(np.sum(np.hypot(*np.diff(p, axis=0).T)) - 10.0) < 5e-3


def test_geojson_lonlat_has_no_crs_and_offsets_in_metres():
    from railslosh.track.polyline import project_lonlat

    t = np.linspace(0, 1.2, 200)
    lon, lat = 15.6 + 0.01 * np.sin(t), 48.2 + 0.006 * (1 - np.cos(t))
    plan = plan_from_lonlat(lon, lat)
    prob, X = design(n=16)
    nseg = int((plan["station"].values[-1] - 5.0) // 10)
    runs = toy_runs(X, nseg=nseg, length=10.0)
    h = hot_spot_stats(runs, static=np.exp(20.0), plan=plan)
    fc = segments_geojson(h, None, plan)
    assert "crs" not in fc
    c = np.array(fc["features"][5]["geometry"]["coordinates"])
    c0 = np.array(
        segments_geojson(h, None, plan, rail_offset=0)["features"][5]["geometry"]["coordinates"]
    )
    both = project_lonlat(np.r_[c[:, 0], c0[:, 0], lon], np.r_[c[:, 1], c0[:, 1], lat])
    n = len(c)
    d = np.hypot(both[0][:n] - both[0][n : 2 * n], both[1][:n] - both[1][n : 2 * n])
    np.testing.assert_allclose(d, RAIL_OFFSET, atol=0.01)


def test_figures_are_written(tmp_path):
    prob, X = design(n=16)
    st, kap, plan = _plan()
    runs = toy_runs(X, nseg=60)
    f = field_indices(runs, prob, num_resamples=10, seed=1)
    h = hot_spot_stats(runs, static=np.exp(20.0), field=f)
    out = [
        *plot_map(h, plan, "relative_damage_p95", tmp_path / "m.png"),
        *plot_dominant_map(h, plan, tmp_path / "d.png", rail="left"),
        *plot_along_track(h, f, tmp_path / "a.png", station=st, curvature=kap),
    ]
    assert sorted(p.suffix for p in out) == [".png"] * 3 + [".svg"] * 3
    assert all(p.stat().st_size > 1000 for p in out)


# ------------------------------------------------------------------ where indices mean something
def test_indices_masked_where_the_output_hardly_varies():
    """A near-constant stretch (ln damage = 20 + 1e-4 x1 + 1e-4 x1 x2 on segments 20-29:
    sd ~ 3e-5, well below MIN_LOG_SD) is masked: NaN indices, the flag, its sd; elsewhere the
    indices are those computed without the mask (min_log_sd = 0), and the sd is the
    estimators' variance's square root."""
    prob, X = design(n=256)
    runs = toy_runs(X, nseg=40)
    dp = runs["damage_profile"].values.copy()
    flat = 20 + 1e-4 * X[:, [0]] + 1e-4 * X[:, [0]] * X[:, [1]]
    dp[:, 0, 20:30] = np.exp(flat)
    runs = runs.assign(damage_profile=(("run", "rail", "segment"), dp))
    f = field_indices(runs, prob, num_resamples=30, seed=2)
    raw = field_indices(runs, prob, num_resamples=30, seed=2, min_log_sd=0.0)
    m = f["indices_masked"].sel(rail="right").values
    assert m[20:30].all() and not m[:20].any() and not m[30:].any()
    assert not f["indices_masked"].sel(rail="left").values[np.arange(40) != 7].any()
    assert np.isnan(f["ST"].sel(rail="right").isel(segment=slice(20, 30))).all()
    assert np.isnan(f["S1_conf"].sel(rail="right").isel(segment=slice(20, 30))).all()
    keep = ~f["indices_masked"]
    for key in ("S1", "ST", "S1_conf", "ST_conf"):
        np.testing.assert_array_equal(f[key].where(keep), raw[key].where(keep))
    # the raw indices of the flat stretch are what the mask hides: a finite estimate
    assert np.isfinite(raw["ST"].sel(rail="right").isel(segment=slice(20, 30))).all()
    sd = f["log_damage_sd"].sel(rail="right").values
    np.testing.assert_allclose(sd**2, f["log_damage_variance"].sel(rail="right"), rtol=1e-12)
    y = flat[:, 0]
    step = prob["num_vars"] + 2
    ab = np.r_[y[0::step], y[step - 1 :: step]]
    np.testing.assert_allclose(sd[25], np.std(ab), rtol=1e-6)
    assert sd[25] < 1e-3 < MIN_LOG_SD < np.min(sd[np.r_[0:20, 30:40]])
    # the aggregate does not change: it weights each segment by its variance anyway
    np.testing.assert_array_equal(f["ST_agg"], raw["ST_agg"])
    with pytest.raises(StudyError, match="min_log_sd"):
        field_indices(runs, prob, num_resamples=30, seed=2, min_log_sd=float("nan"))
