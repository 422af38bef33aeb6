"""Excitation channel ``irregularity``: the random track geometry on top of the design track.

Two irregularities, on the track's station grid (docs/irregularities.md for the signs):

* cross-level c(s) (m, the right rail over the left one, signed like cant) rolls the track
  plane by psi = c / e about the rail-level centre line (e the contact arm).  In coordinates
  relative to that plane (docs/model.md, "Track irregularities") it enters twice: the
  in-plane gravity -g psi adds to the lateral acceleration (the cant term with u -> u + c),
  and the plane's roll acceleration psi'' = v^2 c''(s) / e drives the input
  ``track_roll_acceleration``;
* alignment y(s) (m, + = left, signed like curvature) adds its curvature: v^2 y''(s) on the
  lateral acceleration.

So three track signals, ``cross_level`` (m), ``cross_level_d2`` = c'' and ``alignment_d2``
= y'' (1/m), each sampled on the station grid and interpolated linearly between stations by
the first-order hold, like curvature and cant.  The transition matrices are exact for these
piecewise-linear inputs; against the smooth irregularity they are accurate to
O((Omega ds)^2) and converge as ds is halved (tested, tests/excitation).

An :class:`Irregularity` holds the arrays and their provenance; :func:`attach` puts it on a
track (an :class:`IrregularTrack`, which is a Track), whose channel :func:`signals` reads it.
:func:`from_spectrum` realises one from a spectrum spec (the second derivatives exact, term
by term of the random-phase sum), :func:`from_csv` from a measured file (second derivatives
by central differences on the file's stations, error (Omega h)^2 / 12 relative for a step h).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import numpy as np

from railslosh.constants import GRAVITY
from railslosh.errors import ParameterError, TrackError
from railslosh.excitation.irregularity import measured, realisation, spectra
from railslosh.track.geometry import Track

NAME = "irregularity"
#: the system inputs this channel drives
INPUTS = ("lateral_acceleration", "track_roll_acceleration")
#: the track signals it reads (from the irregularity attached to the track)
SIGNALS = ("cross_level", "cross_level_d2", "alignment_d2")
#: keys of a spectrum spec (``class`` and ``level`` are the same key)
SPEC_KEYS = ("spectrum", "class", "level", "band", "seed", "scale")


@dataclass(frozen=True, eq=False)
class Irregularity:
    """Cross-level and alignment (m) and their second derivatives in s (1/m) on a station grid
    0, ds, 2 ds, ...; ``derivatives`` says how the second derivatives were made, ``meta``
    where the irregularity comes from."""

    cross_level: np.ndarray
    alignment: np.ndarray
    cross_level_d2: np.ndarray
    alignment_d2: np.ndarray
    ds: float
    derivatives: str = "finite differences"
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        ds = float(self.ds)
        if not (math.isfinite(ds) and ds > 0):
            raise ParameterError(f"irregularity: ds must be positive and finite, got {self.ds!r}")
        object.__setattr__(self, "ds", ds)
        n = None
        for key in ("cross_level", "alignment", "cross_level_d2", "alignment_d2"):
            a = np.array(getattr(self, key), dtype=float)
            if a.ndim != 1 or a.size < 2 or (n is not None and a.size != n):
                raise ParameterError(
                    f"irregularity: {key} must be 1-D with one value per station "
                    f"(got shape {a.shape}{'' if n is None else f', expected {n}'})"
                )
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"irregularity: {key} contains NaN or infinite values")
            n = a.size
            a.setflags(write=False)
            object.__setattr__(self, key, a)

    @property
    def n_stations(self) -> int:
        return int(self.cross_level.size)


@dataclass(frozen=True, eq=False)
class IrregularTrack(Track):
    """A :class:`Track` with an :class:`Irregularity` on its station grid."""

    irregularity: Irregularity | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        irr = self.irregularity
        if irr is None:
            return
        if not isinstance(irr, Irregularity):
            raise ParameterError(
                "irregularity must be an Irregularity (railslosh.excitation.irregular)"
            )
        if irr.n_stations != self.n_stations or abs(irr.ds - self.ds) > 1e-9 * self.ds:
            raise ParameterError(
                f"track {self.name!r}: the irregularity has {irr.n_stations} stations at ds "
                f"{irr.ds:g} m, the track {self.n_stations} at ds {self.ds:g} m"
            )


def attach(track: Track, irregularity: Irregularity) -> IrregularTrack:
    """The track with ``irregularity`` attached (same grid; a new Track, the input unchanged)."""
    if not isinstance(track, Track):
        raise ParameterError("attach: track must be a railslosh Track")
    base = {f.name: getattr(track, f.name) for f in fields(Track)}
    return IrregularTrack(**base, irregularity=irregularity)


def irregularity_of(track) -> Irregularity | None:
    return getattr(track, "irregularity", None)


def signals(track) -> dict[str, np.ndarray]:
    irr = irregularity_of(track)
    if irr is None:
        raise ParameterError(
            f"excitation '{NAME}' needs an irregularity attached to the track "
            "(railslosh.excitation.irregular.attach, or prepare_batch(irregularity=...))"
        )
    return {
        "cross_level": irr.cross_level,
        "cross_level_d2": irr.cross_level_d2,
        "alignment_d2": irr.alignment_d2,
    }


def gains(p: dict[str, np.ndarray], v: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """Per-run gains (N,) of each (input, signal) pair; v in m/s, e = contact_arm:
    a += -(g/e) c + v^2 y'',  psi'' = (v^2/e) c''."""
    e = p["contact_arm"]
    s = p.get("irregularity_scale", 1.0)  # the study's factor on the amplitude
    return {
        ("lateral_acceleration", "cross_level"): -(GRAVITY / e) * s,
        ("track_roll_acceleration", "cross_level_d2"): v**2 / e * s,
        ("lateral_acceleration", "alignment_d2"): v**2 * s,
    }


# ---------------------------------------------------------------------- making one
def _no_filter(offsets) -> bool:
    return offsets is None or np.all(np.asarray(offsets, dtype=float) == 0.0)


def second_derivative(station, values) -> np.ndarray:
    """d^2 y / ds^2 (1/m) on increasing stations: on a uniform grid
    :func:`realisation.alignment_curvature` (central differences, second-order one-sided ends);
    on a non-uniform one the three-point formula 2 (y'_+ - y'_-) / (h_+ + h_-), the ends taking
    their neighbours' values."""
    s = np.asarray(station, dtype=float)
    y = np.asarray(values, dtype=float)
    h = np.diff(s)
    if y.size < 4 or y.size != s.size or np.any(h <= 0):
        raise ParameterError("a second derivative needs >= 4 increasing stations, one value each")
    if np.max(np.abs(h - h.mean())) <= 1e-9 * h.mean():
        return realisation.alignment_curvature(y, float(h.mean()))
    slope = np.diff(y) / h
    out = np.empty_like(y)
    out[1:-1] = 2 * np.diff(slope) / (h[1:] + h[:-1])
    out[0], out[-1] = out[1], out[-2]
    return out


