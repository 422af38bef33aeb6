"""Speed profiles at the user's edge: a constant profile is the constant-speed computation
(bit for bit, also in a batch that mixes constant and varying rows), the backends agree, bad
profiles get one clear ParameterError."""

from __future__ import annotations

import numpy as np
import pytest
from railslosh.damage.batch import damage_batch
from railslosh.damage.layout import axle_layout
from railslosh.errors import ParameterError
from railslosh.simulation import profile as sp
from railslosh.simulation.response import simulate
from railslosh.simulation.setup import prepare_batch
from railslosh.track.geometry import track_from_arrays

CARGOES = ("sloshing", "frozen", "damped")


@pytest.fixture(scope="module")
def trk():
    """Straight, clothoid with a cant ramp into R 300 m with 100 mm, out again: 240 m."""
    knots = [0.0, 20.0, 60.0, 140.0, 180.0, 240.0]
    kappa = [0.0, 0.0, 1 / 300, 1 / 300, 0.0, 0.0]
    cant = [0.0, 0.0, 0.1, 0.1, 0.0, 0.0]
    return track_from_arrays(knots, kappa, cant, ds=0.5, name="short-curve")


def accelerating(trk, v0=5.0, a=0.4):
    return np.sqrt(v0**2 + 2 * a * trk.station)


def same(a, b):
    """Bit-identical values (NaN where the other has NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


@pytest.mark.parametrize("cargo", CARGOES)
@pytest.mark.parametrize("layout", ["paper", "tank-car"])
def test_a_constant_profile_is_the_constant_speed_run_in_simulate(trk, cargo, layout):
    offsets = axle_layout(layout).offsets
    v = 13.0
    ref = simulate(trk, {}, speed_kmh=v * 3.6, cargo=cargo, wheel_offsets=offsets)
    got = simulate(trk, {}, speed_profile=np.full(trk.n_stations, v), cargo=cargo,
                   wheel_offsets=offsets)  # fmt: skip
    for name in ref.data_vars:
        assert same(got[name].values, ref[name].values), name
    assert got["running_time"].values == pytest.approx(trk.length / v, rel=1e-15)


@pytest.mark.parametrize("layout", ["paper", "tank-car"])
def test_a_mixed_batch_keeps_its_constant_rows_bit_identical(trk, layout):
    """damage_batch (the sloshing cargo and the frozen and damped references): the constant
    rows of a batch with a varying row equal the constant-speed batch bit for bit."""
    params = {"fill_level": np.array([0.4, 0.5, 0.7])}
    speeds = np.array([11.0, 0.0, 17.5])
    prof = np.repeat(speeds[:, None], trk.n_stations, axis=1)
    prof[1] = accelerating(trk)
    kw = dict(exponent=np.array([3.0, 3.5, 4.0]), layout=layout, lead_in=100.0)
    got = damage_batch(trk, params, speed_profile=prof, **kw)
    keep = [0, 2]
    ref = damage_batch(
        trk, {"fill_level": params["fill_level"][keep]}, speed_kmh=speeds[keep] * 3.6,
        exponent=kw["exponent"][keep], layout=layout, lead_in=100.0,
    )  # fmt: skip
    for name in ref.data_vars:
        assert same(got[name].values[keep], ref[name].values), name
    # the varying run: its mean speed, running time and peak
    assert got["speed_kmh"].values[1] == pytest.approx(
        trk.length / got["running_time"].values[1] * 3.6, rel=1e-12
    )
    assert got["peak_speed_kmh"].values[1] == pytest.approx(prof[1].max() * 3.6)
    assert "mean" in got["speed_kmh"].attrs["long_name"]
    assert np.isfinite(got["damage_total"].values[1]).all()


def test_constant_rows_of_a_profile_stream_like_speed_kmh(trk):
    """All rows constant: no varying run, the constant-speed computation itself."""
    prof = np.full((2, trk.n_stations), 12.0)
    prof[1] = 20.0
    got = damage_batch(trk, {}, speed_profile=prof, exponent=3.0)
    ref = damage_batch(trk, {}, speed_kmh=np.array([12.0, 20.0]) * 3.6, exponent=3.0)
    for name in ref.data_vars:
        assert same(got[name].values, ref[name].values), name


def test_numba_and_numpy_agree_at_variable_speed(trk):
    """Both backends of the profile engine, three runs with their own parameters and
    profiles (one from a stop, one braking), the tank-car layout's bins."""
    n = 3
    prof = np.empty((n, trk.n_stations))
    prof[0] = accelerating(trk, v0=0.0, a=0.5)
    prof[1] = np.sqrt(np.maximum(20.0**2 - 2 * 0.6 * trk.station, 4.0))
    prof[2] = 10.0 + 4.0 * np.sin(trk.station / 30.0) ** 2
    params = {"fill_level": np.array([0.3, 0.5, 0.8]), "liquid_damping": np.array([1e3, 3e3, 5e3])}
    lay = axle_layout("tank-car")
    from railslosh.damage.segments import SegmentPlan

    plan = SegmentPlan(trk.n_stations, trk.ds, lay, 10.0)
    for cargo in ("sloshing", "frozen"):
        bt = prepare_batch(trk, params, speed_profile=prof, cargo=cargo,
                           wheel_offsets=lay.offsets)  # fmt: skip
        out = {}
        for be in ("numpy", "numba"):
            out[be] = sp.stream_batch(
                bt, np.array([3.0, 3.3, 4.0]), 1.0 / lay.n_wheels, plan.bin_of_step,
                plan.n_bins, backend=be, targets=plan.bin_targets, n_out=plan.n_segments,
            )  # fmt: skip
        for a, b in zip(out["numpy"], out["numba"], strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)
        # the streaming formulation against the full history (another formulation)
        h = sp.time_history(bt)
        fr = h["force_right"]
        np.testing.assert_allclose(out["numba"][1][:, 0], np.nanmax(fr, axis=1), rtol=1e-10)
        np.testing.assert_allclose(out["numba"][2][:, 0], np.nanmin(fr, axis=1), rtol=1e-10)


