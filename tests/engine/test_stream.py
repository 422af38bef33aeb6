"""The streaming engine: compiled vs numpy backends, fast formulation vs the reference path
(engine.history), the custom power against numpy's **, and hand-computable cases."""

import dataclasses

import numpy as np
import pytest
from railslosh.engine import backend as engine_backend
from railslosh.engine import stream as engine
from railslosh.engine.history import history
from railslosh.engine.observer import observer_form
from railslosh.engine.power import power
from railslosh.simulation.setup import prepare_batch

DS = 0.5
numba_only = pytest.mark.skipif(not engine_backend.numba_available(), reason="numba not installed")


def curve_track(radius=150.0, straight=60.0, ramp=40.0, arc=120.0, cant=0.0):
    """straight - clothoid - arc - clothoid - reverse arc - straight, with optional cant."""
    s = np.cumsum([0, straight, ramp, arc, ramp, ramp, arc, ramp, straight])
    k = np.array([0, 0, 1, 1, 0, 0, -1, -1, 0, 0][: s.size]) / radius
    station = np.arange(0.0, s[-1] + DS / 2, DS)
    kappa = np.interp(station, s, k)
    return station, kappa, cant * np.abs(kappa) * radius


def setup(cargo, hold, n_runs=6, speeds=(40.0, 150.0), seed=0, radius=150.0, cant=0.0):
    rng = np.random.default_rng(seed)
    params = {
        "fill_level": rng.uniform(0.2, 0.9, n_runs),
        "liquid_damping": rng.uniform(1e3, 1e4, n_runs),
    }
    speed = np.linspace(*speeds, n_runs)
    bt = prepare_batch(
        curve_track(radius=radius, cant=cant), params, speed_kmh=speed, cargo=cargo, hold=hold
    )
    expo = rng.uniform(1.0, 10.0, n_runs)
    return bt.system, bt.disc, bt.x0, bt.excitation, expo


def bins_plan(K, size=23):
    """Bins of `size` stations with uncounted (-1) stretches at both ends and in the middle."""
    bos = np.full(K, -1, dtype=np.int64)
    counted = np.r_[np.arange(7, K // 2 - 5), np.arange(K // 2 + 5, K - 11)]
    bos[counted] = np.arange(counted.size) // size
    return bos, int(bos.max()) + 1


def brute_force(force_right, W, expo, scale, bos, n_bins):
    """bins from full force histories with numpy's ** (the contract, literally)."""
    fl = W[:, None] - force_right
    bins = np.zeros((force_right.shape[0], 2, n_bins))
    for k in np.flatnonzero(bos >= 0):
        bins[:, 0, bos[k]] += (np.maximum(force_right[:, k], 0.0) * scale) ** expo
        bins[:, 1, bos[k]] += (np.maximum(fl[:, k], 0.0) * scale) ** expo
    return bins


@numba_only
@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])  # 4 and 2 states
@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_numba_and_numpy_backends_agree(cargo, hold):
    system, disc, x0, exc, expo = setup(cargo, hold, cant=0.05)
    assert system.n_states == (4 if cargo == "sloshing" else 2)
    F = engine.forces(system, disc, x0, exc)
    assert F.min() < 0 < F.max()  # the fast runs lift a wheel: negative forces are clipped
    bos, nb = bins_plan(exc.n_stations)
    args = (system, disc, x0, exc, expo, 0.25, bos, nb)
    b_np, fx_np, fn_np = engine.stream(*args, backend="numpy")
    b_nb, fx_nb, fn_nb = engine.stream(*args, backend="numba")
    # the recursion does the same operations in the same order: identical forces
    np.testing.assert_array_equal(fx_nb, fx_np)
    np.testing.assert_array_equal(fn_nb, fn_np)
    assert np.all((b_np == 0) == (b_nb == 0))
    np.testing.assert_allclose(b_nb, b_np, rtol=1e-12, atol=0)
    # and both agree with the literal contract on the reference forces
    z = history(system, disc, x0, exc)[:, 0]
    np.testing.assert_allclose(
        fx_np, np.stack([z.max(1), (system.total_weight[:, None] - z).max(1)], 1), rtol=1e-12
    )
    np.testing.assert_allclose(
        fn_np[:, 0], z.min(1), rtol=1e-9, atol=1e-9 * system.total_weight.max()
    )


