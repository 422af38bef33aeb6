"""Tests of railslosh.vehicle.sloshing: geometry, the sloshing eigen-solver, modal masses,
the table."""

import math

import numpy as np
import pytest
from railslosh.errors import ParameterError
from railslosh.vehicle.sloshing import (
    TABLE_NODES,
    ModalPendulum,
    centroid_distance,
    fill_level_from_half_angle,
    modal_pendulum,
    pendulum_table,
    segment_half_angle,
    sloshing_modes,
    sloshing_modes_ritz,
    total_sloshing_mass_fraction,
)
from scipy.optimize import brentq

FILLS = [0.1, 0.3, 0.5, 0.7, 0.9]

# ------------------------------------------------------------------------- geometry


def test_half_angle_and_centroid_at_half_fill():
    assert segment_half_angle(0.5) == pytest.approx(math.pi / 2, abs=1e-15)
    assert centroid_distance(0.5, 1.0) == pytest.approx(4.0 / (3.0 * math.pi), rel=1e-14)
    assert centroid_distance(0.5, 1.7) == pytest.approx(4.0 * 1.7 / (3.0 * math.pi), rel=1e-14)


def test_half_angle_against_brentq():
    for f in [1e-6, 0.01, 0.2, 0.45, 0.8, 0.999]:
        ref = brentq(
            lambda a, f=f: (2 * a - math.sin(2 * a)) / (2 * math.pi) - f,
            1e-9,
            math.pi,
            xtol=1e-15,
            rtol=1e-15,
        )
        assert segment_half_angle(f) == pytest.approx(ref, rel=1e-13)


def test_round_trip_fill_angle_fill():
    f = np.array([1e-14, 1e-10, 1e-6, 1e-3, 0.05, 0.3, 0.5, 0.7, 0.95, 0.999, 1 - 1e-6, 1 - 1e-10])
    back = fill_level_from_half_angle(segment_half_angle(f))
    assert np.max(np.abs(back - f)) < 1e-12
    assert np.max(np.abs(back / f - 1.0)) < 1e-13  # relative, even for tiny fills
    fine = np.linspace(1e-4, 1 - 1e-4, 2001)
    assert np.max(np.abs(fill_level_from_half_angle(segment_half_angle(fine)) - fine)) < 1e-14


def test_geometry_is_vectorised():
    f = np.full((3, 4), 0.5)
    assert segment_half_angle(f).shape == (3, 4)
    assert centroid_distance(f, 2.0).shape == (3, 4)
    assert centroid_distance(0.5, np.array([1.0, 2.0])).shape == (2,)
    assert isinstance(segment_half_angle(0.3), float)


def test_centroid_limits():
    # f -> 0: the centroid goes to the wall; f -> 1: to the axis, r_d ~ r (1 - f) / f
    assert centroid_distance(1e-9, 1.0) == pytest.approx(1.0, abs=1e-5)
    for eps, tol in [(1e-3, 1e-2), (1e-6, 1e-4), (1e-9, 1e-6)]:
        assert centroid_distance(1 - eps, 1.0) == pytest.approx(eps, rel=tol)
    rd = centroid_distance(np.linspace(0.01, 0.99, 99), 1.0)
    assert np.all(np.diff(rd) < 0)


# -------------------------------------------------------------------- eigen-solver


def test_half_full_literature_value():
    # McIver (1989); Faltinsen & Timokha (2009): lambda_1 = 1.3557 for the half-full tank
    lam, frac = sloshing_modes(0.5)
    assert lam[0] == pytest.approx(1.3557, abs=5e-5)
    assert lam[0] == pytest.approx(1.3557269470957, rel=1e-11)  # this solver, converged
    assert np.all(np.diff(lam) > 0)


def test_small_fill_limit_mass_in_a_bowl():
    # f -> 0: a small mass sliding in a circular bowl, omega^2 = g / r
    assert sloshing_modes(0.01, 1)[0][0] == pytest.approx(1.0, rel=0.02)
    lam, frac = sloshing_modes(1e-6, 1)
    assert lam[0] == pytest.approx(1.0, rel=1e-4)
    assert frac[0] == pytest.approx(1.0, rel=1e-3)
    alpha = segment_half_angle(1e-4)
    lam = sloshing_modes(1e-4, 1)[0][0]
    assert (lam - 1.0) / alpha**2 == pytest.approx(0.1, rel=1e-3)  # lambda_1 ~ 1 + alpha^2/10


