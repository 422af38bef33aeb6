"""Cant where the data has none: the design rule, and the cant deficiency and excess of a run.

Per-track option ``cant`` (docs/tracks.md, "Cant where the data has none"):

* ``from_file`` (default): the file's cant (zero where it has none: OSM, TTOBench);
* ``design_rule``: each curve gets the cant a designer would set for the line's design speed
  v_d (``design_speed_kmh``; without it on a track with speed limits, each curve's highest
  limit): the equilibrium cant less an allowed cant deficiency, capped,

      u = clip(E v_d^2 / (g R) - I_d, 0, u_max),    E = 1.5 m,  I_d = 0.100 m,  u_max = 0.160 m,

  R the curve's smallest radius; along the curve the cant follows the curvature,
  u(s) = u |kappa(s)| R, so it ramps linearly along a clothoid transition and is constant in
  the arc; a ramp steeper than 2.25 mm/m (a curve without transition) is extended outward at
  that gradient (the cant is then full at the tangent point and ramps on the straight);
* ``none``: zero cant.

E = 1.5 m is the reference distance of cant for standard gauge (EN 13803: cant is the height
difference of the rails over 1500 mm; 11.8 v^2/R in mm with v in km/h); the car's
``contact_arm`` (1.49 m) is what turns a cant into the plane's roll in the dynamics.

The cant deficiency of a run at speed v is I = E v^2 |kappa| / g - u (signed toward the
curve, the cant excess E_x = -I where negative): :func:`imbalance_statistics` gives, per run,
the maximum of each and the share of the line's stations above :data:`DEFICIENCY_LIMIT` and
:data:`EXCESS_LIMIT`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from railslosh.constants import GRAVITY, KMH
from railslosh.errors import TrackError

#: the options of the per-track ``cant``
CANT_OPTIONS = ("from_file", "design_rule", "none")
#: m, reference distance of cant for standard gauge (EN 13803)
REFERENCE_DISTANCE = 1.5
#: m, the design rule's cap: the maximum cant on lines with freight or mixed traffic
#: (EN 13803 / TSI INF 4.2.4.2: 160 mm for freight and mixed traffic, 180 mm passenger only)
MAX_DESIGN_CANT = 0.160
#: m, the cant deficiency the design rule leaves at the design speed (a margin below the
#: limit DEFICIENCY_LIMIT)
DESIGN_DEFICIENCY = 0.100
#: 1 (m/m), the steepest cant ramp the design rule lays (EN 13803's recommended 2.25 mm/m)
RAMP_GRADIENT = 2.25e-3
#: m, limit of cant deficiency of the outputs (EN 13803 for freight trains: 130 mm)
DEFICIENCY_LIMIT = 0.130
#: m, limit of cant excess of the outputs (EN 13803's recommended limit: 110 mm)
EXCESS_LIMIT = 0.110


def equilibrium_cant(curvature, speed) -> np.ndarray:
    """u_eq = E v^2 kappa / g (m, signed like kappa; v in m/s, E = 1.5 m)."""
    return REFERENCE_DISTANCE * np.asarray(speed, dtype=float) ** 2 * curvature / GRAVITY


def curve_cant(radius: float, design_speed: float) -> float:
    """The design rule's cant (m, >= 0) of a curve of smallest radius ``radius`` (m) at the
    design speed (m/s): clip(E v^2 / (g R) - I_d, 0, u_max)."""
    u = REFERENCE_DISTANCE * design_speed**2 / (GRAVITY * abs(radius)) - DESIGN_DEFICIENCY
    return float(min(max(u, 0.0), MAX_DESIGN_CANT))


def _limit_gradient(u: np.ndarray, ds: float, gradient: float) -> np.ndarray:
    """The smallest function >= u (u >= 0) whose slope is at most ``gradient``:
    max_j (u_j - gradient |s - s_j|), two passes."""
    out = u.copy()
    step = gradient * ds
    for k in range(1, out.size):
        out[k] = max(out[k], out[k - 1] - step)
    for k in range(out.size - 2, -1, -1):
        out[k] = max(out[k], out[k + 1] - step)
    return out


def design_rule_cant(track, design_speed_kmh: float, *, gradient: float = RAMP_GRADIENT):
    """Cant (K,) of ``track`` by the design rule at ``design_speed_kmh`` (module docstring);
    None: each curve at the highest speed limit of the track over it (``track.speed_limit``,
    :func:`curve_design_speeds`)."""
    k = np.asarray(track.curvature, dtype=float)
    st = np.asarray(track.station, dtype=float)
    up = np.zeros_like(k)  # cant of the left-hand curves (raising the right rail)
    down = np.zeros_like(k)
    speeds = (
        curve_design_speeds(track)
        if design_speed_kmh is None
        else [float(design_speed_kmh) * KMH] * len(track.curves)
    )
    for c, v in zip(track.curves, speeds, strict=True):
        sel = (st >= c.start) & (st <= c.end)
        u = curve_cant(c.min_radius, v) * np.abs(k[sel]) * c.min_radius
        if c.direction > 0:
            up[sel] = u
        else:
            down[sel] = u
    up = _limit_gradient(up, track.ds, gradient)
    down = _limit_gradient(down, track.ds, gradient)
    return up - down


def curve_design_speeds(track, where: str = "") -> list[float]:
    """The design speed (m/s) of each curve of a track with speed limits: the highest limit
    over the curve's stations (the line speed the designer canted it for).  A curve without
    any limit: TrackError asking for design_speed_kmh."""
    if track.speed_limit is None:
        raise TrackError(f"{where}cant: design_rule needs design_speed_kmh (the line's speed)")
    out = []
    for c in track.curves:
        sel = (track.station >= c.start) & (track.station <= c.end)
        lim = track.speed_limit[sel]
        if not np.isfinite(lim).any():
            raise TrackError(
                f"{where}cant: design_rule: the curve at {c.start:g}-{c.end:g} m has no speed "
                "limit; give design_speed_kmh (the line's speed)"
            )
        out.append(float(np.nanmax(lim)))
    return out


def apply_cant_option(track, cant: str = "from_file", design_speed_kmh=None, *, where=""):
    """The track with the cant of option ``cant`` (:data:`CANT_OPTIONS`); its
    ``cant_source`` says which cant it carries."""
    where = f"{where}: " if where else ""
    if cant not in CANT_OPTIONS:
        raise TrackError(f"{where}cant {cant!r} is not one of: {', '.join(CANT_OPTIONS)}")
    if cant == "from_file":
        if design_speed_kmh is not None:
            raise TrackError(f"{where}design_speed_kmh is only used with cant: design_rule")
        return track
    if cant == "none":
        if design_speed_kmh is not None:
            raise TrackError(f"{where}design_speed_kmh is only used with cant: design_rule")
        return replace(track, cant=np.zeros_like(track.curvature), cant_source="none")
    if design_speed_kmh is None and track.speed_limit is not None:
        speeds = np.array(curve_design_speeds(track, where)) / KMH
        u = design_rule_cant(track, None)
        span = f"{speeds.min():.0f}-{speeds.max():.0f} km/h" if speeds.size else "no curves"
        src = f"design_rule at each curve's speed limit ({span})"
        return replace(track, cant=u, cant_source=src)
    v = check_design_speed(design_speed_kmh, where)
    u = design_rule_cant(track, v)
    src = f"design_rule at {v:g} km/h"
    return replace(track, cant=u, cant_source=src)


def check_design_speed(value, where: str = "") -> float:
    """A design speed in km/h (> 0, finite); one clear line otherwise."""
    if value is None:
        raise TrackError(f"{where}cant: design_rule needs design_speed_kmh (the line's speed)")
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if isinstance(value, bool) or not (math.isfinite(v) and 0 < v <= 400):
        raise TrackError(f"{where}design_speed_kmh must be a speed in (0, 400] km/h, got {value!r}")
    return v


def imbalance_statistics(curvature, cant, speed, *, block: int = 256) -> dict[str, np.ndarray]:
    """Per run (speeds ``speed`` (N,) in m/s, or (N, K) at the stations of a speed profile):
    ``cant_deficiency_max``, ``cant_excess_max`` (m, 0 where there is none) and
    ``cant_deficiency_share``, ``cant_excess_share`` (the fraction of the stations above
    :data:`DEFICIENCY_LIMIT` / :data:`EXCESS_LIMIT`).

    At a station, d = E v^2 |kappa| / g - sigma u with sigma the side of the curve (the sign
    of kappa, of u on a straight): deficiency max(d, 0), excess max(-d, 0)."""
    k = np.asarray(curvature, dtype=float)
    u = np.asarray(cant, dtype=float)
    sigma = np.where(k != 0, np.sign(k), np.sign(u))
    a = REFERENCE_DISTANCE * np.abs(k) / GRAVITY  # d = a v^2 - b
    b = sigma * u
    v = np.atleast_1d(np.asarray(speed, dtype=float))
    per_station = v.ndim == 2  # (N, K): the speed at each station (a speed profile)
    n = v.shape[0]
    out = {name: np.empty(n) for name in _NAMES}
    for r0 in range(0, n, block):
        vv = v[r0 : r0 + block] if per_station else v[r0 : r0 + block, None]
        d = a[None, :] * vv**2 - b[None, :]
        out["cant_deficiency_max"][r0 : r0 + block] = np.maximum(d.max(axis=1), 0.0)
        out["cant_excess_max"][r0 : r0 + block] = np.maximum(-d.min(axis=1), 0.0)
        out["cant_deficiency_share"][r0 : r0 + block] = (d > DEFICIENCY_LIMIT).mean(axis=1)
        out["cant_excess_share"][r0 : r0 + block] = (-d > EXCESS_LIMIT).mean(axis=1)
    return out


_NAMES = ("cant_deficiency_max", "cant_excess_max", "cant_deficiency_share", "cant_excess_share")
