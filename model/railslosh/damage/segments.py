"""Rail segments: which car-centre stations feed which rail segment, and the sums over them."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from railslosh.damage.layout import AxleLayout
from railslosh.errors import ParameterError


@dataclass(frozen=True)
class SegmentPlan:
    """Which car-centre stations feed which rail segment for a layout on a grid of K stations."""

    n_stations: int
    ds: float
    layout: AxleLayout
    segment_length: float

    def __post_init__(self):
        if not (np.isfinite(self.segment_length) and self.segment_length > 0):
            raise ParameterError("segment_length must be positive (m)")
        sps = self.segment_length / self.ds
        if abs(sps - round(sps)) > 1e-9 * max(1.0, sps) or round(sps) < 1:
            raise ParameterError(
                f"segment_length = {self.segment_length:g} m must be a whole multiple of "
                f"the track step ds = {self.ds:g} m"
            )
        if self.n_segments < 1:
            raise ParameterError(
                f"track of {self.n_stations} stations is too short for one "
                f"{self.segment_length:g} m segment "
                f"once every wheel of layout '{self.layout.name}' has passed"
            )

    @cached_property
    def wheel_shift(self) -> np.ndarray:
        return np.rint(np.asarray(self.layout.offsets) / self.ds).astype(np.int64)

    @property
    def steps_per_segment(self) -> int:
        return int(round(self.segment_length / self.ds))

    @property
    def rail_first(self) -> int:
        return int(self.wheel_shift.max())

    @property
    def rail_last(self) -> int:
        return int(self.n_stations - 1 + self.wheel_shift.min())

    @property
    def n_segments(self) -> int:
        return max(0, (self.rail_last - self.rail_first + 1) // self.steps_per_segment)

    def segment_start(self) -> np.ndarray:
        return (self.rail_first + np.arange(self.n_segments) * self.steps_per_segment) * self.ds

    @cached_property
    def _bins(self):
        """(bin_of_step, n_bins, windows): the bins are the runs of stations between
        consecutive window starts of all wheels; ``windows`` lists, per wheel, groups
        (s0, s1, b0, L) of consecutive segments s0 <= s < s1 whose windows are the L bins
        from b0 + (s - s0) L on (a wheel's windows are adjacent: a regular grid in the
        interior, a few irregular ones near the ends of the valid range)."""
        sps, m = self.steps_per_segment, np.arange(self.n_segments + 1)
        starts = self.rail_first + m[:, None] * sps - self.wheel_shift[None, :]  # (n_seg+1, n_w)
        edges = np.unique(starts)
        k = np.arange(self.n_stations)
        bin_of_step = np.searchsorted(edges, k, side="right").astype(np.int64) - 1
        bin_of_step[(k < edges[0]) | (k >= edges[-1])] = -1
        lo = np.searchsorted(edges, starts[:-1])  # (n_seg, n_w) first bin of each window
        hi = np.searchsorted(edges, starts[1:])
        windows = []
        for w in range(self.layout.n_wheels):
            length = hi[:, w] - lo[:, w]
            cut = np.flatnonzero(np.diff(length)) + 1
            bounds = np.r_[0, cut, self.n_segments]
            windows.append(
                tuple(
                    (int(a), int(b), int(lo[a, w]), int(length[a]))
                    for a, b in zip(bounds[:-1], bounds[1:], strict=True)
                )
            )
        return bin_of_step, len(edges) - 1, tuple(windows)

    @property
    def bin_of_step(self) -> np.ndarray:
        return self._bins[0]

    @property
    def n_bins(self) -> int:
        return self._bins[1]

    @cached_property
    def bin_targets(self) -> np.ndarray:
        """(n_bins, n_wheels) int64: the segment whose window of wheel w holds bin b, -1 if
        none: the sums of every segment's windows as a map, which the streaming kernel applies
        as it goes (``railslosh.engine.stream.stream(targets=...)``; the other paths sum the
        bins afterwards with :func:`railslosh.engine.stream.sum_into_targets`)."""
        out = np.full((self.n_bins, self.layout.n_wheels), -1, dtype=np.int64)
        for w, groups in enumerate(self._bins[2]):
            for s0, s1, b0, L in groups:
                out[b0 : b0 + (s1 - s0) * L, w] = np.repeat(np.arange(s0, s1), L)
        return out

    def segments_from_history(self, force: np.ndarray, exponent: np.ndarray) -> np.ndarray:
        """Brute-force path: force (N, K) -> segment damage (N, n_segments), one car."""
        n_w = self.layout.n_wheels
        r = np.arange(self.rail_first, self.rail_first + self.n_segments * self.steps_per_segment)
        e = np.asarray(exponent, dtype=float).reshape(-1, 1)
        D = np.zeros((force.shape[0], r.size))
        for shift in self.wheel_shift:
            D += (np.maximum(force[:, r - shift], 0.0) / n_w) ** e
        return D.reshape(force.shape[0], self.n_segments, self.steps_per_segment).sum(axis=-1)
