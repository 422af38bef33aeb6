"""The running-time calculation (railslosh.track.speed) against hand calculations:
braking into a lower limit, a higher limit after the train's length, a start from rest,
a stop, the caps, and a constant limit that is exactly the constant."""

from __future__ import annotations

import numpy as np
import pytest
from railslosh.errors import ParameterError
from railslosh.track.geometry import track_from_arrays
from railslosh.track.speed import (
    limit_steps,
    limits_on_grid,
    speed_profile,
    train_ceiling,
)

DS = 0.5
N = 8001  # 4 km
S = np.arange(N) * DS
A, B = 0.2, 0.4  # m/s^2


def grid(positions, limits):
    return (S, limits_on_grid(positions, limits, N, DS))


def test_constant_limit_without_phases_is_exactly_the_constant():
    v = speed_profile(grid([0.0], [22.0]), max_speed=30.0, acceleration=A, braking=B)
    assert v.shape == (1, N)
    assert np.all(v == 22.0)  # the same number, not a computation of it
    # several runs at once, each its own constant (factor x limit, or max_speed)
    v = speed_profile(
        grid([0.0], [20.0]),
        speed_factor=np.array([0.8, 1.0, 1.5]),
        max_speed=np.array([30.0, 30.0, 25.0]),
        acceleration=A,
        braking=B,
    )
    assert np.all(v[0] == 0.8 * 20.0) and np.all(v[1] == 20.0) and np.all(v[2] == 25.0)


def test_step_down_brakes_on_the_braking_curve():
    step = 2000.0
    v = speed_profile(grid([0.0, step], [25.0, 15.0]), max_speed=40.0, acceleration=A, braking=B)[0]
    expected = np.minimum(25.0, np.sqrt(15.0**2 + 2 * B * np.clip(step - S, 0, None)))
    expected[S >= step] = 15.0
    assert np.max(np.abs(v - expected)) < 1e-12 * 25.0
    # where the braking begins: v_high^2 = v_low^2 + 2 b (step - s)
    s_begin = step - (25.0**2 - 15.0**2) / (2 * B)
    assert np.all(v[S <= s_begin] == 25.0)
    assert v[int(step / DS)] == 15.0


@pytest.mark.parametrize("length", [0.0, 300.0, 500.0])
def test_step_up_after_the_train_length(length):
    step = 1000.0
    v = speed_profile(
        grid([0.0, step], [10.0, 20.0]),
        max_speed=40.0,
        acceleration=A,
        braking=B,
        train_length=length,
    )[0]
    go = step + length  # the rear passes the step
    expected = np.where(S <= go, 10.0, np.sqrt(10.0**2 + 2 * A * np.clip(S - go, 0, None)))
    expected = np.minimum(expected, 20.0)
    assert np.max(np.abs(v - expected)) < 1e-12 * 20.0
    assert np.all(v[S <= go] == 10.0)


def test_start_from_rest_at_a_stop_and_stop_at_the_end():
    lim = grid([0.0], [20.0])
    v = speed_profile(lim, max_speed=40.0, acceleration=A, braking=B, stops=[0.0, S[-1]])[0]
    up = np.sqrt(2 * A * S)
    down = np.sqrt(2 * B * (S[-1] - S))
    expected = np.minimum(np.minimum(up, down), 20.0)
    assert np.max(np.abs(v - expected)) < 1e-12 * 20.0
    assert v[0] == 0.0 and v[-1] == 0.0
    # stops not honoured: the constant, start at the ceiling
    v = speed_profile(
        lim, max_speed=40.0, acceleration=A, braking=B, stops=[0.0, S[-1]], honour_stops=False
    )[0]
    assert np.all(v == 20.0)
    # start_speed given: from that speed
    v = speed_profile(lim, max_speed=40.0, acceleration=A, braking=B, start_speed=5.0)[0]
    assert np.max(np.abs(v - np.minimum(np.sqrt(25.0 + 2 * A * S), 20.0))) < 1e-12 * 20.0


def test_an_intermediate_stop():
    stop = 2000.0
    v = speed_profile(grid([0.0], [20.0]), max_speed=40.0, acceleration=A, braking=B, stops=[stop])[
        0
    ]
    d = S - stop
    expected = np.where(d < 0, np.sqrt(2 * B * np.abs(d)), np.sqrt(2 * A * np.abs(d)))
    expected = np.minimum(expected, 20.0)
    assert np.max(np.abs(v - expected)) < 1e-12 * 20.0
    assert v[int(stop / DS)] == 0.0


