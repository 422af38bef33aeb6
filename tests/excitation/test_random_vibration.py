"""Random vibration: the time-domain solver (transition matrices on the station grid) against
the frequency domain (the continuous state space), for track irregularities on a straight.

Frequency domain: the right-wheel force fluctuation has the variance
    sigma^2 = integral over the band of |H(Omega)|^2 S(Omega) dOmega
with H(Omega) = H_F(i Omega v), H_F(s) = Cz (sI - A)^-1 B + Dz per input, and each input's own
dependence on the track signal: cross-level c -> psi = c/e enters as -g psi (lateral
acceleration) and psi'' = -(Omega v)^2 psi (roll acceleration); alignment y -> v^2 y'' =
-(Omega v)^2 y (lateral acceleration).  Independent channels: the powers add.

Time domain: ``prepare_batch`` + ``engine.history`` (numpy) on a FRA class 4 realisation.  The
realisation is one full FFT period long (N stations, N = its FFT length) and the track is two
periods: the first brings the car into the periodic steady state (the lead-in start and the
slosh transient die out), the mean square is taken over the second.  Over a full period the
mean square of a random-phase realisation is sum_j |H(Omega_j)|^2 I_j exactly (the cross terms
of different waves vanish), whatever the phases: no sampling scatter, so the 3 % tolerance
tests the model and the solver, not the statistics (a 2 km window of the lightly damped
sloshing car would scatter by ~10 %).  That discrete sum differs from the integral only by the
resolution of the slosh resonance (0.17 % at 80 km/h).  For both channels together the cross
terms of the two channels (same wavenumbers, independent phases) do not vanish in one
realisation (their scatter is 10-14 % of the rms for the sloshing car); the expectation
over realisations is taken with an antithetic pair, the realisation and the same one with the
alignment's phases turned by pi (y -> -y, an equally likely realisation), whose mean square
averages the cross terms out exactly.
"""

import math
from functools import cache

import numpy as np
import pytest
from railslosh.constants import GRAVITY, KMH
from railslosh.engine.history import history
from railslosh.excitation import irregular
from railslosh.excitation.irregularity import realisation, spectra
from railslosh.simulation.setup import prepare_batch
from railslosh.track.geometry import track_from_arrays
from scipy.integrate import quad

SPEC = {"spectrum": "fra", "class": 4, "band": [3.0, 150.0], "seed": 7}
SPECTRUM = spectra.spectrum("fra", 4)
BAND = (3.0, 150.0)
SPEEDS = (40.0, 80.0)
DS = 0.25
N_PERIOD = 8192  # stations of one FFT period at DS: 2048 m >= 8 x 150 m
CHANNELS = {
    "cross_level": ("cross_level",),
    "alignment": ("alignment",),
    "both": ("cross_level", "alignment"),
}


def _straight(n, ds):
    return track_from_arrays(ds * np.arange(n), np.zeros(n), name="straight", ds=ds)


@cache
def _period(ds):
    """One FFT period of the realisation (spectral second derivatives), its FFT length."""
    n = int(round(N_PERIOD * 0.25 / ds))
    one = irregular.from_spectrum(_straight(n, ds), SPEC)
    assert one.meta["n_fft"] == n  # exactly periodic over the n stations
    return one


def _irregularity(ds, which, sign=1.0):
    """Two periods of cross-level and/or alignment (the other channel zero)."""
    one = _period(ds)
    keep_c = 1.0 if "cross_level" in which else 0.0
    keep_y = sign if "alignment" in which else 0.0
    two = lambda a, k: np.tile(k * a, 2)  # noqa: E731
    return irregular.Irregularity(
        two(one.cross_level, keep_c),
        two(one.alignment, keep_y),
        two(one.cross_level_d2, keep_c),
        two(one.alignment_d2, keep_y),
        ds,
        one.derivatives,
        dict(one.meta),
    )


