"""One-sided PSDs of track cross-level and alignment irregularities.

Conventions (SI inside, see docs/irregularities.md for sources and conversions):

- Spatial angular frequency (wavenumber) Omega in rad/m; wavelength lambda = 2 pi / Omega.
- One-sided PSD S(Omega) in m^2/(rad/m): the variance is the integral of S over
  0 < Omega < inf, and the variance in a wavelength band is the integral over that band.
- ``cross_level`` is the height of the right rail over the left rail at the contact points
  (m), signed like the track cant; ``alignment`` is the lateral offset of the track centre
  line (m), positive to the left, signed like the track curvature.

Spectra:

- ``fra``: FRA track classes 1-6 (Garg & Dukkipati table; A in cm^2 rad/m converted to
  m^2 rad/m, k = 0.25 multiplies both PSDs), plus a continuous class index in [1, 6].
- ``erri``: the ERRI B176 / DB "German" low- and high-disturbance spectra. Their published
  cross-level PSD is that of the cross-level *angle* (A_v / b^2 ...); it is converted to
  the height difference in m by the factor (2 b)^2, b = 0.75 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from railslosh.errors import ParameterError
from railslosh.quantities.inputs import PARAMETERS

KINDS = ("cross_level", "alignment")

#: Wavelength band in m (shortest, longest): EN 13848 D1-D3 together cover 3-150 m.
DEFAULT_BAND = (3.0, 150.0)

# ---------------------------------------------------------------------- FRA
#: FRA constant k multiplying both PSDs (dimensionless) and the cut-off wavenumber (rad/m).
K_FRA = 0.25
OMEGA_C_FRA = 0.8245
#: FRA class -> (A_v, A_a in cm^2 rad/m, Omega_s in rad/m); Garg & Dukkipati (1984), as
#: reproduced in vehicle-dynamics codes (see docs/irregularities.md for the two sources).
FRA_TABLE_CM: dict[int, tuple[float, float, float]] = {
    1: (1.2107, 3.3634, 0.6046),
    2: (1.0181, 1.2107, 0.9308),
    3: (0.6816, 0.4128, 0.8520),
    4: (0.5376, 0.3027, 1.1312),
    5: (0.2095, 0.0762, 0.8209),
    6: (0.0339, 0.0339, 0.4380),
}
CM2 = 1e-4  # m^2 per cm^2
FRA_TABLE: dict[int, tuple[float, float, float]] = {
    c: (a_v * CM2, a_a * CM2, om_s) for c, (a_v, a_a, om_s) in FRA_TABLE_CM.items()
}

# ---------------------------------------------------------------------- ERRI B176
OMEGA_C_ERRI = 0.8246
OMEGA_R_ERRI = 0.0206
OMEGA_S_ERRI = 0.4380
#: Half the distance between the contact points of the published cross-level spectrum (m).
B_ERRI = 0.75
#: The distance (m) that turns the published cross-level angle into the height difference
#: c = e psi: the car's contact arm (its default, 1.49 m), which turns c back into the angle
#: psi = c / e in the dynamics -- one value both ways, so a car of the default geometry rolls
#: by the published angle (with 2b = 1.5 m here, psi was 0.67 % too large; docs/irregularities.md)
CONTACT_DISTANCE_ERRI = PARAMETERS["contact_arm"].default
#: level -> (A_a, A_v) in m rad.
ERRI_TABLE: dict[str, tuple[float, float]] = {
    "low": (2.119e-7, 4.032e-7),
    "high": (6.125e-7, 1.080e-6),
}


def check_kind(kind: str) -> str:
    if kind not in KINDS:
        raise ParameterError(f"irregularity kind {kind!r} is not one of: {', '.join(KINDS)}")
    return kind


def check_band(band) -> tuple[float, float]:
    """Validate a wavelength band (shortest, longest) in m; returns it as floats."""
    try:
        lo, hi = (float(x) for x in band)
    except (TypeError, ValueError):
        raise ParameterError(
            f"band {band!r} must be two wavelengths in m (shortest longest)"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo <= 0 or hi <= 0:
        raise ParameterError(
            f"band wavelengths must be positive and finite, got {lo:g} and {hi:g} m"
        )
    if lo >= hi:
        raise ParameterError(
            f"band shortest wavelength {lo:g} m must be below the longest {hi:g} m"
        )
    return lo, hi


def band_omega(band) -> tuple[float, float]:
    """Wavenumber limits (rad/m), low to high, of a wavelength band (m): Omega = 2 pi / lambda."""
    lo, hi = check_band(band)
    return 2 * math.pi / hi, 2 * math.pi / lo


def _positive(omega):
    om = np.asarray(omega, dtype=float)
    return om, om > 0


class _Base:
    """Shared behaviour; subclasses define ``_alignment`` and ``_cross_level`` for omega > 0."""

    name: ClassVar[str]
    source: ClassVar[str]
    units: ClassVar[dict[str, str]] = {
        "omega": "rad/m",
        "psd": "m^2/(rad/m), one-sided: variance = integral of S over Omega > 0",
        "cross_level": "m, right rail over left rail at the contact points (signed like cant)",
        "alignment": "m, lateral offset of the track centre line, + = left",
    }

    def alignment(self, omega):
        """One-sided alignment PSD in m^2/(rad/m);
        0 where omega <= 0 (no mean, no negative Omega)."""
        om, pos = _positive(omega)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(pos, self._alignment(np.where(pos, om, 1.0)), 0.0)

    def cross_level(self, omega):
        """One-sided cross-level PSD in m^2/(rad/m); 0 where omega <= 0."""
        om, pos = _positive(omega)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(pos, self._cross_level(np.where(pos, om, 1.0)), 0.0)

    def psd(self, kind: str, omega):
        return (
            self.cross_level(omega) if check_kind(kind) == "cross_level" else self.alignment(omega)
        )

    def variance(self, kind: str, band=DEFAULT_BAND) -> float:
        """Variance (m^2) in a wavelength band (m): integral of S over the band's Omega range."""
        from scipy.integrate import quad

        check_kind(kind)
        w_lo, w_hi = band_omega(band)

        def integrand(u):  # Omega = e^u, dOmega = Omega du: smooth on a log axis
            om = math.exp(u)
            return float(self.psd(kind, om)) * om

        value, _ = quad(
            integrand, math.log(w_lo), math.log(w_hi), epsrel=1e-10, epsabs=0.0, limit=200
        )
        return value

    def rms(self, kind: str, band=DEFAULT_BAND) -> float:
        return math.sqrt(self.variance(kind, band))

    @property
    def label(self) -> str:
        raise NotImplementedError

    @property
    def metadata(self) -> dict:
        return {
            "spectrum": self.name,
            "level": self.level,
            "label": self.label,
            "source": self.source,
            "units": dict(self.units),
            "parameters": self.parameters,
        }


