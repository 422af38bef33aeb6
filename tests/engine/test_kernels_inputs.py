"""The compiled kernel for several inputs and signals (track irregularities): every shape with
2 or 4 states, 1 to 3 inputs and 2 to 6 signals runs compiled, bit-identical to the numpy
fallback, and agrees with the reference path (engine.history)."""

import dataclasses

import numpy as np
import pytest
from railslosh import dynamics
from railslosh.engine import backend as engine_backend
from railslosh.engine import stream as engine
from railslosh.engine.history import history
from railslosh.excitation import Excitation
from railslosh.simulation.setup import prepare_batch

pytestmark = pytest.mark.skipif(not engine_backend.numba_available(), reason="numba not installed")
DS = 0.5


def curve_track(radius, cant):
    """straight - clothoid - arc - clothoid - reverse arc - straight, canted in the arcs."""
    s = np.cumsum([0, 60, 40, 120, 40, 40, 120, 40, 60.0])
    k = np.array([0, 0, 1, 1, 0, 0, -1, -1, 0]) / radius
    station = np.arange(0.0, s[-1] + DS / 2, DS)
    kappa = np.interp(station, s, k)
    return station, kappa, cant * np.abs(kappa) * radius


def with_inputs(bt, m, nsig, seed):
    """The batch's car with m inputs and nsig signals: input 0 keeps its columns of B, Dz, E
    (the lateral acceleration), inputs 1, 2 get perturbed copies; signals 0, 1 are curvature
    and cant, the others smooth irregularities of ~1e-3; all gains but (0, 0), (0, 1) random.
    Returns (system, disc, x0, excitation)."""
    rng = np.random.default_rng(seed)
    s, n = bt.system, bt.system.n_runs

    def more(a):
        cols = [a[..., :1]] + [
            a[..., :1]
            * rng.uniform(0.2, 0.6, (n, 1, 1))
            * (1.0 + 0.1 * rng.standard_normal(a[..., :1].shape))
            for _ in range(1, m)
        ]
        return np.concatenate(cols, axis=-1)

    system = dataclasses.replace(s, B=more(s.B), Dz=more(s.Dz), E=more(s.E))
    station = bt.track.station
    extra = [
        sum(
            1e-3
            * rng.uniform(0.3, 1.0)
            * np.sin(2 * np.pi * station / rng.uniform(15, 150) + rng.uniform(0, 2 * np.pi))
            for _ in range(3)
        )
        for _ in range(nsig - 2)
    ]
    signals = np.ascontiguousarray(np.stack([*bt.excitation.signals, *extra]))
    v2, ge = bt.excitation.gains[:, 0, 0], bt.excitation.gains[:, 0, 1]
    base = np.stack([v2, ge] + [0.3 * v2] * (nsig - 2), axis=1)  # (N, nsig)
    gains = base[:, None, :] * rng.uniform(-1.0, 1.0, (n, m, nsig))
    gains[:, 0, :2] = bt.excitation.gains[:, 0, :]
    exc = Excitation(
        tuple(f"input{j}" for j in range(m)),
        tuple(f"signal{c}" for c in range(nsig)),
        signals,
        gains,
    )
    disc = dynamics.discretise(system, bt.disc.dt, bt.disc.hold)
    return system, disc, dynamics.equilibrium(system, exc.at(0)), exc


def batch(cargo, n_runs, speeds, radius, cant, seed=0):
    rng = np.random.default_rng(seed)
    params = {
        "fill_level": rng.uniform(0.2, 0.9, n_runs),
        "liquid_damping": rng.uniform(1e3, 1e4, n_runs),
    }
    bt = prepare_batch(  # the one-input system of curvature and cant, extended below
        curve_track(radius, cant),
        params,
        speed_kmh=np.linspace(*speeds, n_runs),
        cargo=cargo,
        cant_roll=False,
    )
    return bt, rng.uniform(1.0, 10.0, n_runs)