def test_full_limit_frequency_grows():
    lam = [sloshing_modes(f, 1)[0][0] for f in [0.5, 0.9, 0.99, 0.999, 0.99999]]
    assert np.all(np.diff(lam) > 0)
    assert lam[-1] > 50
    # lambda_1 sin(alpha) tends to a constant (~2.006, an aperture problem)
    mu = sloshing_modes(1 - 1e-9, 1)[0][0] * math.sin(segment_half_angle(1 - 1e-9))
    assert mu == pytest.approx(2.0061, abs=1e-3)


@pytest.mark.parametrize("f", [1e-4, 0.05, 0.5, 0.95, 0.9999])
def test_solver_converges_with_resolution(f):
    lam, frac = sloshing_modes(f, 5)
    lam2, frac2 = sloshing_modes(f, 5, n_basis=400)
    lam3, frac3 = sloshing_modes(f, 5, strip_half_length=24.0)
    for other_lam, other_frac in [(lam2, frac2), (lam3, frac3)]:
        assert np.max(np.abs(other_lam / lam - 1)) < 1e-10
        assert np.max(np.abs(other_frac - frac)) < 1e-10
    # a coarse solve is already close: the convergence is spectral
    coarse_lam, coarse_frac = sloshing_modes(f, 1, n_basis=60, strip_half_length=12.0)
    assert coarse_lam[0] == pytest.approx(lam[0], rel=1e-6)
    assert coarse_frac[0] == pytest.approx(frac[0], rel=1e-6)


@pytest.mark.parametrize("f", [0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.98])
def test_independent_ritz_method_agrees(f):
    lam, frac = sloshing_modes(f, 2)
    lam_r, frac_r = sloshing_modes_ritz(f, 2)
    assert np.max(np.abs(lam_r / lam - 1)) < 1e-6
    assert np.max(np.abs(frac_r / frac - 1)) < 1e-5
    assert np.all(lam_r >= lam * (1 - 1e-12))  # Rayleigh-Ritz gives upper bounds


# -------------------------------------------------------------------- modal masses


def test_mass_fraction_range_and_trend():
    fills = np.linspace(0.02, 0.98, 25)
    m1 = np.array([sloshing_modes(f, 1)[1][0] for f in fills])
    assert np.all((m1 > 0) & (m1 <= 1))
    assert np.all(np.diff(m1) < 0)
    assert sloshing_modes(1e-5, 1)[1][0] > 0.999
    assert sloshing_modes(0.5, 1)[1][0] == pytest.approx(0.5691558083, rel=1e-9)


@pytest.mark.parametrize("f", [0.05, 0.5, 0.9])
def test_sum_rules(f):
    lam, frac = sloshing_modes(f, 20)
    rd = centroid_distance(f, 1.0)
    total = total_sloshing_mass_fraction(f)
    # sum_n m_n <= total <= 1 (the rest is the rigid, impulsive part), partial sums rise to it
    assert 0 < total < 1
    partial = np.cumsum(frac)
    assert np.all(partial < total)
    assert total - partial[-1] < 3e-3 * total
    # static moment: sum_n m_n l_n = m r_d, i.e. sum_n (m_n/m) / lambda_n = r_d / r
    moment = np.cumsum(frac / lam) / rd
    assert np.all(np.diff(moment) > 0)
    assert np.all(moment < 1 + 1e-12)
    assert 1 - moment[-1] < 1e-4
    assert 1 - moment[0] < 0.04  # the first mode alone carries > 96 %


def test_first_mode_moment_ratio_across_fill():
    ratio = []
    for f in [0.001, 0.1, 0.5, 0.9, 0.999]:
        lam, frac = sloshing_modes(f, 1)
        ratio.append(frac[0] / lam[0] / centroid_distance(f, 1.0))
    assert ratio == pytest.approx([0.999998, 0.998937, 0.989168, 0.966686, 0.942894], abs=2e-6)


def test_total_mass_fraction_limits():
    assert total_sloshing_mass_fraction(1e-6) == pytest.approx(1.0, abs=1e-3)
    assert total_sloshing_mass_fraction(0.5) == pytest.approx(0.594715265, rel=1e-8)
    assert total_sloshing_mass_fraction(0.999) < 0.02


# ------------------------------------------------------------------ modal pendulum


def test_table_against_direct_solves_between_nodes():
    table = pendulum_table()
    assert table.half_angle.shape == (TABLE_NODES,)
    a = np.sort(table.half_angle)
    mids = 0.5 * (a[1:] + a[:-1])
    f = fill_level_from_half_angle(mids[::3])
    pend = modal_pendulum(f)
    for i, fi in enumerate(f):
        lam, frac = sloshing_modes(fi, 1)
        assert pend.frequency_parameter[i] == pytest.approx(lam[0], rel=1e-10)
        assert pend.mass_fraction[i] == pytest.approx(frac[0], rel=1e-10)
        assert pend.length_ratio[i] == pytest.approx(1.0 / lam[0], rel=1e-10)


