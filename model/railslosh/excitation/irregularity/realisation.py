"""Reproducible irregularity realisations on a station grid, and what the car feels of them.

Spectral representation with random phases, evaluated by one inverse real FFT:

    y(s_k) = scale * sum_j a_j cos(Omega_j s_k + phi_j),
    Omega_j = j dOmega,  dOmega = 2 pi / (N ds)

with phi_j uniform in [0, 2 pi) and a_j = sqrt(2 * I_j), where I_j is the integral of the
one-sided PSD over the part of bin j (width dOmega around Omega_j) inside the band; for a
bin wholly inside the band I_j is S(Omega_j) dOmega to second order, so a_j is the usual
sqrt(2 S(Omega_j) dOmega). Over one full FFT period the variance is sum_j a_j^2 / 2 =
integral of S over the band, exactly (up to the quadrature of I_j). The FFT length N is the
smallest power of two >= max(stations, 8 * longest wavelength / ds), and the result is cut
to the requested length. The rfft coefficients are X_j = (N / 2) a_j exp(i phi_j).

Reproducibility: the phases come from ``numpy.random.default_rng`` on
``SeedSequence(seed).spawn(2)`` (child 0 cross-level, child 1 alignment), so the two
channels are independent, and a realisation depends only on (spectrum, level, band, seed,
ds, length, scale). A longer track with the same N (same power-of-two bracket) starts with
exactly the shorter one; once N changes the phases land on other wavenumbers and it does not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from railslosh.errors import ParameterError
from railslosh.excitation.irregularity.spectra import DEFAULT_BAND, KINDS, band_omega, check_kind

#: The FFT period is at least this many times the band's longest wavelength.
MIN_PERIODS = 8
#: Largest FFT length accepted (about 0.5 GiB of complex work arrays).
MAX_FFT = 2**25
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


@dataclass(frozen=True)
class IrregularityProfile:
    """Cross-level and alignment (m) on increasing stations (m); ``meta`` describes the origin."""

    station: np.ndarray
    cross_level: np.ndarray
    alignment: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def ds(self) -> float:
        return float(self.station[1] - self.station[0]) if self.station.size > 1 else 0.0

    @property
    def length(self) -> float:
        return float(self.station[-1] - self.station[0])

    def channel(self, kind: str) -> np.ndarray:
        return self.cross_level if check_kind(kind) == "cross_level" else self.alignment


def _positive(value, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{what} {value!r} is not a number") from None
    if not math.isfinite(x) or x <= 0:
        raise ParameterError(f"{what} must be positive and finite, got {x:g}")
    return x


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ParameterError(f"seed {seed!r} must be a non-negative integer")
    if seed < 0:
        raise ParameterError(f"seed {seed} must be a non-negative integer")
    return int(seed)


def station_grid(length: float, ds: float) -> np.ndarray:
    """The track's grid (:func:`railslosh.track.geometry.station_grid`: 0, ds, 2 ds, ... up
    to ``length``), checked for a realisation: positive numbers, at most MAX_FFT stations."""
    from railslosh.track.geometry import station_grid as track_grid

    length = _positive(length, "length (m)")
    ds = _positive(ds, "ds (m)")
    if ds > length:
        raise ParameterError(f"ds {ds:g} m is longer than the track length {length:g} m")
    n = int(math.floor(length / ds + 1e-9)) + 1
    if n > MAX_FFT:
        raise ParameterError(
            f"{n} stations (length {length:g} m / ds {ds:g} m) is more than {MAX_FFT}; "
            "use a coarser ds or a shorter track"
        )
    return track_grid(length, ds)


def fft_length(n_stations: int, ds: float, band=DEFAULT_BAND) -> int:
    """Smallest power of two >= max(n_stations, MIN_PERIODS * longest wavelength / ds)."""
    w_lo, w_hi = band_omega(band)
    ds = _positive(ds, "ds (m)")
    if w_hi > math.pi / ds * (1 + 1e-12):
        raise ParameterError(
            f"band shortest wavelength {2 * math.pi / w_hi:g} m is below the grid's Nyquist "
            f"wavelength 2 ds = {2 * ds:g} m; use a smaller ds or a longer shortest wavelength"
        )
    needed = max(int(n_stations), math.ceil(MIN_PERIODS * (2 * math.pi / w_lo) / ds), 2)
    n_fft = 1 << (needed - 1).bit_length()
    if n_fft > MAX_FFT:
        raise ParameterError(
            f"the realisation needs an FFT of {n_fft} points (more than {MAX_FFT}); "
            "shorten the track or the band's longest wavelength, or use a coarser ds"
        )
    return n_fft


def bin_variances(spec, kind: str, n_fft: int, ds: float, band=DEFAULT_BAND) -> np.ndarray:
    """I_j (m^2) for j = 0 .. n_fft/2: the PSD integrated over bin j's part of the band."""
    check_kind(kind)
    w_lo, w_hi = band_omega(band)
    d_om = 2 * math.pi / (n_fft * ds)
    j = np.arange(n_fft // 2 + 1, dtype=float)
    lo = np.maximum((j - 0.5) * d_om, w_lo)
    hi = np.minimum((j + 0.5) * d_om, w_hi)
    out = np.zeros_like(j)
    inside = (hi > lo) & (j > 0) & (j < n_fft // 2)  # no mean, no Nyquist term
    mid, half = 0.5 * (lo[inside] + hi[inside]), 0.5 * (hi[inside] - lo[inside])
    nodes = mid[:, None] + half[:, None] * _GAUSS_X[None, :]
    out[inside] = half * (spec.psd(kind, nodes) @ _GAUSS_W)
    return out


def _generator(seed: int, kind: str) -> np.random.Generator:
    children = np.random.SeedSequence(check_seed(seed)).spawn(len(KINDS))
    return np.random.default_rng(children[KINDS.index(check_kind(kind))])


def realise(
    spec, kind: str, *, length: float, ds: float, seed: int, band=DEFAULT_BAND, scale: float = 1.0
) -> np.ndarray:
    """One channel (``"cross_level"`` or ``"alignment"``) in m on ``station_grid(length, ds)``."""
    stations = station_grid(length, ds)
    scale = float(scale)
    if not math.isfinite(scale) or scale < 0:
        raise ParameterError(f"scale must be non-negative and finite, got {scale:g}")
    n_fft, coeff = _coefficients(spec, kind, stations.size, ds, seed, band)
    return scale * np.fft.irfft(coeff, n=n_fft)[: stations.size]


def _coefficients(spec, kind, n_stations, ds, seed, band):
    """FFT length and rfft coefficients X_j = (N / 2) a_j exp(i phi_j) of a realisation."""
    n_fft = fft_length(n_stations, ds, band)
    amplitude = np.sqrt(2.0 * bin_variances(spec, kind, n_fft, float(ds), band))
    phase = _generator(seed, kind).uniform(0.0, 2 * math.pi, size=n_fft // 2 + 1)
    return n_fft, (n_fft / 2) * amplitude * np.exp(1j * phase)


def realise_derivatives(
    spec,
    kind: str,
    *,
    length: float,
    ds: float,
    seed: int,
    band=DEFAULT_BAND,
    scale: float = 1.0,
    orders=(0, 2),
    offsets=None,
) -> tuple[np.ndarray, ...]:
    """The realisation of :func:`realise` and its derivatives d^k y / ds^k for k in ``orders``
    (m/m^k) on ``station_grid(length, ds)``, exact at the stations: each is the same sum of
    cosines differentiated term by term (coefficients times (i Omega_j)^k).

    ``offsets`` (m, wheel positions ahead of the car's reference point) applies the
    wheelbase average of :func:`wheelbase_average` exactly, in the spectral domain
    (coefficients times ``wheelbase_transfer``): the waves continue periodically beyond the
    track instead of holding the end values.  ``None`` is no filter (one contact point).
    Order 0 without offsets is :func:`realise` bit for bit."""
    stations = station_grid(length, ds)
    scale = float(scale)
    if not math.isfinite(scale) or scale < 0:
        raise ParameterError(f"scale must be non-negative and finite, got {scale:g}")
    n_fft, coeff = _coefficients(spec, kind, stations.size, ds, seed, band)
    omega = 2 * math.pi / (n_fft * float(ds)) * np.arange(coeff.size)
    if offsets is not None:
        coeff = coeff * wheelbase_transfer(omega, offsets)
    out = []
    for k in orders:
        if int(k) != k or k < 0:
            raise ParameterError(f"derivative order {k!r} must be a whole number >= 0")
        c = coeff if k == 0 else coeff * (1j * omega) ** int(k)
        out.append(scale * np.fft.irfft(c, n=n_fft)[: stations.size])
    return tuple(out)


def realise_profile(
    spec, *, length: float, ds: float, seed: int, band=DEFAULT_BAND, scale: float = 1.0
) -> IrregularityProfile:
    """Both channels (independent phase streams) with their stations and a description."""
    stations = station_grid(length, ds)
    lo, hi = band_omega(band)
    channels = {
        k: realise(spec, k, length=length, ds=ds, seed=seed, band=band, scale=scale) for k in KINDS
    }
    meta = {
        "spectrum": spec.name,
        "level": spec.level,
        "label": spec.label,
        "band": (2 * math.pi / hi, 2 * math.pi / lo),
        "seed": int(seed),
        "scale": float(scale),
        "ds": float(ds),
        "length": float(length),
        "n_fft": fft_length(stations.size, ds, band),
    }
    return IrregularityProfile(stations, channels["cross_level"], channels["alignment"], meta)


# ---------------------------------------------------------------------- what the car feels
def wheelbase_transfer(omega, offsets) -> np.ndarray:
    """H(Omega) = (1/n) sum_j exp(i Omega d_j) of the equal-weight average over offsets d_j (m)."""
    d = _offsets(offsets)
    om = np.asarray(omega, dtype=float)
    return np.exp(1j * np.multiply.outer(om, d)).mean(axis=-1)


def _offsets(offsets) -> np.ndarray:
    d = np.atleast_1d(np.asarray(offsets, dtype=float))
    if d.ndim != 1 or d.size == 0 or not np.all(np.isfinite(d)):
        raise ParameterError("wheel offsets must be a non-empty list of finite distances in m")
    return d


def wheelbase_average(profile, ds: float, offsets) -> np.ndarray:
    """Mean of ``profile`` (on stations 0, ds, ...) at s + d_j over the wheel offsets d_j.

    The car body follows the path of its axles, so the alignment it feels at s is the mean
    of the alignment under its wheels; a wave cos(Omega s) comes out as Re(H e^(i Omega s))
    with H = wheelbase_transfer(Omega, offsets). Values between stations are interpolated
    linearly; where a wheel is beyond either end the end value is held (np.interp)."""
    y = np.asarray(profile, dtype=float)
    ds = _positive(ds, "ds (m)")
    s = ds * np.arange(y.size)
    return np.mean([np.interp(s + dj, s, y) for dj in _offsets(offsets)], axis=0)


def alignment_curvature(alignment, ds: float) -> np.ndarray:
    """d^2 y / ds^2 (1/m) by central differences; second-order one-sided at the two ends.

    The lateral input of the car is v^2 times this curvature (added to the design curvature)."""
    y = np.asarray(alignment, dtype=float)
    ds = _positive(ds, "ds (m)")
    if y.size < 4:
        raise ParameterError("the curvature of an alignment needs at least 4 stations")
    out = np.empty_like(y)
    out[1:-1] = y[2:] - 2 * y[1:-1] + y[:-2]
    out[0] = 2 * y[0] - 5 * y[1] + 4 * y[2] - y[3]
    out[-1] = 2 * y[-1] - 5 * y[-2] + 4 * y[-3] - y[-4]
    return out / ds**2


def cross_level_angle(cross_level, contact_arm: float) -> np.ndarray:
    """Cross-level angle psi = cross_level / contact_arm (rad);
    contact_arm in m (b of the model)."""
    return np.asarray(cross_level, dtype=float) / _positive(contact_arm, "contact arm (m)")


def welch_psd(values, ds: float, *, segment_length: float = 2048.0):
    """Welch estimate (Hann, 50 % overlap) as (Omega in rad/m, one-sided S in m^2/(rad/m)).

    scipy returns S_f per cycle/m at f = Omega / (2 pi); S_Omega = S_f / (2 pi)."""
    from scipy.signal import welch

    y = np.asarray(values, dtype=float)
    ds = _positive(ds, "ds (m)")
    nper = 1 << max(int(math.ceil(math.log2(max(segment_length / ds, 2.0)))), 1)
    f, s_f = welch(y, fs=1.0 / ds, nperseg=min(nper, y.size), detrend="constant")
    return 2 * math.pi * f, s_f / (2 * math.pi)