def bins_plan(K, size=23):
    """Bins of `size` stations with uncounted (-1) stretches at both ends and in the middle."""
    bos = np.full(K, -1, dtype=np.int64)
    counted = np.r_[np.arange(7, K // 2 - 5), np.arange(K // 2 + 5, K - 11)]
    bos[counted] = np.arange(counted.size) // size
    return bos, int(bos.max()) + 1


# every compiled shape costs ~2-3 s to compile on a cold numba cache (a fresh clone): one
# shape per number of inputs, each with another number of signals, and both state sizes;
# (2, 5) is the irregular track's (lateral + track roll, 5 signals)
# one shape in the fast selection; the others compile a kernel each (seconds): slow
@pytest.mark.parametrize(
    "m, nsig",
    [
        (1, 3),
        pytest.param(2, 5, marks=pytest.mark.slow),
        pytest.param(3, 6, marks=pytest.mark.slow),
    ],
)
@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])  # 4 and 2 states
def test_numba_and_numpy_agree_for_every_shape(cargo, m, nsig):
    from railslosh.engine import kernels

    bt, expo = batch(cargo, 70, (40.0, 150.0), 150.0, 0.05)  # 2 blocks, the second padded
    system, disc, x0, exc = with_inputs(bt, m, nsig, seed=10 * m + nsig)
    assert system.n_inputs == m and exc.signals.shape[0] == nsig
    co = engine.stream_coefficients(system, disc, x0, exc, expo, 0.25)
    assert kernels.supports(co)  # the compiled path, not the fallback
    F = engine.forces(system, disc, x0, exc)
    assert F.min() < 0 < F.max()  # the fast runs lift a wheel: negative forces are clipped
    bos, nb = bins_plan(exc.n_stations)
    args = (system, disc, x0, exc, expo, 0.25, bos, nb)
    b_np, fx_np, fn_np = engine.stream(*args, backend="numpy")
    b_nb, fx_nb, fn_nb = engine.stream(*args, backend="numba")
    np.testing.assert_array_equal(fx_nb, fx_np)
    np.testing.assert_array_equal(fn_nb, fn_np)
    assert np.all((b_np == 0) == (b_nb == 0))
    np.testing.assert_allclose(b_nb, b_np, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(fx_np[:, 0], F.max(axis=1))  # the same forces as engine.forces


@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])
def test_several_inputs_match_history_without_lift_off(cargo):
    bt, expo = batch(cargo, 5, (30.0, 100.0), 600.0, 0.05)
    system, disc, x0, exc = with_inputs(bt, 3, 6, seed=1)
    z = history(system, disc, x0, exc)[:, 0]
    W = system.total_weight[:, None]
    assert z.min() > 0 and (W - z).min() > 0  # no clipping: well conditioned
    bos, nb = bins_plan(exc.n_stations)
    ref = np.zeros((z.shape[0], 2, nb))
    for k in np.flatnonzero(bos >= 0):
        ref[:, 0, bos[k]] += (z[:, k] * 0.5) ** expo
        ref[:, 1, bos[k]] += ((W[:, 0] - z[:, k]) * 0.5) ** expo
    bins, fmax, fmin = engine.stream(system, disc, x0, exc, expo, 0.5, bos, nb, backend="numba")
    np.testing.assert_allclose(bins, ref, rtol=1e-10)
    np.testing.assert_allclose(fmax[:, 0], z.max(1), rtol=1e-10)
    np.testing.assert_allclose(fmin[:, 0], z.min(1), rtol=1e-10)
    np.testing.assert_allclose(fmin[:, 1], (W - z).min(1), rtol=1e-10)


@pytest.mark.slow  # compiles a kernel shape
def test_shapes_outside_the_kernel_fall_back(caplog):
    """Shapes the compiled kernels do not take run in numpy, and say so in the log."""
    from railslosh.engine import kernels

    bt, expo = batch("frozen", 3, (40.0, 80.0), 300.0, 0.05)
    for m, nsig in ((4, 2), (1, 7), (2, 1)):
        system, disc, x0, exc = with_inputs(bt, m, max(nsig, 2), seed=0)
        if nsig < 2:
            exc = dataclasses.replace(exc, signals=exc.signals[:1], gains=exc.gains[:, :, :1])
        co = engine.stream_coefficients(system, disc, x0, exc, expo, 1.0)
        assert not kernels.supports(co)
        with pytest.raises(ValueError):
            kernels.stream(co, exc.signals, np.zeros(exc.n_stations, dtype=np.int64), 1)
        bos, nb = bins_plan(exc.n_stations)
        caplog.clear()
        with caplog.at_level("WARNING", logger="railslosh.engine.stream"):
            out = engine.stream(system, disc, x0, exc, expo, 1.0, bos, nb, backend="numba")
        assert np.isfinite(out[0]).all()
        (rec,) = [r for r in caplog.records if r.name == "railslosh.engine.stream"]
        assert f"{m} inputs of {exc.signals.shape[0]} signals" in rec.getMessage()
    caplog.clear()  # a supported shape: no warning
    with caplog.at_level("WARNING", logger="railslosh.engine.stream"):
        system, disc, x0, exc = with_inputs(bt, 2, 3, seed=0)
        bos, nb = bins_plan(exc.n_stations)
        engine.stream(system, disc, x0, exc, expo, 1.0, bos, nb, backend="numba")
    assert not [r for r in caplog.records if r.name == "railslosh.engine.stream"]