def test_irregular_track_at_variable_speed(trk):
    """An FRA class 4 irregularity on the canted track (the channels lateral, cant_roll and
    irregularity_roll: 3 inputs): a constant profile is the constant-speed run, and the
    backends agree at variable speed."""
    from railslosh.damage.segments import SegmentPlan
    from railslosh.excitation import irregular

    lay = axle_layout("tank-car")
    spec = {"spectrum": "fra", "class": 4, "band": [3, 150], "seed": 7}
    rough = irregular.attach(trk, irregular.from_spectrum(trk, spec, offsets=lay.offsets))
    kw = dict(exponent=3.5, layout="tank-car", references=("frozen",))
    ref = damage_batch(rough, {}, speed_kmh=40.0, **kw)
    got = damage_batch(rough, {}, speed_profile=np.full(trk.n_stations, 40.0 / 3.6), **kw)
    for name in ref.data_vars:
        assert same(got[name].values, ref[name].values), name

    plan = SegmentPlan(trk.n_stations, trk.ds, lay, 10.0)
    prof = np.stack([accelerating(trk, v0=0.0, a=0.5), accelerating(trk, v0=8.0, a=0.2)])
    bt = prepare_batch(rough, {"fill_level": np.array([0.5, 0.7])}, speed_profile=prof,
                       wheel_offsets=lay.offsets)  # fmt: skip
    assert len(bt.profile.excitation.inputs) == 3
    out = [
        sp.stream_batch(
            bt,
            3.5,
            0.25,
            plan.bin_of_step,
            plan.n_bins,
            backend=be,
            targets=plan.bin_targets,
            n_out=plan.n_segments,
        )  # fmt: skip
        for be in ("numpy", "numba")
    ]
    for a, b in zip(*out, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)