@pytest.mark.parametrize("cargo", ["sloshing", "damped", "frozen"])
@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_fast_formulation_forces_match_history(cargo, hold):
    """Shifted state (FOH without a_{k+1}) and observer coordinates vs engine.history."""
    system, disc, x0, exc, _ = setup(cargo, hold, n_runs=8, speeds=(15.0, 130.0), cant=0.08)
    z = history(system, disc, x0, exc)[:, 0]
    F = engine.forces(system, disc, x0, exc)
    err = np.max(np.abs(F - z), axis=1) / np.max(np.abs(z), axis=1)
    assert err.max() < 1e-10, err.max()


def test_observer_form_structure():
    system, disc, *_ = setup("sloshing", "foh", n_runs=5)
    Phi, Cf = disc.Phi, system.Cz[:, 0, :]
    P, Ti = (np.moveaxis(a, -1, 0) for a in observer_form(Phi, Cf))
    T = np.linalg.inv(Ti)
    np.testing.assert_allclose(
        np.einsum("nj,njk->nk", Cf, T),
        np.broadcast_to(np.eye(4)[0], (5, 4)),
        atol=1e-14 * np.abs(Cf).max() * np.abs(T).max(),
    )
    assert np.all(P[:, 0, 2:] == 0) and np.all(P[:, 1, 3] == 0)
    np.testing.assert_allclose(P, Ti @ Phi @ T, rtol=0, atol=1e-10 * np.abs(P).max())
    assert np.linalg.cond(T).max() < 1e8


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=numba_only)])
def test_stream_matches_brute_force_from_history(backend):
    system, disc, x0, exc, expo = setup(
        "sloshing", "foh", n_runs=5, speeds=(30.0, 100.0), radius=600.0
    )
    bos, nb = bins_plan(exc.n_stations)
    z = history(system, disc, x0, exc)[:, 0]
    assert (
        z.min() > 0 and (system.total_weight[:, None] - z).min() > 0
    )  # no clipping: well conditioned
    ref = brute_force(z, system.total_weight, expo, 0.5, bos, nb)
    bins, fmax, fmin = engine.stream(system, disc, x0, exc, expo, 0.5, bos, nb, backend=backend)
    np.testing.assert_allclose(bins, ref, rtol=1e-10)
    np.testing.assert_allclose(fmax[:, 0], z.max(1), rtol=1e-12)
    np.testing.assert_allclose(fmin[:, 1], (system.total_weight[:, None] - z).min(1), rtol=1e-12)


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=numba_only)])
def test_identity_transition_gives_count_times_static_load(backend):
    """Phi = I, no input: F = W/2 at every station, so bins = count (W/2 scale)^n."""
    system, disc, x0, exc, expo = setup("sloshing", "foh", n_runs=70)  # 2 blocks
    n = system.n_runs
    disc = dataclasses.replace(
        disc,
        Phi=np.broadcast_to(np.eye(4), (n, 4, 4)).copy(),
        G0=np.zeros((n, 4, 1)),
        G1=np.zeros((n, 4, 1)),
    )
    K = 500
    bos = np.full(K, -1, dtype=np.int64)
    bos[10:110], bos[110:310], bos[400:450] = 0, 1, 2
    scale = 0.25
    exc = dataclasses.replace(exc, signals=np.zeros((2, K)))
    bins, fmax, fmin = engine.stream(
        system, disc, np.zeros((n, 4)), exc, expo, scale, bos, 3, backend=backend
    )
    half = system.total_weight / 2
    expect = np.array([100, 200, 50])[None, :] * ((half * scale) ** expo)[:, None]
    np.testing.assert_allclose(bins[:, 0], expect, rtol=1e-14)
    np.testing.assert_allclose(bins[:, 1], expect, rtol=1e-14)
    np.testing.assert_array_equal(fmax, np.stack([half, half], 1))
    np.testing.assert_array_equal(fmin, fmax)


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=numba_only)])
def test_power_matches_numpy(backend):
    """The engine's exp(n log x) against numpy's ** (correctly rounded to < 1 ulp)."""
    rng = np.random.default_rng(7)
    x = np.concatenate([np.geomspace(1e2, 1e7, 2001), 10 ** rng.uniform(2, 7, 20000)])
    n = np.concatenate([np.linspace(1.0, 10.0, 2001), rng.uniform(1.0, 10.0, 20000)])
    xs, ns = np.meshgrid(np.geomspace(1e2, 1e7, 61), np.linspace(1.0, 10.0, 37))
    x, n = np.concatenate([x, xs.ravel()]), np.concatenate([n, ns.ravel()])
    got = power(x, n, backend=backend)
    ref = x**n
    rel = np.abs(got / ref - 1.0)
    assert rel.max() < 2e-15, rel.max()  # brief: ~1e-14; measured ~7e-16
    assert np.mean(rel) < 2e-16
    # exact and edge values
    np.testing.assert_array_equal(
        power(np.array([0.0, 1.0, 2.0, 1024.0]), 3.0, backend=backend), [0.0, 1.0, 8.0, 2.0**30]
    )
    assert power(np.array([1e-300]), 2.0, backend=backend)[0] == 0.0  # underflow to 0
    assert power(np.array([1e40]), 10.0, backend=backend)[0] == np.inf


