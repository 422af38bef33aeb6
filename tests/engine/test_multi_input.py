"""Several input channels: by linearity, splitting one input into two channels that share
its columns of B and Dz (the curvature part and the cant part of the lateral acceleration)
must give the same response on every path (exact discretisation, reference recursion,
streaming recursion)."""

import dataclasses

import numpy as np
import pytest
from railslosh import dynamics
from railslosh.engine import stream as engine
from railslosh.engine.history import history
from railslosh.excitation import Excitation
from railslosh.simulation.setup import prepare_batch

DS = 0.5


def _track():
    s = np.array([0, 60, 100, 220, 260, 400.0])
    station = np.arange(0.0, s[-1] + DS / 2, DS)
    kappa = np.interp(station, s, [0, 0, 1 / 200, 1 / 200, 0, 0])
    cant = np.interp(station, s, [0, 0, 0.1, 0.1, 0, 0])
    return station, kappa, cant


def _split(system, exc):
    """The same car with two inputs: input 0 takes the curvature, input 1 the cant."""
    two = lambda a: np.concatenate([a, a], axis=-1)  # noqa: E731
    sys2 = dataclasses.replace(system, B=two(system.B), Dz=two(system.Dz), E=two(system.E))
    g = exc.gains  # (N, 1, 2)
    gains = np.zeros((g.shape[0], 2, 2))
    gains[:, 0, 0], gains[:, 1, 1] = g[:, 0, 0], g[:, 0, 1]
    return sys2, Excitation(("curvature_part", "cant_part"), exc.signal_names, exc.signals, gains)


@pytest.mark.parametrize("cargo", ["sloshing", "frozen"])
@pytest.mark.parametrize("hold", [pytest.param("foh", marks=pytest.mark.slow), "zoh"])
def test_two_channels_add_up_to_one(cargo, hold):
    params = {"fill_level": np.array([0.3, 0.5, 0.8])}
    bt = prepare_batch(  # the lateral channel alone (the cant not rolling the car)
        _track(),
        params,
        speed_kmh=np.array([40.0, 60.0, 90.0]),
        cargo=cargo,
        hold=hold,
        cant_roll=False,
    )
    sys2, exc2 = _split(bt.system, bt.excitation)
    assert sys2.n_inputs == 2 and exc2.at(0).shape == (3, 2)
    disc2 = dynamics.discretise(sys2, bt.disc.dt, hold)
    # the transition matrix is the same; the input matrices are the one input's, twice
    np.testing.assert_allclose(
        disc2.Phi, bt.disc.Phi, rtol=0, atol=1e-13 * np.abs(bt.disc.Phi).max()
    )
    for G, G2 in ((bt.disc.G0, disc2.G0), (bt.disc.G1, disc2.G1)):
        np.testing.assert_allclose(G2, np.concatenate([G, G], -1), rtol=1e-12, atol=1e-18)
    x0 = dynamics.equilibrium(sys2, exc2.at(0))
    np.testing.assert_allclose(x0, bt.x0, rtol=1e-12, atol=1e-15)
    z1 = history(bt.system, bt.disc, bt.x0, bt.excitation)
    z2 = history(sys2, disc2, x0, exc2)
    scale = np.abs(z1).max(axis=-1, keepdims=True)
    np.testing.assert_allclose(z2, z1, rtol=0, atol=1e-11 * scale.max())
    f2 = engine.forces(sys2, disc2, x0, exc2)
    np.testing.assert_allclose(f2, z1[:, 0], rtol=1e-11)
    # the streaming path (the compiled kernel for two inputs too, if numba is there)
    K = exc2.n_stations
    bos = (np.arange(K) // 20).astype(np.int64)
    b1 = engine.stream(bt.system, bt.disc, bt.x0, bt.excitation, 3.5, 0.5, bos, bos.max() + 1)
    b2 = engine.stream(sys2, disc2, x0, exc2, 3.5, 0.5, bos, bos.max() + 1, backend="auto")
    for a, b in zip(b1, b2, strict=True):  # (a bin of a near-zero force, a lifted wheel,
        # amplifies the ~1e-16 rounding differences of the two discretisations: 1e-12 of the
        # largest bin besides the 1e-10 relative)
        np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-12 * np.abs(a).max())


def test_excitation_of_the_lateral_channel():
    """a = v^2 kappa - g u / e, formed from shared signals and per-run gains."""
    station, kappa, cant = _track()
    bt = prepare_batch(
        (station, kappa, cant),
        {"contact_arm": np.array([1.4, 1.5])},
        speed_kmh=np.array([36.0, 72.0]),
        cant_roll=False,
    )
    exc = bt.excitation
    # without the cant's roll (the paper's assumption), curvature and cant alone drive the
    # one-input system (the compiled kernel's)
    assert exc.inputs == dynamics.DEFAULT_INPUTS == ("lateral_acceleration",)
    assert exc.signal_names == ("curvature", "cant") and bt.system.n_inputs == 1
    v = np.array([10.0, 20.0])
    expect = v[:, None] ** 2 * kappa - 9.80665 / np.array([1.4, 1.5])[:, None] * cant
    np.testing.assert_allclose(exc.series()[:, 0], expect, rtol=1e-14, atol=1e-15)
    np.testing.assert_array_equal(exc.at(123), exc.series()[:, :, 123])
