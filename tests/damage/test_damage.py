"""Power-law rail damage (eq. 9): hand-computable cases, brute force, streaming vs history."""

import numpy as np
import pytest
import xarray as xr
from railslosh.damage.batch import SegmentPlan, axle_layout, damage, damage_batch
from railslosh.engine.stream import sum_into_targets
from railslosh.errors import ParameterError
from railslosh.simulation.response import simulate

DS = 0.5


def synthetic(force_right, W=2.0e5):
    """A simulate-like Dataset carrying given right-side forces (one run)."""
    n = force_right.size
    return xr.Dataset(
        {
            "force_right": ("station", force_right),
            "force_left": ("station", W - force_right),
            "total_weight": W,
        },
        coords={"station": np.arange(n) * DS},
        attrs={"ds": DS},
    )


def curve_track():
    knots_s = [0, 150, 210, 500, 560, 700, 760, 1000, 1060, 1300]
    knots_k = [0, 0, 1 / 300, 1 / 300, 0, 0, -1 / 450, -1 / 450, 0, 0]
    station = np.arange(0, 1300 + DS / 2, DS)
    return station, np.interp(station, knots_s, knots_k)


@pytest.mark.parametrize("layout", ["paper", "tank-car"])
@pytest.mark.parametrize("n", [1.0, 3.0, 3.7, 4.0])
def test_constant_force_gives_unit_ratio_and_index(layout, n):
    station = np.arange(0, 800 + DS / 2, DS)
    res = simulate((station, np.zeros_like(station)), {}, speed_kmh=60, ds=DS)
    d = damage(res, exponent=n, layout=layout, cars=3)
    assert np.allclose(d["hot_spot_ratio"].values, 1.0, rtol=1e-12)
    assert np.allclose(d["damage_index"].values, 1.0, rtol=1e-12)


@pytest.mark.parametrize("layout", ["paper", "tank-car"])
@pytest.mark.parametrize("n", [3.0, 4.0])
def test_ten_percent_step_gives_1_1_to_the_n(layout, n):
    f0 = 1.0e5
    f = np.full(2001, f0)
    f[1000:] *= 1.1  # the step at station 500 m
    d = damage(synthetic(f), exponent=n, layout=layout, segment_length=10.0)
    prof = d["damage_profile"].sel(rail="right")
    start, end = d["segment_start"].values, d["segment_start"].values + 10.0
    before = prof.values[end < 500 - 10]
    after = prof.values[start > 500 + 10]
    assert np.allclose(after / before[0], 1.1**n, rtol=1e-12)
    assert np.allclose(before / before[0], 1.0, rtol=1e-12)
    assert float(d["hot_spot_ratio"].sel(rail="right")) == pytest.approx(1.1**n, rel=1e-12)
    if n == 4.0:
        assert 1.1**4 == pytest.approx(1.46, abs=0.005)  # the paper's example


def test_axle_aggregation_equals_brute_force():
    rng = np.random.default_rng(1)
    K = 1200
    f = 1e5 * (1 + 0.3 * rng.standard_normal(K).cumsum() / np.sqrt(K))
    lay = axle_layout("tank-car", cars=2, bogie_centre_spacing=12.4, axle_spacing=1.78)
    n = 3.3
    d = damage(synthetic(f), exponent=n, layout=lay, segment_length=5.0)
    # brute force: each rail station s_k, each wheel j at offset d_j: P = F(s_k - d_j) / 4
    shifts = [int(round(o / DS)) for o in lay.offsets]
    seg_steps = 10
    first = max(shifts)
    expected = []
    k = first
    while k + seg_steps - 1 <= K - 1 + min(shifts):
        total = 0.0
        for kk in range(k, k + seg_steps):
            for sh in shifts:
                total += (f[kk - sh] / 4) ** n
        expected.append(2 * total)
        k += seg_steps
    got = d["damage_profile"].sel(rail="right").values
    assert got.size == len(expected)
    assert np.allclose(got, expected, rtol=1e-12)
    assert float(d.attrs["valid_range_start"]) == pytest.approx(first * DS)