@numba_only
def test_power_backends_agree():
    rng = np.random.default_rng(3)
    x = 10 ** rng.uniform(-3, 8, 5000)
    n = rng.uniform(1.0, 10.0, 5000)
    np.testing.assert_allclose(
        power(x, n, backend="numba"), power(x, n, backend="numpy"), rtol=1e-15, atol=0
    )


def test_unstable_run_gives_nan():
    system, disc, x0, exc, expo = setup("sloshing", "foh", n_runs=2)
    Phi = disc.Phi.copy()
    Phi[1] *= 3.0  # growing: the forces overflow to inf, then NaN
    disc = dataclasses.replace(disc, Phi=Phi)
    bos, nb = bins_plan(exc.n_stations)
    for backend in ("numpy",) + (("numba",) if engine_backend.numba_available() else ()):
        bins, fmax, fmin = engine.stream(system, disc, x0, exc, expo, 1.0, bos, nb, backend=backend)
        assert np.all(np.isfinite(bins[0])) and np.all(np.isnan(bins[1]))
        assert np.all(np.isnan(fmax[1])) and np.all(np.isnan(fmin[1]))


def test_backend_selection(monkeypatch):
    with pytest.raises(ValueError):
        engine_backend.use_numba("fortran")
    monkeypatch.setenv("RAILSLOSH_NO_NUMBA", "1")
    assert not engine_backend.numba_available()
    assert not engine_backend.use_numba("auto")
    assert engine_backend.use_numba("numba")


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=numba_only)])
def test_single_run_and_inputs_untouched(backend):
    system, disc, x0, exc, expo = setup("sloshing", "zoh", n_runs=1)
    Phi = disc.Phi.copy()
    Phi.setflags(write=False)
    disc = dataclasses.replace(disc, Phi=Phi)
    before = [a.copy() for a in (disc.Phi, disc.G0, disc.G1, x0)]
    bos, nb = bins_plan(exc.n_stations)
    bins, fmax, fmin = engine.stream(system, disc, x0, exc, expo, 1.0, bos, nb, backend=backend)
    assert bins.shape == (1, 2, nb) and fmax.shape == fmin.shape == (1, 2)
    for a, b in zip(before, (disc.Phi, disc.G0, disc.G1, x0), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=numba_only)])
@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])
def test_targets_sum_the_bins_into_their_outputs(backend, cargo):
    """stream(targets=...) (the kernel adds each bin's sum to its outputs as it goes) equals
    the bins summed afterwards; identity targets give the bins themselves, bit for bit."""
    system, disc, x0, exc, expo = setup(cargo, "foh", n_runs=70, speeds=(30.0, 120.0))
    bos, nb = bins_plan(exc.n_stations, size=7)
    args = (system, disc, x0, exc, expo, 0.5, bos, nb)
    bins, fmax, fmin = engine.stream(*args, backend=backend)
    rng = np.random.default_rng(5)
    n_out = nb // 3
    tgt = rng.integers(-1, n_out, (nb, 4))  # overlapping, repeated and missing targets
    tgt[0] = n_out - 1
    out, fmax_t, fmin_t = engine.stream(*args, backend=backend, targets=tgt, n_out=n_out)
    ref = np.zeros((bins.shape[0], 2, n_out))
    for b in range(nb):
        for t in tgt[b]:
            if t >= 0:
                ref[..., t] += bins[..., b]
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=0)
    np.testing.assert_array_equal(fmax_t, fmax)
    np.testing.assert_array_equal(fmin_t, fmin)
    ident = np.arange(nb)[:, None]
    same, *_ = engine.stream(*args, backend=backend, targets=ident, n_out=nb)
    np.testing.assert_array_equal(same, bins)
    with pytest.raises(ValueError, match="targets"):
        engine.stream(*args, backend=backend, targets=tgt, n_out=n_out - 1)