def _filtered(arrays, ds, offsets):
    if _no_filter(offsets):
        return arrays
    return [realisation.wheelbase_average(a, ds, offsets) for a in arrays]


def _spec(spec: Mapping):
    if not isinstance(spec, Mapping):
        raise ParameterError(
            "an irregularity spectrum spec must be a mapping {spectrum, class, band, seed, scale}"
        )
    unknown = set(spec) - set(SPEC_KEYS)
    if unknown:
        raise ParameterError(
            f"irregularity spec: unknown keys {sorted(unknown)}; allowed: {', '.join(SPEC_KEYS)}"
        )
    for key in ("spectrum", "seed"):
        if key not in spec:
            raise ParameterError(f"irregularity spec: '{key}' is required")
    if ("class" in spec) == ("level" in spec):
        raise ParameterError("irregularity spec: give exactly one of 'class' and 'level'")
    level = spec.get("class", spec.get("level"))
    band = spectra.check_band(spec.get("band", spectra.DEFAULT_BAND))
    return (
        spectra.spectrum(spec["spectrum"], level),
        band,
        realisation.check_seed(spec["seed"]),
        float(spec.get("scale", 1.0)),
    )


def from_spectrum(track: Track, spec: Mapping, *, offsets=None) -> Irregularity:
    """Realise cross-level and alignment for ``track`` from a spectrum spec, e.g.
    ``{"spectrum": "fra", "class": 4, "band": [3, 150], "seed": 7, "scale": 1.0}``
    (:func:`realisation.realise`: the same arrays as ``railslosh irregularity generate``).

    The second derivatives are exact at the stations (the random-phase sum differentiated
    term by term).  ``offsets`` (m) averages both channels over the wheel positions in the
    spectral domain (exact); ``None``, or the ``paper`` layout's single contact point (0,),
    is no filter: the car feels the irregularity at one point."""
    sp, band, seed, scale = _spec(spec)
    off = None if _no_filter(offsets) else offsets
    kw = dict(length=track.length, ds=track.ds, seed=seed, band=band, scale=scale, offsets=off)
    c, c2 = realisation.realise_derivatives(sp, "cross_level", **kw)
    y, y2 = realisation.realise_derivatives(sp, "alignment", **kw)
    lo, hi = band
    meta = {
        "source": "spectrum",
        "spectrum": sp.name,
        "level": sp.level,
        "label": sp.label,
        "band": (lo, hi),
        "seed": seed,
        "scale": scale,
        "n_fft": realisation.fft_length(track.n_stations, track.ds, band),
        "wheel_offsets": None if off is None else list(map(float, off)),
    }
    return Irregularity(c, y, c2, y2, track.ds, "spectral", meta)


