"""The per-track option ``speed_limits`` checked without numpy (the configuration's checks
call it when the DAG is built; :mod:`railslosh.track.speed` applies it).  docs/speed.md."""

from __future__ import annotations

import math

from railslosh.errors import TrackError

#: highest limit (km/h) a track file may give (above any line's; the registry's speed cap)
MAX_LIMIT_KMH = 400.0

SPEED_LIMITS_WORDS = ("from_file", "none")
SPEED_LIMITS_ALLOWED = (
    "from_file (the file's limits), none (constant speed_kmh), a limit in km/h for the whole "
    "line, or a list of steps [[from_m, limit_kmh], ...] with from_m ascending from 0"
)


def _real(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def check_speed_limits_option(value, where: str) -> None:
    """TrackError naming ``where`` unless ``value`` is one of :data:`SPEED_LIMITS_ALLOWED`
    (no numpy: the configuration's checks call it)."""
    if value is None or value in SPEED_LIMITS_WORDS:
        return
    bad = f"{where}: {value!r} is not allowed; allowed: {SPEED_LIMITS_ALLOWED}"
    if _real(value):
        if not 0 < value <= MAX_LIMIT_KMH:
            raise TrackError(f"{where}: {value:g} km/h; a limit must be in (0, {MAX_LIMIT_KMH:g}]")
        return
    if not isinstance(value, list) or not value:
        raise TrackError(bad)
    last = -math.inf
    for i, step in enumerate(value):
        at = f"{where}[{i}]"
        if not (isinstance(step, list) and len(step) == 2 and all(_real(x) for x in step)):
            raise TrackError(f"{at}: {step!r} is not a step [from_m, limit_kmh] of two numbers")
        start, lim = step
        if i == 0 and start != 0:
            raise TrackError(f"{at}: the first step must start at 0 m, got {start:g} m")
        if start <= last:
            raise TrackError(f"{at}: from_m {start:g} m is not after {last:g} m")
        if not 0 < lim <= MAX_LIMIT_KMH:
            raise TrackError(f"{at}: {lim:g} km/h; a limit must be in (0, {MAX_LIMIT_KMH:g}]")
        last = start