def test_streaming_bins_equal_brute_force_for_tank_car():
    plan = SegmentPlan(1000, DS, axle_layout("tank-car"), 10.0)
    rng = np.random.default_rng(2)
    G = rng.random((3, 2, 1000))
    bins = np.zeros((3, 2, plan.n_bins))
    for k in range(1000):
        b = plan.bin_of_step[k]
        if b >= 0:
            bins[:, :, b] += G[:, :, k]
    seg = sum_into_targets(bins, plan.bin_targets, plan.n_segments)
    ref = np.zeros_like(seg)
    for m in range(plan.n_segments):
        r0 = plan.rail_first + m * plan.steps_per_segment
        for r in range(r0, r0 + plan.steps_per_segment):
            for sh in plan.wheel_shift:
                ref[:, :, m] += G[:, :, r - sh]
    assert np.allclose(seg, ref, rtol=1e-13)


def test_fourth_power_ratio_is_third_to_the_four_thirds():
    station, kappa = curve_track()
    res = simulate((station, kappa), {}, speed_kmh=70, ds=DS)
    r3 = damage(res, exponent=3, layout="paper", segment_length=DS)["hot_spot_ratio"]
    r4 = damage(res, exponent=4, layout="paper", segment_length=DS)["hot_spot_ratio"]
    assert np.allclose(r4.values, r3.values ** (4 / 3), rtol=1e-10)
    fr = res["force_right"].values
    fr = fr[: (fr.size // 1) * 1]
    assert float(r4.sel(rail="right")) == pytest.approx((fr.max() / fr.min()) ** 4, rel=1e-10)
    r3s = damage(res, exponent=3, segment_length=10.0)["hot_spot_ratio"]
    r4s = damage(res, exponent=4, segment_length=10.0)["hot_spot_ratio"]
    assert np.allclose(r4s.values, r3s.values ** (4 / 3), rtol=0.05)


@pytest.mark.slow  # the full history of a real track, seconds per layout
@pytest.mark.parametrize("layout", ["paper", "tank-car"])
def test_streaming_equals_full_history(layout):
    station, kappa = curve_track()
    fills = np.array([0.35, 0.5, 0.85])
    speeds = np.array([35.0, 55.0, 70.0])
    expo = np.array([3.0, 3.45, 4.0])
    params = {"fill_level": fills, "liquid_damping": np.array([1000.0, 3000.0, 5000.0])}
    batch = damage_batch(
        (station, kappa), params, speed_kmh=speeds, exponent=expo, layout=layout, cars=2
    )
    res = simulate((station, kappa), params, speed_kmh=speeds, ds=DS)
    full = damage(res, exponent=expo, layout=layout, cars=2)
    for name in (
        "damage_profile",
        "hot_spot_ratio",
        "hot_spot_ratio_p99_p50",
        "damage_total",
        "damage_index",
        "peak_force",
        "min_force",
        "hot_spot_station",
    ):
        assert np.allclose(batch[name].values, full[name].values, rtol=1e-10, atol=0), name
    for backend in ("numpy",):
        other = damage_batch(
            (station, kappa),
            params,
            speed_kmh=speeds,
            exponent=expo,
            layout=layout,
            cars=2,
            backend=backend,
        )
        assert np.allclose(other["damage_total"].values, batch["damage_total"].values, rtol=1e-12)


def test_sloshing_effect_against_references():
    station, kappa = curve_track()
    d = damage_batch((station, kappa), {}, speed_kmh=70, exponent=4)
    res = {
        c: simulate((station, kappa), {}, speed_kmh=70, cargo=c, ds=DS)
        for c in ("sloshing", "frozen", "damped")
    }
    tot = {c: damage(r, exponent=4)["damage_total"].sel(rail="right") for c, r in res.items()}
    for ref in ("frozen", "damped"):
        expect = 100 * (float(tot["sloshing"]) / float(tot[ref]) - 1)
        assert float(d[f"sloshing_effect_{ref}"].sel(rail="right")) == pytest.approx(
            expect, rel=1e-9
        )
    # sloshing adds damage over the damped (dynamics-suppressed) reference
    assert float(d["sloshing_effect_damped"].sel(rail="right")) > 0


def test_bad_damage_inputs():
    station, kappa = curve_track()
    res = simulate((station, kappa), {}, speed_kmh=50, ds=DS)
    with pytest.raises(ParameterError, match="damage_exponent"):
        damage(res, exponent=12)
    with pytest.raises(ParameterError, match="multiple"):
        damage(res, exponent=3, segment_length=0.7)
    with pytest.raises(ParameterError, match="layout"):
        damage(res, exponent=3, layout="bogie")
    with pytest.raises(ParameterError, match="too short"):
        damage(res.isel(station=slice(0, 20)), exponent=3, layout="tank-car")