def test_simulate_at_variable_speed_is_on_the_station_grid(trk):
    prof = accelerating(trk, v0=0.0, a=0.5)
    ds = simulate(trk, {}, speed_profile=prof)
    assert ds["force_right"].dims == ("station",)
    assert np.isfinite(ds["force_right"].values).all()
    np.testing.assert_array_equal(ds["speed"].values, prof)
    t = np.sum(2 * trk.ds / (prof[1:] + prof[:-1]))
    assert float(ds["running_time"]) == pytest.approx(t, rel=1e-12)
    # the lateral acceleration at the stations: v^2 kappa - g u / e (exact at the stations,
    # up to the interpolation between time samples, which is linear in s here only roughly)
    a = prof**2 * trk.curvature - 9.80665 * trk.cant / 1.49
    assert np.max(np.abs(ds["lateral_acceleration"].values - a)) < 0.01 * np.ptp(a)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        (dict(speed_kmh=50.0, speed_profile="ones"), "exactly one of speed_kmh"),
        (dict(), "exactly one of speed_kmh"),
        (dict(speed_profile="short"), "n_stations"),
        (dict(speed_profile="3d"), "n_stations"),
        (dict(speed_profile="negative"), ">= 0 m/s"),
        (dict(speed_profile="nan"), "finite"),
        (dict(speed_profile="still"), "two consecutive stations"),
        (dict(speed_profile="rows"), "rows but the parameters have 2 runs"),
    ],
)
def test_bad_profiles_are_refused(trk, kw, message):
    K = trk.n_stations
    make = {
        "ones": np.ones(K),
        "short": np.ones(K - 1),
        "3d": np.ones((1, 1, K)),
        "negative": np.r_[np.ones(K - 1), -1.0],
        "nan": np.r_[np.ones(K - 1), np.nan],
        "still": np.r_[0.0, 0.0, np.ones(K - 2)],
        "rows": np.ones((3, K)),
    }
    if "speed_profile" in kw:
        kw = {**kw, "speed_profile": make[kw["speed_profile"]]}
    params = {"fill_level": np.array([0.4, 0.6])} if message.startswith("rows") else {}
    for call in (
        lambda: simulate(trk, params, **kw),
        lambda: damage_batch(trk, params, exponent=3.0, **kw),
    ):
        with pytest.raises(ParameterError, match=message):
            call()


def test_a_varying_profile_needs_the_first_order_hold(trk):
    with pytest.raises(ParameterError, match="first-order hold"):
        simulate(trk, {}, speed_profile=accelerating(trk), hold="zoh")
    simulate(trk, {}, speed_profile=np.full(trk.n_stations, 10.0), hold="zoh")  # constant: fine


def test_the_kernel_carries_the_hash_of_what_it_inlines():
    from railslosh.engine import kernels_profile

    assert kernels_profile.DEPENDS == kernels_profile.depends()


@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])
def test_a_nearly_constant_profile_arrives_like_the_constant_run(cargo):
    """A track that starts inside a canted curve on a cant ramp: a run whose speed changes by
    1e-14 over the line (not a constant row: the profile engine) arrives through the lead-in
    at its v_0 (its state shifted to the profile's input at t = 0) and gives the constant-speed
    forces: one time step per station (n_steps = ceil(T v_max / ds (1 - 1e-12))), its samples
    on the stations to rounding.  At the ramp ends (30 m, 90 m) the constant-speed force is
    the mean of its two one-sided limits (psi' by the central difference), the profile's the
    limit of the interval the sample is in: those two stations differ by half the step."""
    knots = [0.0, 30.0, 90.0, 200.0]
    trk = track_from_arrays(knots, [1 / 400, 1 / 400, 0.0, 0.0], [0.05, 0.05, 0.0, 0.0], ds=0.5)
    v = 15.0
    prof = v * (1.0 + 1e-14 * trk.station / trk.length)
    assert not np.all(prof == prof[0])
    ref = simulate(trk, {}, speed_kmh=v * 3.6, cargo=cargo)
    got = simulate(trk, {}, speed_profile=prof, cargo=cargo)
    F, Fr = got["force_right"].values, ref["force_right"].values
    span = np.ptp(Fr)
    bt = prepare_batch(trk, {}, speed_profile=prof, cargo=cargo)
    assert bt.profile.grid.n_steps[0] == trk.n_stations - 1
    assert abs(F[0] - Fr[0]) < 1e-9 * span  # the start: the same physical state
    kinks = np.isin(trk.station, [30.0, 90.0])
    assert np.max(np.abs(F - Fr)[~kinks]) < 1e-9 * span
    assert np.max(np.abs(F - Fr)[kinks]) < 0.05 * span
