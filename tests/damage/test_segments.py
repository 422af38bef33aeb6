"""Segment sums from the streaming bins: against the former sparse-matrix implementation
(kept here as a private reference) and against the brute-force path from force histories."""

import numpy as np
import pytest
import scipy.sparse
from railslosh.damage.batch import SegmentPlan, axle_layout
from railslosh.damage.layout import AxleLayout
from railslosh.engine.stream import sum_into_targets
from railslosh.errors import ParameterError


def _sparse_reference(plan: SegmentPlan, bins: np.ndarray) -> np.ndarray:
    """The implementation before the segment windows: a (n_bins, n_segments) 0/1/2 matrix."""
    sps, m = plan.steps_per_segment, np.arange(plan.n_segments + 1)
    starts = plan.rail_first + m[:, None] * sps - plan.wheel_shift[None, :]
    edges = np.unique(starts)
    lo = np.searchsorted(edges, starts[:-1])
    hi = np.searchsorted(edges, starts[1:])
    rows, cols = [], []
    for s in range(plan.n_segments):
        for w in range(plan.layout.n_wheels):
            rng = np.arange(lo[s, w], hi[s, w])
            rows.append(rng)
            cols.append(np.full(rng.size, s))
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    S = scipy.sparse.csr_matrix(
        (np.ones(rows.size), (rows, cols)), shape=(len(edges) - 1, plan.n_segments)
    )
    out = S.T @ bins.reshape(-1, bins.shape[-1]).T
    return np.asarray(out).T.reshape(*bins.shape[:-1], plan.n_segments)


def _bins_of(plan, G):
    """Bins of per-station values G (..., K), as the engine accumulates them."""
    bins = np.zeros(G.shape[:-1] + (plan.n_bins,))
    sel = plan.bin_of_step >= 0
    np.add.at(np.moveaxis(bins, -1, 0), plan.bin_of_step[sel], np.moveaxis(G[..., sel], -1, 0))
    return bins


LAYOUTS = [
    axle_layout("paper"),
    axle_layout("tank-car"),
    axle_layout("tank-car", bogie_centre_spacing=3.0, axle_spacing=1.0),  # overlapping windows
    AxleLayout("odd", (-7.3, 0.0, 2.6)),
    AxleLayout("ahead", (1.5, 4.0)),
]


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: f"{lay.name}{lay.offsets}")
@pytest.mark.parametrize(
    "K, ds, length", [(1000, 0.5, 10.0), (4001, 0.5, 5.0), (777, 0.25, 2.5), (300, 1.0, 1.0)]
)
def test_segment_sums_equal_the_sparse_reference_and_brute_force(layout, K, ds, length):
    try:
        plan = SegmentPlan(K, ds, layout, length)
    except ParameterError:
        pytest.skip("track too short for this layout")
    rng = np.random.default_rng(K)
    G = rng.lognormal(0.0, 2.0, (5, 2, K))
    bins = _bins_of(plan, G)
    ref = _sparse_reference(plan, bins)
    got = sum_into_targets(bins, plan.bin_targets, plan.n_segments)
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0)
    # brute force from the per-station values (segments_from_history with exponent 1)
    n_w = layout.n_wheels
    for rail in (0, 1):
        hist = plan.segments_from_history(G[:, rail] * n_w, np.ones(5))
        np.testing.assert_allclose(got[:, rail], hist, rtol=1e-12, atol=0)


def test_segment_sums_keep_the_leading_shape_and_check_the_bins():
    plan = SegmentPlan(1000, 0.5, axle_layout("tank-car"), 10.0)
    bins = np.random.default_rng(0).random((2, 3, 2, plan.n_bins))
    got = sum_into_targets(bins, plan.bin_targets, plan.n_segments)
    assert got.shape == (2, 3, 2, plan.n_segments)
    np.testing.assert_allclose(got, _sparse_reference(plan, bins), rtol=1e-12)
    with pytest.raises(ValueError, match="targets must be"):
        sum_into_targets(bins[..., :-1], plan.bin_targets, plan.n_segments)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: f"{lay.name}{lay.offsets}")
def test_bin_targets_are_the_segment_windows(layout):
    """The map the streaming kernel applies (bin -> the segment it feeds, per wheel) sums the
    bins into the segments exactly as the sparse reference does."""
    plan = SegmentPlan(4001, 0.5, layout, 5.0)
    tgt = plan.bin_targets
    assert tgt.shape == (plan.n_bins, layout.n_wheels) and tgt.dtype == np.int64
    assert tgt.min() >= -1 and tgt.max() == plan.n_segments - 1
    # each segment gets steps_per_segment stations from every wheel
    stations = np.bincount(plan.bin_of_step[plan.bin_of_step >= 0], minlength=plan.n_bins)
    per_seg = np.zeros(plan.n_segments)
    for w in range(layout.n_wheels):
        ok = tgt[:, w] >= 0
        np.add.at(per_seg, tgt[ok, w], stations[ok])
    np.testing.assert_array_equal(per_seg, layout.n_wheels * plan.steps_per_segment)
    bins = np.random.default_rng(3).lognormal(0.0, 2.0, (4, 2, plan.n_bins))
    got = sum_into_targets(bins, tgt, plan.n_segments)
    np.testing.assert_allclose(got, _sparse_reference(plan, bins), rtol=1e-12, atol=0)
