"""Beyond the paper: the reproduction on irregular track (railslosh.paper.beyond).

Physics the numbers must show, not the numbers themselves: zero amplitude is the smooth
track, irregularities raise the damage and the hot-spot ratio on average, the better track
scatters less, the wheelbase filter has its zero where the bogies cancel, and a realisation
with lift-off is left out and counted.
"""

from pathlib import Path

import numpy as np
import pytest
from railslosh.damage.layout import axle_layout
from railslosh.excitation.irregularity.realisation import wheelbase_transfer
from railslosh.paper import beyond
from railslosh.paper.scenarios import scenario_grid
from railslosh.paper.settings import DAMPINGS, LAWS, SPEEDS_KMH

ROOT = Path(__file__).resolve().parents[2]
TRACK = ROOT / "tracks" / "paper-path.yaml"
HOT = "hot_spot_ratio_sloshing"
CELLS = [(v, n) for v in SPEEDS_KMH for n in LAWS]


@pytest.fixture(scope="module")
def st():
    """The section's study: both classes, the 32 fixed seeds, the paper's three speeds."""
    return beyond.study(TRACK)


def _valid_spreads(st, name):
    for c in beyond.CLASSES:
        for v, n in CELLS:
            s = st.spread(name, c, v, n)
            if s.n_valid:
                yield c, v, n, s


def test_the_realisations_are_the_fixed_seeds(st):
    assert list(st.grid["seed"].values) == list(range(1, 33))
    assert list(st.grid["class"].values) == [4, 6]
    assert st.band == (3.0, 150.0)
    assert st.meta["wheel_offsets"] == axle_layout("tank-car").offsets
    assert st.meta["damage_layout"] == "paper"


def test_zero_amplitude_is_the_smooth_track():
    # the irregularity channel at zero amplitude adds nothing: every number is the smooth one
    z = beyond.study(TRACK, seeds=(1, 2), scale=0.0)
    for name in (HOT, "sloshing_effect", "damage_total_sloshing", "min_force_damped"):
        smooth = z.smooth[name].values
        for c in beyond.CLASSES:
            got = z.grid[name].sel(**{"class": c}).values
            np.testing.assert_allclose(got, np.broadcast_to(smooth, got.shape), rtol=1e-9)
    for v, n in CELLS:
        s = z.spread(HOT, 4, v, n)
        assert s.n_valid == 2
        assert s.mean == pytest.approx(z.smooth_value(HOT, v, n), rel=1e-9)
        assert s.low == pytest.approx(s.high, rel=1e-12)


def test_smooth_column_is_the_paper_tables_value(st):
    g = scenario_grid(TRACK, SPEEDS_KMH, [DAMPINGS["medium"]], LAWS, reference_ratios=False)
    for v, n in CELLS:
        where = dict(speed=v, damping=DAMPINGS["medium"], law=n, rail="right")
        assert st.smooth_value(HOT, v, n) == pytest.approx(
            float(g["hot_spot_ratio"].sel(**where)), rel=1e-9
        )
        assert st.smooth_value("sloshing_effect", v, n) == pytest.approx(
            float(g["sloshing_effect_damped"].sel(**where)), rel=1e-6, abs=1e-9
        )


def test_irregularities_raise_the_mean_damage(st):
    # zero-mean force scatter X on a force F > 0: E[(F + X)^n] >= F^n for n >= 1 (Jensen),
    # segment by segment, so the summed damage rises on average
    for c, v, n, s in _valid_spreads(st, "damage_total_sloshing"):
        assert s.mean > st.smooth_value("damage_total_sloshing", v, n), (c, v, n)


def test_irregularities_raise_the_mean_hot_spot_ratio(st):
    # the largest of ~250 scattered segment damages over the smallest: the scatter pushes the
    # maximum up and the minimum down (see the report's section for why this is not a theorem)
    for c, v, n, s in _valid_spreads(st, HOT):
        assert s.mean >= st.smooth_value(HOT, v, n), (c, v, n)


@pytest.mark.parametrize("name", [HOT, "sloshing_effect"])
def test_the_range_brackets_the_mean(st, name):
    for c, v, n, s in _valid_spreads(st, name):
        assert s.low <= s.mean <= s.high, (c, v, n)


@pytest.mark.parametrize("name", [HOT, "sloshing_effect"])
def test_the_better_track_scatters_less(st, name):
    # class 6 has smaller amplitudes at every wavelength than class 4
    for v, n in CELLS:
        a, b = st.spread(name, 6, v, n), st.spread(name, 4, v, n)
        assert a.width < b.width, (v, n)


def test_unloading_grows_with_roughness(st):
    for v in SPEEDS_KMH:
        smooth = beyond._max_unloading(st.smooth.sel(speed=v))
        m6, m4 = (
            beyond._max_unloading(st.grid.sel(**{"class": c}, speed=v)).mean() for c in (6, 4)
        )
        assert smooth < m6 < m4, v


def test_the_bogie_filter_zero():
    off = axle_layout("tank-car").offsets
    zero = beyond.bogie_zero(off)
    assert zero == pytest.approx(2 * 12.4)
    assert abs(wheelbase_transfer(2 * np.pi / zero, off)) < 1e-12
    assert abs(wheelbase_transfer(2 * np.pi / 150.0, off)) > 0.9  # long waves pass


# ----------------------------------------------------------------------------- lift-off


def test_spread_leaves_out_and_counts():
    values = np.array([1.0, 2.0, 3.0, 100.0, np.nan])
    valid = np.array([True, True, True, False, True])
    s = beyond.spread(values, valid)
    assert (s.n_valid, s.n_total, s.n_lifted) == (3, 5, 2)  # the NaN is not valid either
    assert s.mean == pytest.approx(2.0)
    assert (s.low, s.high) == pytest.approx(tuple(np.percentile([1.0, 2.0, 3.0], [5, 95])))
    assert s.flagged and s.lifted_share == pytest.approx(0.4)
    assert "(3 of 5 valid)" in s.text()
    none = beyond.spread(values, np.zeros(5, bool))
    assert none.n_valid == 0 and np.isnan(none.mean) and "0 of 5 valid" in none.text()
    assert not beyond.spread([1.0, 2.0]).flagged


def test_a_realisation_with_lift_off_is_left_out_and_counted():
    # amplified FRA 4 track at 70 km/h: some realisations lift a wheel off, some do not
    st = beyond.study(TRACK, [70.0], classes=(4,), seeds=range(1, 9), scale=1.3)
    g = st.grid.sel(**{"class": 4}, speed=70.0, law=4)
    fmin = np.minimum(
        g["min_force_sloshing"].min("rail").values, g["min_force_damped"].min("rail").values
    )
    lifted = fmin <= 0
    assert 0 < lifted.sum() < lifted.size, "the scale no longer gives a mixed cell"
    np.testing.assert_array_equal(g["lifted"].values, lifted)
    for name in (HOT, "sloshing_effect"):
        s = st.spread(name, 4, 70.0, 4)
        assert s.n_valid == (~lifted).sum() and s.n_lifted == lifted.sum()
        assert s.mean == pytest.approx(g[name].sel(rail="right").values[~lifted].mean())
        assert s.flagged
    table, safety = beyond.tables(st, speeds=[70.0])
    assert f"({(~lifted).sum()} of {lifted.size} valid)" in table
    assert f"{lifted.sum()} of {lifted.size}" in safety