@dataclass(frozen=True)
class FraSpectrum(_Base):
    """FRA class spectrum; parameters in SI (A in m^2 rad/m, Omega in rad/m).

    S_a = k A_a Oc^2 / (O^2 (O^2 + Oc^2)),  S_c = 4 k A_v Oc^2 / ((O^2 + Oc^2)(O^2 + Os^2)).
    """

    level: float
    a_v: float
    a_a: float
    omega_s: float
    k: float = K_FRA
    omega_c: float = OMEGA_C_FRA
    name: ClassVar[str] = "fra"
    source: ClassVar[str] = (
        "FRA track classes 1-6 (Garg & Dukkipati 1984, Dynamics of Railway Vehicle Systems); "
        "A_v, A_a in cm^2 rad/m x 1e-4, k = 0.25, Omega_c = 0.8245 rad/m; one-sided in rad/m"
    )

    def _alignment(self, om):
        oc2 = self.omega_c**2
        return self.k * self.a_a * oc2 / (om**2 * (om**2 + oc2))

    def _cross_level(self, om):
        oc2 = self.omega_c**2
        return 4 * self.k * self.a_v * oc2 / ((om**2 + oc2) * (om**2 + self.omega_s**2))

    @property
    def label(self) -> str:
        return f"FRA class {self.level:g}"

    @property
    def parameters(self) -> dict:
        return {
            "A_v": self.a_v,
            "A_a": self.a_a,
            "Omega_s": self.omega_s,
            "k": self.k,
            "Omega_c": self.omega_c,
        }