def from_csv(track: Track, path, *, offsets=None) -> Irregularity:
    """A measured ``station,cross_level,alignment`` CSV (:mod:`measured`): the second
    derivatives by differences on the file's own stations, then all four resampled linearly
    onto the track's grid (which the file must cover).  Differencing after resampling would
    not do: the kinks of the linear interpolant would dominate the second difference.
    ``offsets`` averages over the wheel positions on the track's grid."""
    prof = measured.read_irregularity_csv(path)
    on_grid = measured.resample(prof, track.station, where=str(path))
    grid = np.clip(track.station, prof.station[0], prof.station[-1])
    d2 = [
        np.interp(grid, prof.station, second_derivative(prof.station, a))
        for a in (prof.cross_level, prof.alignment)
    ]
    arrays = _filtered([on_grid.cross_level, on_grid.alignment, *d2], track.ds, offsets)
    meta = {
        "source": str(path),
        **{k: v for k, v in prof.meta.items() if k != "source"},
        "wheel_offsets": None if _no_filter(offsets) else list(map(float, offsets)),
    }
    return Irregularity(*arrays, track.ds, "finite differences", meta)


def irregularity_for(track: Track, source, *, offsets=None) -> Irregularity:
    """An :class:`Irregularity` from a spectrum spec (mapping), a CSV path, or itself."""
    if isinstance(source, Irregularity):
        return source
    if isinstance(source, Mapping):
        return from_spectrum(track, source, offsets=offsets)
    if isinstance(source, str) or hasattr(source, "__fspath__"):
        return from_csv(track, source, offsets=offsets)
    raise TrackError(
        f"irregularity {source!r}: expected a spectrum spec, a CSV path or an Irregularity"
    )


def profile_signals(track) -> dict[str, tuple[np.ndarray, str]]:
    """At variable speed also the slopes of cross-level and alignment (the v' terms of
    psi'' = (v^2 c'' + v' c') / e and of the alignment's v^2 y'' + v' y'): central differences
    interpolated linearly, like c'' and y'' (smooth signals; they enter the state here)."""
    from railslosh.excitation.cant_roll import slope

    irr = irregularity_of(track)
    out = {k: (v, "linear") for k, v in signals(track).items()}
    out["cross_level_slope_smooth"] = (slope(irr.cross_level, track.ds), "linear")
    out["alignment_slope"] = (slope(irr.alignment, track.ds), "linear")
    return out


def speed_terms(p: dict[str, np.ndarray]) -> dict[tuple[str, str], tuple]:
    """c0 + c1 v + c2 v^2 + c3 v' of each (input, signal) pair: a += -(g/e) c + v^2 y'' + v' y',
    psi'' = (v^2 c'' + v' c') / e."""
    e = p["contact_arm"]
    s = p.get("irregularity_scale", 1.0)
    return {
        ("lateral_acceleration", "cross_level"): (-(GRAVITY / e) * s, 0.0, 0.0, 0.0),
        ("track_roll_acceleration", "cross_level_d2"): (0.0, 0.0, s / e, 0.0),
        ("lateral_acceleration", "alignment_d2"): (0.0, 0.0, s, 0.0),
        ("track_roll_acceleration", "cross_level_slope_smooth"): (0.0, 0.0, 0.0, s / e),
        ("lateral_acceleration", "alignment_slope"): (0.0, 0.0, 0.0, s),
    }