@pytest.mark.parametrize("f", [1e-8, 0.003, 0.011, 0.2345, 0.5, 0.876, 0.9903, 1 - 1e-7])
def test_table_accurate_at_extremes(f):
    lam, frac = sloshing_modes(f, 1)
    pend = modal_pendulum(f)
    assert float(pend.frequency_parameter) == pytest.approx(lam[0], rel=1e-9)
    assert float(pend.mass_fraction) == pytest.approx(frac[0], rel=1e-9)


def test_modal_pendulum_limits_and_values():
    low = modal_pendulum(1e-9)
    assert float(low.mass_fraction) == pytest.approx(1.0, abs=1e-5)
    assert float(low.length_ratio) == pytest.approx(1.0, abs=1e-6)
    half = modal_pendulum(0.5)
    assert float(half.frequency_parameter) == pytest.approx(1.3557269471, rel=1e-9)
    assert float(half.length_ratio) == pytest.approx(1 / 1.3557269471, rel=1e-9)
    assert float(half.mass_fraction) == pytest.approx(0.5691558083, rel=1e-9)
    high = modal_pendulum(np.array([0.99, 0.999, 0.9999]))
    assert np.all(np.diff(high.frequency_parameter) > 0)
    assert np.all(np.diff(high.mass_fraction) < 0)


def test_modal_pendulum_shapes_and_values():
    assert isinstance(modal_pendulum(0.5), ModalPendulum)
    assert modal_pendulum(0.5).frequency_parameter.shape == ()
    p = modal_pendulum(np.full((3, 4), 0.4))
    for field in (p.frequency_parameter, p.mass_fraction, p.length_ratio):
        assert field.shape == (3, 4)
    f = np.random.default_rng(0).uniform(1e-6, 1 - 1e-6, 100_000)
    modal_pendulum(f[:2])  # build the table first
    p = modal_pendulum(f)  # 100 000 fill levels from the table (its speed: a benchmark's)
    assert np.all(np.isfinite(p.frequency_parameter))
    assert np.all((p.mass_fraction > 0) & (p.mass_fraction <= 1))
    np.testing.assert_allclose(p.length_ratio * p.frequency_parameter, 1.0, rtol=1e-15)


# ---------------------------------------------------------------------- bad input


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.1, 1.5, math.nan, math.inf, [0.5, 1.0], "half"])
def test_bad_fill_levels_raise(bad):
    for func in (segment_half_angle, modal_pendulum, lambda f: centroid_distance(f, 1.0)):
        with pytest.raises(ParameterError, match=r"fill_level.*\(0, 1\)"):
            func(bad)
    if np.ndim(bad) == 0 and not isinstance(bad, str):
        with pytest.raises(ParameterError, match="fill_level"):
            sloshing_modes(bad)


def test_other_bad_arguments_raise():
    with pytest.raises(ParameterError, match="tank_radius"):
        centroid_distance(0.5, -1.0)
    with pytest.raises(ParameterError, match="n_modes"):
        sloshing_modes(0.5, 0)
    with pytest.raises(ParameterError, match="fill_level"):
        sloshing_modes([0.3, 0.5])
    assert issubclass(ParameterError, ValueError)


def test_segment_polar_moment_closed_forms():
    """J of the liquid section about the axis: half disc pi r^4/4, full disc pi r^4/2, and a
    numerical integral over the segment for other fill levels."""
    from railslosh.vehicle.sloshing import segment_half_angle, segment_polar_moment

    r = 1.3
    assert segment_polar_moment(0.5, r) == pytest.approx(np.pi * r**4 / 4, rel=1e-12)
    assert segment_polar_moment(1 - 1e-12, r) == pytest.approx(np.pi * r**4 / 2, rel=1e-6)
    for f in (0.1, 0.3, 0.8):
        a = segment_half_angle(f)
        y = np.linspace(-r, -r * np.cos(a), 20001)  # liquid below the chord y = -r cos(alpha)
        half = np.sqrt(np.maximum(r**2 - y**2, 0.0))
        # integral of (x^2 + y^2) over -half..half at each height
        integrand = 2 * half**3 / 3 + 2 * half * y**2
        J = np.trapezoid(integrand, y)
        assert segment_polar_moment(f, r) == pytest.approx(J, rel=1e-6)