def test_factor_and_max_speed_caps_and_the_fallback():
    lim = grid([0.0, 1000.0, 2000.0], [30.0, np.nan, 30.0])
    v = speed_profile(
        lim,
        speed_factor=np.array([0.5, 1.2]),
        max_speed=np.array([40.0, 33.0]),
        acceleration=A,
        braking=B,
        train_length=0.0,
    )
    assert np.all(v[0, S < 1000] == 15.0) and np.all(v[1, S < 1000] == 33.0)
    # unknown limit: the run's max_speed stands for it, times the factor (capped)
    mid = (S > 1000) & (S < 2000)
    assert np.all(v[0, mid] <= 20.0) and np.max(v[0, mid]) == 20.0
    assert np.all(v[1, mid] == 33.0)
    # a fallback limit of its own
    v = speed_profile(
        lim, max_speed=40.0, acceleration=A, braking=B, train_length=0.0, fallback_limit=10.0
    )
    assert np.min(v[0, mid]) == 10.0


def test_never_above_the_limit_between_stations():
    """A lower limit starting between two stations is in force at the station before it,
    so v^2 linear between stations stays under it."""
    step = 1000.2  # not on the grid
    lim = limits_on_grid([0.0, step], [25.0, 15.0], N, DS)
    assert lim[2000] == 15.0 and lim[1999] == 25.0  # station 1000.0 m: the interval holds it
    up = limits_on_grid([0.0, step], [15.0, 25.0], N, DS)
    assert up[2000] == 15.0 and up[2001] == 25.0


def test_profile_obeys_the_rates_and_the_ceiling():
    rng = np.random.default_rng(3)
    pos = np.concatenate(([0.0], np.sort(rng.uniform(10, 3900, 12))))
    lim = rng.uniform(10, 35, pos.size)
    lim[5] = np.nan  # a stretch without a limit: the run's max_speed stands for it
    f = rng.uniform(0.8, 1.05, 7)
    vmax = rng.uniform(20, 33, 7)
    a = rng.uniform(0.1, 0.3, 7)
    b = rng.uniform(0.3, 0.5, 7)
    trk = grid(pos, lim)
    stops = [0.0, 1500.0, S[-1]]
    v = speed_profile(trk, speed_factor=f, max_speed=vmax, acceleration=a, braking=b, stops=stops)
    ceiling = train_ceiling(trk[1], DS)
    assert np.isnan(ceiling).any()
    lim_run = np.where(np.isnan(ceiling)[None], vmax[:, None], ceiling[None])
    cap = np.minimum(f[:, None] * lim_run, vmax[:, None])
    cap[:, [0, 3000, N - 1]] = 0.0
    assert np.all(v <= cap * (1 + 1e-14))
    dw = np.diff(v * v, axis=1)
    assert np.all(dw <= 2 * a[:, None] * DS * (1 + 1e-9) + 1e-9)
    assert np.all(-dw <= 2 * b[:, None] * DS * (1 + 1e-9) + 1e-9)
    assert np.all(v[:, [0, 3000, N - 1]] == 0.0)
    # the same as the station-by-station recursion of a running-time calculator
    for i in range(7):
        w = cap[i] ** 2
        for k in range(1, N):
            w[k] = min(w[k], w[k - 1] + 2 * a[i] * DS)
        for k in range(N - 2, -1, -1):
            w[k] = min(w[k], w[k + 1] + 2 * b[i] * DS)
        assert np.max(np.abs(v[i] - np.sqrt(w))) < 1e-9


def test_a_track_with_limits_and_stops():
    t = track_from_arrays([0.0, 4000.0], [0.0, 0.0], name="t", ds=DS)
    with pytest.raises(ParameterError, match="no speed limits"):
        speed_profile(t, max_speed=30.0, acceleration=A, braking=B)
    lim = limits_on_grid([0.0], [20.0], t.n_stations, DS)
    import dataclasses

    t = dataclasses.replace(t, speed_limit=lim, stops=(0.0, 4000.0))
    v = speed_profile(t, max_speed=30.0, acceleration=A, braking=B)[0]
    assert v[0] == 0.0 and v[-1] == 0.0 and v.max() == 20.0
    assert limit_steps(lim, t.station) == [(0.0, 20.0)]


def test_bad_rates_are_refused():
    with pytest.raises(ParameterError, match="braking"):
        speed_profile(grid([0.0], [20.0]), max_speed=30.0, acceleration=A, braking=0.0)
    with pytest.raises(ParameterError, match="speed_factor"):
        speed_profile(
            grid([0.0], [20.0]), speed_factor=np.nan, max_speed=30.0, acceleration=A, braking=B
        )