@cache
def _time_domain(cargo, which, ds, sign=1.0):
    """Right-wheel force fluctuation (N runs = speeds, N_period stations) of the second
    period, and the batch."""
    irr = _irregularity(ds, which, sign)
    n = irr.n_stations
    bt = prepare_batch(
        _straight(n, ds), None, speed_kmh=np.array(SPEEDS), cargo=cargo, irregularity=irr
    )
    # the cross-level rolls the plane by angle and rate (docs/model.md, "The cant rolls the car")
    assert bt.system.inputs == ("lateral_acceleration", "track_roll", "track_roll_rate")
    z = history(bt.system, bt.disc, bt.x0, bt.excitation)
    return z[:, 0, n // 2 :] - bt.system.z0[:, 0, None], bt


def _rms(f):
    return np.sqrt(np.mean(f**2, axis=-1))


def _transfer(bt, i, kind, omega):
    """Force per unit irregularity (N/m) at wavenumbers omega (rad/m), run i."""
    s = bt.system
    v = bt.v_kmh[i] * KMH
    e = bt.p["contact_arm"][i]
    om = np.atleast_1d(omega)
    sI = 1j * (om * v)[:, None, None] * np.eye(s.n_states)
    x = np.linalg.solve(sI - s.A[i], np.broadcast_to(s.B[i], (om.size, *s.B[i].shape)))
    H = np.einsum("j,wjm->wm", s.Cz[i, 0], x) + s.Dz[i, 0]  # (w, inputs)
    if kind == "cross_level" and "track_roll" in s.inputs:  # psi = c/e, psi' = i Omega v psi
        return (-GRAVITY * H[:, 0] + H[:, 1] + 1j * (om * v) * H[:, 2]) / e
    if kind == "cross_level":  # -g psi on the lateral acceleration, psi'' = -(Omega v)^2 psi
        return -(GRAVITY / e) * H[:, 0] - (om * v) ** 2 / e * H[:, 1]
    return -((om * v) ** 2) * H[:, 0]  # v^2 y'' = -(Omega v)^2 y


@cache
def _frequency_domain(cargo, which):
    """sqrt(integral |H|^2 S dOmega) over the band, per speed (quad, resonances as points)."""
    _, bt = _time_domain(cargo, which, DS)
    lo, hi = spectra.band_omega(BAND)
    out = []
    for i, vk in enumerate(bt.v_kmh):
        lam = np.linalg.eigvals(bt.system.A[i])
        peaks = sorted(p for p in np.abs(lam.imag) / (vk * KMH) if lo < p < hi)
        var = 0.0
        for kind in which:
            f = lambda om, k=kind, i=i: float(  # noqa: E731
                abs(_transfer(bt, i, k, om)[0]) ** 2 * SPECTRUM.psd(k, om)
            )
            var += quad(f, lo, hi, points=peaks or None, limit=500, epsrel=1e-10)[0]
        out.append(math.sqrt(var))
    return np.array(out)


def _discrete(cargo, which, ds):
    """sum_j |H(Omega_j)|^2 I_j over the realisation's bins: what the full-period mean square
    tends to as ds -> 0."""
    _, bt = _time_domain(cargo, which, ds)
    n = _period(ds).n_stations
    om = 2 * math.pi / (n * ds) * np.arange(n // 2 + 1)
    var = np.zeros(len(SPEEDS))
    for kind in which:
        bins = realisation.bin_variances(SPECTRUM, kind, n, ds, BAND)
        for i in range(len(SPEEDS)):
            var[i] += np.sum(np.abs(_transfer(bt, i, kind, om)) ** 2 * bins)
    return np.sqrt(var)


@pytest.mark.parametrize("cargo", ["sloshing", "damped"])
@pytest.mark.parametrize("channel", ["cross_level", "alignment"])
def test_one_channel_rms_agrees_with_the_frequency_domain(cargo, channel):
    which = CHANNELS[channel]
    f, _ = _time_domain(cargo, which, DS)
    rt, rf = _rms(f), _frequency_domain(cargo, which)
    err = rt / rf - 1
    print(f"{cargo} {channel} {SPEEDS} km/h: time {rt} N, frequency {rf} N, error {100 * err} %")
    assert np.all(np.abs(err) < 0.03)
    assert np.all(rf > 5e3)  # a real response (FRA class 4: tens of kN)


@pytest.mark.parametrize("cargo", ["sloshing", "damped"])
def test_both_channels_together_powers_add(cargo):
    plus, _ = _time_domain(cargo, CHANNELS["both"], DS)
    minus, _ = _time_domain(cargo, CHANNELS["both"], DS, -1.0)
    # the two-channel run is the sum of the one-channel runs (linearity of the whole path)
    fc, _ = _time_domain(cargo, ("cross_level",), DS)
    fy, _ = _time_domain(cargo, ("alignment",), DS)
    np.testing.assert_allclose(plus, fc + fy, rtol=0, atol=1e-9 * np.abs(plus).max())
    np.testing.assert_allclose(minus, fc - fy, rtol=0, atol=1e-9 * np.abs(plus).max())
    rt = np.sqrt(0.5 * (_rms(plus) ** 2 + _rms(minus) ** 2))
    rf = _frequency_domain(cargo, CHANNELS["both"])
    rc, ry = _frequency_domain(cargo, ("cross_level",)), _frequency_domain(cargo, ("alignment",))
    np.testing.assert_allclose(rf**2, rc**2 + ry**2, rtol=1e-9)
    err = rt / rf - 1
    print(
        f"{cargo} both {SPEEDS} km/h: time {rt} N (single realisation {_rms(plus)} N), "
        f"frequency {rf} N, error {100 * err} %"
    )
    assert np.all(np.abs(err) < 0.03)


@pytest.mark.slow  # two resolutions of a long realisation each, seconds per case
@pytest.mark.parametrize("cargo", ["sloshing", "damped"])
@pytest.mark.parametrize("channel", ["cross_level", "alignment"])
def test_rms_converges_when_ds_is_halved(cargo, channel):
    """The same continuous irregularity (same wavenumbers and phases) sampled at ds and ds/2:
    the piecewise-linear inputs are accurate to O((Omega ds)^2)."""
    which = CHANNELS[channel]
    r1 = _rms(_time_domain(cargo, which, DS)[0])
    r2 = _rms(_time_domain(cargo, which, DS / 2)[0])
    change = r2 / r1 - 1
    e1, e2 = r1 / _discrete(cargo, which, DS) - 1, r2 / _discrete(cargo, which, DS / 2) - 1
    rf = _frequency_domain(cargo, which)
    print(
        f"{cargo} {channel}: rms change ds -> ds/2 {100 * change} %, error against the "
        f"discrete sum {100 * e1} -> {100 * e2} %, against the integral "
        f"{100 * (r1 / rf - 1)} -> {100 * (r2 / rf - 1)} %"
    )
    assert np.all(np.abs(change) < 0.01)
    assert np.all(np.abs(e2) < 0.5 * np.abs(e1))  # second order: about a quarter
    assert np.all(np.abs(r2 / rf - 1) <= np.abs(r1 / rf - 1) + 1e-4)