@dataclass(frozen=True)
class ErriSpectrum(_Base):
    """ERRI B176 spectrum; A in m rad, Omega in rad/m, cross-level converted to m.

    S_a = A_a Oc^2 / ((O^2 + Or^2)(O^2 + Oc^2)),
    S_c = e^2 (A_v / b^2) Oc^2 O^2 / ((O^2 + Or^2)(O^2 + Oc^2)(O^2 + Os^2)),

    b = 0.75 m of the published formula, e the contact distance of the height conversion
    (:data:`CONTACT_DISTANCE_ERRI`, the contact arm that turns c back into the angle).
    """

    level: str
    a_a: float
    a_v: float
    omega_c: float = OMEGA_C_ERRI
    omega_r: float = OMEGA_R_ERRI
    omega_s: float = OMEGA_S_ERRI
    b: float = B_ERRI
    contact_distance: float = CONTACT_DISTANCE_ERRI
    name: ClassVar[str] = "erri"
    source: ClassVar[str] = (
        "ERRI B176 / DB low- and high-disturbance spectra; A_a, A_v in m rad, Omega_c = 0.8246, "
        "Omega_r = 0.0206, Omega_s = 0.4380 rad/m; cross-level angle PSD (A_v/b^2, b = 0.75 m) "
        "times e^2 (e = 1.49 m, the contact arm) gives the height difference in m; one-sided "
        "in rad/m"
    )

    def _den(self, om):
        return (om**2 + self.omega_r**2) * (om**2 + self.omega_c**2)

    def _alignment(self, om):
        return self.a_a * self.omega_c**2 / self._den(om)

    def cross_level_angle(self, omega):
        """Published cross-level PSD of the angle (rad^2/(rad/m)), b = half contact distance."""
        return self.cross_level(omega) / self.contact_distance**2

    def _cross_level(self, om):
        angle = (
            (self.a_v / self.b**2)
            * self.omega_c**2
            * om**2
            / (self._den(om) * (om**2 + self.omega_s**2))
        )
        return self.contact_distance**2 * angle

    @property
    def label(self) -> str:
        return f"ERRI B176 {self.level} disturbance"

    @property
    def parameters(self) -> dict:
        return {
            "A_a": self.a_a,
            "A_v": self.a_v,
            "Omega_c": self.omega_c,
            "Omega_r": self.omega_r,
            "Omega_s": self.omega_s,
            "b": self.b,
        }


# ---------------------------------------------------------------------- factories
def fra_parameters(class_index: float) -> tuple[float, float, float]:
    """(A_v, A_a, Omega_s) in SI for a continuous FRA class index in [1, 6].

    Between integer classes c and c+1 each parameter is log-linear in the index:
    p(c + t) = p_c^(1-t) p_(c+1)^t, 0 <= t < 1. Integer indices return the table exactly."""
    try:
        x = float(class_index)
    except (TypeError, ValueError):
        raise ParameterError(f"FRA class {class_index!r} is not a number in [1, 6]") from None
    if not (1.0 <= x <= 6.0):
        raise ParameterError(f"FRA class {x:g} is outside [1, 6]")
    if x == int(x):
        return FRA_TABLE[int(x)]
    lo = int(math.floor(x))
    t = x - lo
    a, b = FRA_TABLE[lo], FRA_TABLE[lo + 1]
    return tuple(
        math.exp((1 - t) * math.log(p) + t * math.log(q)) for p, q in zip(a, b, strict=True)
    )


def fra_spectrum(level) -> FraSpectrum:
    if isinstance(level, bool):
        raise ParameterError(f"FRA class {level!r} is not a number in [1, 6]")
    a_v, a_a, om_s = fra_parameters(level)
    return FraSpectrum(level=float(level), a_v=a_v, a_a=a_a, omega_s=om_s)


def erri_spectrum(level) -> ErriSpectrum:
    word = str(level).strip().lower()
    if word not in ERRI_TABLE:
        raise ParameterError(f"ERRI level {level!r} is not one of: {', '.join(ERRI_TABLE)}")
    a_a, a_v = ERRI_TABLE[word]
    return ErriSpectrum(level=word, a_a=a_a, a_v=a_v)


SPECTRA = {"fra": fra_spectrum, "erri": erri_spectrum}


def spectrum(name: str, level):
    """``spectrum("fra", 4)``, ``spectrum("fra", 3.5)``, ``spectrum("erri", "low")``."""
    key = str(name).strip().lower()
    if key not in SPECTRA:
        raise ParameterError(f"spectrum {name!r} is not one of: {', '.join(SPECTRA)}")
    return SPECTRA[key](level)
