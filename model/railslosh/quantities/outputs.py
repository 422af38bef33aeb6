"""Registry of output quantities: what a run gives, per rail, with unit and meaning.

Two kinds of entries:

* a **measure** is computed from one cargo's results (:class:`MeasureContext`: segment
  damage, the static damage, force extremes, segment centres) and has shape (N, 2) per rail
  (or (N, 2, n_segments) for profiles);
* a **comparison** is computed from the sloshing cargo's measures and those of a reference
  cargo; it is registered once and stored as ``<name>_<reference>`` for every reference.

Adding an output quantity is one :func:`register` call (here for the built-in ones): it is
then computed by :mod:`railslosh.damage.batch`, written to ``runs.nc`` with its attributes,
accepted by the study configuration's ``outputs`` and can get sensitivity indices.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

RAILS = ("right", "left")
REFERENCES = ("frozen", "damped")
#: default unloading limit dQ/Q0 above which a run is flagged unsafe (EN 14363 / UIC 518)
UNLOADING_LIMIT = 0.6


@dataclass(frozen=True)
class MeasureContext:
    """One cargo's results for N runs: what measures are computed from."""

    segment_damage: np.ndarray  # (N, 2, n_seg) whole-train damage per segment (right, left)
    static_segment: np.ndarray  # (N,) damage of the static wheel load on one segment
    fmax: np.ndarray  # (N, 2) maximum side force per rail
    fmin: np.ndarray  # (N, 2) minimum side force per rail
    segment_centre: np.ndarray  # (n_seg,) m
    static_force: np.ndarray | None = None  # (N,) static side force W/2, N
    fmin_station: np.ndarray | None = None  # (N, 2) station of the minimum force, m
    static_gain: np.ndarray | None = None  # (N,) quasi-static dF_right / da, N per m/s^2
    unloading_limit: float = UNLOADING_LIMIT
    #: the track's curvature and cant (K,) and the runs' speeds, (N,) m/s or (N, K) at the
    #: stations (a speed profile), for the cant deficiency and excess (None: those are NaN)
    curvature: np.ndarray | None = None
    cant: np.ndarray | None = None
    speed: np.ndarray | None = None
    station: np.ndarray | None = None  # (K,) m, the stations of curvature and cant

    # Statistics along the segments that several measures share, each computed once (one
    # pass over segment_damage, or blocks of rows sorted in one buffer for the order statistics).

    @cached_property
    def elements(self):
        """The track's curves and straights (:func:`railslosh.track.curves.track_elements`),
        or None without the track's curvature."""
        if self.curvature is None or self.station is None:
            return None
        from railslosh.track.curves import track_elements

        return track_elements(self.station, self.curvature)

    @cached_property
    def element_damage(self) -> np.ndarray:
        """(N, 2, n_elements) the segment damage summed over each element's segments (a
        segment in the element holding its centre); NaN for an element without a whole
        segment, and all NaN without the track's curvature (one element)."""
        from railslosh.track.curves import element_of

        D = self.segment_damage
        el = self.elements
        n_el = 1 if el is None else len(el)
        out = np.full((*D.shape[:2], n_el), np.nan)
        if el is None or D.shape[2] == 0:
            return out
        which = element_of(el, self.segment_centre)  # non-decreasing: contiguous groups
        start = np.flatnonzero(np.r_[True, which[1:] != which[:-1]])
        out[:, :, which[start]] = np.add.reduceat(D, start, axis=2)
        return out

    @cached_property
    def cant_imbalance(self) -> dict:
        """Per run: the maximum cant deficiency and excess (m) and the share of the line's
        stations above their limits (:func:`railslosh.track.cant.imbalance_statistics`)."""
        from railslosh.track.cant import imbalance_statistics

        if self.curvature is None or self.cant is None or self.speed is None:
            nan = np.full(self.fmin.shape[0], np.nan)
            return dict.fromkeys(
                (
                    "cant_deficiency_max",
                    "cant_excess_max",
                    "cant_deficiency_share",
                    "cant_excess_share",
                ),
                nan,
            )
        speed = np.asarray(self.speed, dtype=float)
        n = self.fmin.shape[0]
        if speed.ndim == 2:  # per station: a speed profile
            return imbalance_statistics(
                self.curvature, self.cant, np.broadcast_to(speed, (n, speed.shape[1]))
            )
        return imbalance_statistics(self.curvature, self.cant, np.broadcast_to(speed, (n,)))

    @cached_property
    def segment_sum(self) -> np.ndarray:
        """(N, 2) sum over the segments."""
        return self.segment_damage.sum(axis=-1)

    @cached_property
    def segment_argmax(self) -> np.ndarray:
        """(N, 2) index of the segment with the maximum damage (the first one; a NaN if any)."""
        return np.argmax(self.segment_damage, axis=-1)

    @cached_property
    def segment_max(self) -> np.ndarray:
        """(N, 2) maximum over the segments (== ``np.max``, NaN if any is NaN)."""
        return np.take_along_axis(self.segment_damage, self.segment_argmax[..., None], axis=-1)[
            ..., 0
        ]

    @cached_property
    def _order(self) -> dict:
        return order_statistics(self.segment_damage, (50.0, 99.0), self.segment_max)

    @property
    def segment_min(self) -> np.ndarray:
        """(N, 2) minimum over the segments (== ``np.min``)."""
        return self._order["min"]

    def segment_percentile(self, q: float) -> np.ndarray:
        """(N, 2) percentile q over the segments, bit-identical to
        ``np.percentile(segment_damage, q, axis=-1)`` (50 and 99 computed together)."""
        if q not in self._order:
            self._order[q] = order_statistics(self.segment_damage, (q,), self.segment_max)[q]
        return self._order[q]


def _lerp(a, b, t: float):
    """numpy's linear interpolation of percentiles (``numpy.lib._function_base_impl._lerp``),
    operation for operation, for one weight t."""
    diff = b - a
    return b - diff * (1 - t) if t >= 0.5 else a + diff * t


#: rows of the working copy of :func:`order_statistics` (a few MiB, reused: a copy of the
#: whole array is a fresh allocation, whose page faults cost more than the sorting)
_BLOCK_BYTES = 1 << 22


def order_statistics(x: np.ndarray, qs, row_max: np.ndarray | None = None) -> dict:
    """Percentiles ``qs`` (numpy's default "linear" method) and the minimum along the last
    axis of ``x``: ``{q: (...), "min": (...)}``, bit-identical to ``np.percentile(x, q,
    axis=-1)`` and ``np.min(x, axis=-1)`` (the same order statistics, the same
    interpolation, operation for operation), from a block of rows at a time sorted in one
    reused working buffer.

    numpy's percentile copies the whole array, moves the axis and partitions it with several
    kth at once: ~6x slower here.  Sorting (numpy's vectorised sort) beats ``np.partition``
    with one kth at a time too, by ~3x on real damage profiles: their many equal segments
    (a straight track) slow numpy's introselect down.  ``row_max`` (``np.max`` along the
    axis, if known) marks the rows with NaN, whose results are NaN as numpy's."""
    x = np.asarray(x, dtype=float)
    shape, n = x.shape[:-1], x.shape[-1]
    if row_max is None:
        row_max = x.max(axis=-1)
    nan_rows = np.isnan(row_max)
    plan = []  # (q, i, i + 1, gamma) as numpy forms them
    for q in qs:
        vi = (n - 1) * np.true_divide(q, 100)
        i = int(np.floor(vi))
        if vi >= n - 1:  # numpy takes the last element (index -1) for both
            plan.append((q, n - 1, n - 1, vi - (-1)))
        else:
            plan.append((q, i, i + 1, vi - np.floor(vi)))
    rows = x.reshape(-1, n)
    R = rows.shape[0]
    step = max(1, min(R, _BLOCK_BYTES // (8 * max(n, 1))))
    buf = np.empty((step, n))
    index = sorted({0} | {k for _, i, j, _ in plan for k in (i, j)})
    value = {k: np.empty(R) for k in index}
    for r0 in range(0, R, step):
        r1 = min(R, r0 + step)
        c = buf[: r1 - r0]
        np.copyto(c, rows[r0:r1])
        c.sort(axis=-1)
        for k in index:
            value[k][r0:r1] = c[:, k]
    out = {}
    for q, i, j, gamma in plan:
        out[q] = _lerp(value[i], value[j], gamma).reshape(shape)
    out["min"] = value[0].reshape(shape)
    if nan_rows.any():
        for key in out:
            out[key] = np.where(nan_rows, np.nan, out[key])
    return out


@dataclass(frozen=True)
class OutputSpec:
    name: str
    units: str
    long_name: str
    compute: Callable
    kind: str = "measure"  # "measure" (ctx) | "comparison" (measures, reference measures)
    per_segment: bool = False  # a profile along the rail (dims run, rail, segment)
    per_rail: bool = True  # False: one value per run (dims run)
    #: one value per curve or straight of the track (dims run, rail, element)
    per_element: bool = False
    #: defined for a run whose wheels lift off (forces and safety measures); damage measures
    #: of such a run are NaN: the linear model does not hold past lift-off
    valid_after_lift_off: bool = False

    @property
    def analysable(self) -> bool:
        """Whether a study can take it as an output (one value per run and rail)."""
        return not (self.per_segment or self.per_element)


OUTPUTS: dict[str, OutputSpec] = {}


def register(spec: OutputSpec) -> OutputSpec:
    if spec.kind not in ("measure", "comparison"):
        raise ValueError(f"output kind must be 'measure' or 'comparison', got {spec.kind!r}")
    OUTPUTS[spec.name] = spec
    return spec


def measures() -> list[OutputSpec]:
    return [s for s in OUTPUTS.values() if s.kind == "measure"]


def comparisons() -> list[OutputSpec]:
    return [s for s in OUTPUTS.values() if s.kind == "comparison"]


def analysable_names(references=REFERENCES) -> list[str]:
    """Names a study can ask for: measures and ``<comparison>_<reference>``."""
    out = [s.name for s in measures() if s.analysable]
    for s in comparisons():
        if s.analysable:
            out += [f"{s.name}_{ref}" for ref in references]
    return out


def spec_of(name: str) -> OutputSpec:
    """The entry of a stored name (``sloshing_effect_damped`` -> ``sloshing_effect``)."""
    if name in OUTPUTS:
        return OUTPUTS[name]
    for ref in REFERENCES:
        base = name.removesuffix(f"_{ref}")
        if base != name and base in OUTPUTS and OUTPUTS[base].kind == "comparison":
            return OUTPUTS[base]
    raise KeyError(name)


def attrs_of(name: str) -> dict:
    s = spec_of(name)
    if s.kind == "comparison":
        ref = name.removeprefix(f"{s.name}_")
        return {"units": s.units, "long_name": s.long_name.format(reference=ref)}
    return {"units": s.units, "long_name": s.long_name}


# --- the built-in quantities (the order is the order of runs.nc) ------------------------


def _total(c: MeasureContext):
    return c.segment_sum


def _static_force(c: MeasureContext) -> np.ndarray:
    """(N, 1) static side force; NaN where the context does not know it."""
    if c.static_force is None:
        return np.full((c.fmin.shape[0], 1), np.nan)
    return np.asarray(c.static_force, dtype=float)[:, None]


_M = OutputSpec
for _spec in (
    _M(
        "damage_profile",
        "N^n",
        "rail damage per segment, sum over wheels and stations of (F/n_w)^n, whole train",
        lambda c: c.segment_damage,
        per_segment=True,
    ),
    _M(
        "hot_spot_ratio",
        "1",
        "maximum over minimum segment damage along the rail",
        lambda c: c.segment_max / c.segment_min,
    ),
    _M(
        "hot_spot_ratio_p99_p50",
        "1",
        "99th over 50th percentile of segment damage",
        lambda c: c.segment_percentile(99) / c.segment_percentile(50),
    ),
    _M(
        "hot_spot_station",
        "m",
        "centre station of the segment with the maximum damage",
        lambda c: c.segment_centre[c.segment_argmax],
    ),
    _M("damage_total", "N^n", "summed rail damage over the valid track, whole train", _total),
    _M(
        "damage_index",
        "1",
        "damage_total over the damage of the static wheel load on the same rail length",
        lambda c: _total(c) / (c.static_segment[:, None] * c.segment_damage.shape[-1]),
    ),
    _M(
        "peak_force",
        "N",
        "maximum side force along the track (all wheels of one side of one car)",
        lambda c: c.fmax,
        valid_after_lift_off=True,
    ),
    _M(
        "min_force",
        "N",
        "minimum side force along the track (all wheels of one side of one car)",
        lambda c: c.fmin,
        valid_after_lift_off=True,
    ),
    _M(
        "unloading_ratio",
        "1",
        "wheel unloading dQ/Q0 = 1 - min_force / static side force (1 or more: lift-off)",
        lambda c: 1.0 - c.fmin / _static_force(c),
        valid_after_lift_off=True,
    ),
    _M(
        "unloading_station",
        "m",
        "station of the largest wheel unloading (minimum force); from a streaming study, the "
        "centre of the segment with the least damage (10 m resolution)",
        lambda c: (
            c.fmin_station
            if c.fmin_station is not None
            else c.segment_centre[np.argmin(c.segment_damage, axis=-1)]
        ),
        valid_after_lift_off=True,
    ),
    _M(
        "lift_off",
        "1",
        "1 where the side's wheels lift off somewhere (force below 0), else 0",
        lambda c: (c.fmin < 0).astype(float),
        valid_after_lift_off=True,
    ),
    _M(
        "unsafe",
        "1",
        "1 where the wheel unloading exceeds the unloading limit (attribute unloading_limit)",
        lambda c: (1.0 - c.fmin / _static_force(c) > c.unloading_limit).astype(float),
        valid_after_lift_off=True,
    ),
    _M(
        "overturning_acceleration",
        "m s-2",
        "unbalanced lateral acceleration at which the inner wheels would lift off, from the "
        "quasi-static balance: (W/2) / (dF/da)",
        lambda c: (
            c.static_force / np.abs(c.static_gain)
            if c.static_gain is not None
            else np.full(c.fmin.shape[0], np.nan)
        ),
        per_rail=False,
        valid_after_lift_off=True,
    ),
    _M(
        "cant_deficiency_max",
        "m",
        "largest cant deficiency along the line at the run's speed, 1.5 v^2 |kappa| / g - cant "
        "(0 where the cant is never deficient)",
        lambda c: c.cant_imbalance["cant_deficiency_max"],
        per_rail=False,
        valid_after_lift_off=True,
    ),
    _M(
        "cant_deficiency_share",
        "1",
        "share of the line's stations whose cant deficiency exceeds 0.130 m (EN 13803, freight)",
        lambda c: c.cant_imbalance["cant_deficiency_share"],
        per_rail=False,
        valid_after_lift_off=True,
    ),
    _M(
        "cant_excess_max",
        "m",
        "largest cant excess along the line at the run's speed, cant - 1.5 v^2 |kappa| / g "
        "(0 where the cant is never in excess)",
        lambda c: c.cant_imbalance["cant_excess_max"],
        per_rail=False,
        valid_after_lift_off=True,
    ),
    _M(
        "cant_excess_share",
        "1",
        "share of the line's stations whose cant excess exceeds 0.110 m (EN 13803)",
        lambda c: c.cant_imbalance["cant_excess_share"],
        per_rail=False,
        valid_after_lift_off=True,
    ),
    _M(
        "sloshing_effect",
        "percent",
        "change of damage_total by sloshing against the '{reference}' reference cargo",
        lambda m, r: 100.0 * (m["damage_total"] / r["damage_total"] - 1.0),
        kind="comparison",
    ),
    _M(
        "damage_element",
        "N^n",
        "rail damage summed over each curve and straight of the track (element: its segments "
        "by their centres), whole train",
        lambda c: c.element_damage,
        per_element=True,
    ),
    _M(
        "element_sloshing_effect",
        "percent",
        "change of the damage of each curve and straight (damage_element) by sloshing against "
        "the '{reference}' reference cargo",
        lambda m, r: 100.0 * (m["damage_element"] / r["damage_element"] - 1.0),
        kind="comparison",
        per_element=True,
    ),
    _M(
        "peak_increment",
        "percent",
        "change of peak_force by sloshing against the '{reference}' reference cargo",
        lambda m, r: 100.0 * (m["peak_force"] / r["peak_force"] - 1.0),
        kind="comparison",
        valid_after_lift_off=True,
    ),
):
    register(_spec)
