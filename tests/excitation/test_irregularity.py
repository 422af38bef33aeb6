"""Track irregularities: spectra, realisations, wheelbase filter, measured CSV, CLI.

PSD check (a): the Welch PSDs of 4 seeds (20 km at ds 0.5 m each) are averaged, then the
*arithmetic* mean of measured/target over the band interior (1.25 Omega_lo .. 0.8 Omega_hi,
away from the band edges where the Hann window leaks) must be within 10 %; the same ratio
must be within 25 % in each of 4 log-spaced sub-bands, so the shape is checked, not only the
level. (A mean of log ratios would be biased low by psi(nu/2) - ln(nu/2) per bin.)
"""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from railslosh.errors import ParameterError, TrackError
from railslosh.excitation.irregularity.measured import (
    load_irregularity,
    read_irregularity_csv,
    write_irregularity_csv,
)
from railslosh.excitation.irregularity.realisation import (
    _generator,
    alignment_curvature,
    cross_level_angle,
    fft_length,
    realise,
    realise_profile,
    welch_psd,
    wheelbase_average,
    wheelbase_transfer,
)
from railslosh.excitation.irregularity.spectra import (
    FRA_TABLE,
    FRA_TABLE_CM,
    K_FRA,
    OMEGA_C_FRA,
    band_omega,
    fra_parameters,
    spectrum,
)

REPO = Path(__file__).resolve().parents[2]
SPECTRA = [("fra", c) for c in range(1, 7)] + [("erri", "low"), ("erri", "high")]
KINDS = ("cross_level", "alignment")
CASES = [(n, lv, k) for n, lv in SPECTRA for k in KINDS]
BAND = (3.0, 150.0)
SEEDS = (11, 12, 13, 14)


def _ids(case):
    return f"{case[0]}-{case[1]}-{case[2]}"


# ---------------------------------------------------------------------- (a) PSD of realisations
@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_welch_psd_of_realisations_matches_the_target(case):
    name, level, kind = case
    spec = spectrum(name, level)
    ds, length = 0.5, 20_000.0
    psds = []
    for seed in SEEDS:
        y = realise(spec, kind, length=length, ds=ds, seed=seed, band=BAND)
        omega, s = welch_psd(y, ds, segment_length=2048.0)
        psds.append(s)
    s = np.mean(psds, axis=0)
    lo, hi = band_omega(BAND)
    inner = (omega > 1.25 * lo) & (omega < 0.8 * hi)
    ratio = s[inner] / spec.psd(kind, omega[inner])
    assert abs(ratio.mean() - 1) < 0.10, ratio.mean()
    edges = np.geomspace(1.25 * lo, 0.8 * hi, 5)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sub = (omega[inner] >= a) & (omega[inner] < b)
        assert abs(ratio[sub].mean() - 1) < 0.25, (a, b, ratio[sub].mean())
    # nothing outside the band: well below the target just outside it
    outside = (omega > 1.3 * hi) & (omega < 3 * hi)
    assert np.all(s[outside] < 1e-6 * spec.psd(kind, omega[outside]))


# ---------------------------------------------------------------------- (b) variance
@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_full_period_variance_is_the_band_integral(case):
    name, level, kind = case
    spec = spectrum(name, level)
    ds = 0.5
    n = fft_length(2, ds, BAND)  # one whole FFT period: no sampling error at all
    y = realise(spec, kind, length=(n - 1) * ds, ds=ds, seed=3, band=BAND)
    assert y.size == n
    assert abs(y.mean()) < 1e-12 * y.std()
    assert np.var(y) == pytest.approx(spec.variance(kind, BAND), rel=1e-6)


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_variance_of_a_track_is_the_band_integral_on_average(case):
    name, level, kind = case
    spec = spectrum(name, level)
    v = [np.var(realise(spec, kind, length=20_000.0, ds=0.5, seed=s, band=BAND)) for s in SEEDS]
    assert np.mean(v) == pytest.approx(spec.variance(kind, BAND), rel=0.05)


def test_variance_integration_against_closed_form():
    """FRA alignment: integral of k A Oc^2/(O^2 (O^2+Oc^2)) = k A [-1/O - atan(O/Oc)/Oc]."""
    spec = spectrum("fra", 4)
    lo, hi = band_omega(BAND)

    def prim(o):
        return -1 / o - math.atan(o / OMEGA_C_FRA) / OMEGA_C_FRA

    exact = K_FRA * FRA_TABLE[4][1] * (prim(hi) - prim(lo))
    assert spec.variance("alignment", BAND) == pytest.approx(exact, rel=1e-9)


def test_scale_multiplies_the_amplitude():
    spec = spectrum("erri", "low")
    a = realise(spec, "alignment", length=1000, ds=0.5, seed=5)
    b = realise(spec, "alignment", length=1000, ds=0.5, seed=5, scale=2.5)
    np.testing.assert_allclose(b, 2.5 * a, rtol=1e-14, atol=0)


# ---------------------------------------------------------------------- (c) reproducibility
def test_same_seed_same_array_other_seed_other_array():
    spec = spectrum("fra", 4)
    a = realise_profile(spec, length=3000, ds=0.25, seed=1)
    b = realise_profile(spec, length=3000, ds=0.25, seed=1)
    c = realise_profile(spec, length=3000, ds=0.25, seed=2)
    assert np.array_equal(a.cross_level, b.cross_level) and np.array_equal(a.alignment, b.alignment)
    assert not np.allclose(a.cross_level, c.cross_level)
    assert not np.allclose(a.alignment, c.alignment)
    np.testing.assert_array_equal(a.station, 0.25 * np.arange(12001))


def test_channels_use_independent_streams():
    x = _generator(7, "cross_level").uniform(size=8)
    y = _generator(7, "alignment").uniform(size=8)
    assert not np.allclose(x, y)


def test_prefix_is_kept_while_the_fft_length_is_unchanged():
    spec = spectrum("fra", 5)
    short = realise(spec, "cross_level", length=1000, ds=0.5, seed=4)
    longer = realise(spec, "cross_level", length=2000, ds=0.5, seed=4)
    assert fft_length(2001, 0.5) == fft_length(4001, 0.5)
    np.testing.assert_array_equal(longer[: short.size], short)


def test_fra_alignment_of_two_classes_is_one_shape_scaled():
    """Only A_a differs between classes in the FRA alignment PSD: same seed, scaled copy."""
    a = realise(spectrum("fra", 2), "alignment", length=1500, ds=0.5, seed=9)
    b = realise(spectrum("fra", 5), "alignment", length=1500, ds=0.5, seed=9)
    np.testing.assert_allclose(b, a * math.sqrt(FRA_TABLE[5][1] / FRA_TABLE[2][1]), rtol=1e-10)


@pytest.mark.parametrize("seed", [-1, 1.5, "1", True])
def test_bad_seed_is_a_parameter_error(seed):
    with pytest.raises(ParameterError, match="seed"):
        realise(spectrum("fra", 4), "alignment", length=100, ds=0.5, seed=seed)


def test_band_below_nyquist_is_refused():
    with pytest.raises(ParameterError, match="Nyquist"):
        realise(spectrum("fra", 4), "alignment", length=100, ds=2.0, seed=1, band=(3, 150))


# ---------------------------------------------------------------------- spectra
def test_erri_cross_level_is_the_published_angle_psd_times_contact_distance_squared():
    spec = spectrum("erri", "high")
    om = np.geomspace(0.04, 2.1, 7)
    a_v, b = 1.080e-6, 0.75
    oc, orr, os_ = 0.8246, 0.0206, 0.4380
    angle = (a_v / b**2) * oc**2 * om**2 / ((om**2 + orr**2) * (om**2 + oc**2) * (om**2 + os_**2))
    np.testing.assert_allclose(spec.cross_level_angle(om), angle, rtol=1e-12)
    # turned into a height with the contact arm e = 1.49 m, which turns it back into the
    # angle psi = c / e in the dynamics: the car rolls by the published angle
    np.testing.assert_allclose(spec.cross_level(om), 1.49**2 * angle, rtol=1e-12)
    align = 6.125e-7 * oc**2 / ((om**2 + orr**2) * (om**2 + oc**2))
    np.testing.assert_allclose(spec.alignment(om), align, rtol=1e-12)


def test_fra_psds_follow_the_table_formulas():
    spec = spectrum("fra", 3)
    a_v, a_a = (x * 1e-4 for x in FRA_TABLE_CM[3][:2])
    om_s = FRA_TABLE_CM[3][2]
    om = np.geomspace(0.04, 2.1, 5)
    oc = 0.8245
    np.testing.assert_allclose(
        spec.cross_level(om), 4 * 0.25 * a_v * oc**2 / ((om**2 + oc**2) * (om**2 + om_s**2))
    )
    np.testing.assert_allclose(spec.alignment(om), 0.25 * a_a * oc**2 / (om**2 * (om**2 + oc**2)))
    assert spec.alignment(0.0) == 0.0 and spec.metadata["units"]["omega"] == "rad/m"


def test_higher_fra_class_is_smoother():
    rms = [spectrum("fra", c).rms(k) for k in KINDS for c in range(1, 7)]
    cl, al = rms[:6], rms[6:]
    assert np.all(np.diff(cl) < 0) and np.all(np.diff(al) < 0)


# ---------------------------------------------------------------------- (g) class interpolation
@pytest.mark.parametrize("c", range(1, 7))
def test_class_interpolation_hits_integer_classes_exactly(c):
    assert fra_parameters(c) == FRA_TABLE[c]
    assert fra_parameters(float(c)) == FRA_TABLE[c]
    assert spectrum("fra", str(c)).a_v == FRA_TABLE[c][0]
    near = fra_parameters(min(c + 1e-9, 6.0) if c < 6 else c - 1e-9)
    np.testing.assert_allclose(near, FRA_TABLE[c], rtol=1e-7)


def test_class_interpolation_is_log_linear():
    mid = fra_parameters(3.5)
    np.testing.assert_allclose(mid, np.sqrt(np.multiply(FRA_TABLE[3], FRA_TABLE[4])), rtol=1e-12)
    quarter = fra_parameters(1.25)
    np.testing.assert_allclose(
        quarter, np.power(FRA_TABLE[1], 0.75) * np.power(FRA_TABLE[2], 0.25), rtol=1e-12
    )


@pytest.mark.parametrize(
    "name,level",
    [("fra", 0.5), ("fra", 7), ("fra", "low"), ("erri", 3), ("erri", "medium"), ("iso", 4)],
)
def test_bad_spectrum_or_level(name, level):
    with pytest.raises(ParameterError):
        spectrum(name, level)


# ---------------------------------------------------------------------- (f) wheelbase, curvature
@pytest.mark.parametrize("wavelength", [3.0, 3.6, 7.2, 15.5, 40.0, 150.0])
def test_wheelbase_filter_of_a_sinusoid_has_the_analytic_gain(wavelength):
    ds = 0.05
    offsets = [-8.65, -6.85, 6.85, 8.65]  # four axles of a tank car, m from its centre
    om = 2 * math.pi / wavelength
    s = ds * np.arange(int(2000 / ds))
    y = np.cos(om * s + 0.3)
    avg = wheelbase_average(y, ds, offsets)
    h = wheelbase_transfer(om, offsets)
    expect = np.real(h * np.exp(1j * (om * s + 0.3)))
    inner = (s > 20) & (s < s[-1] - 20)
    np.testing.assert_allclose(avg[inner], expect[inner], atol=3e-3)
    amp = np.sqrt(2 * np.mean(avg[inner] ** 2))
    assert amp == pytest.approx(abs(np.mean(np.exp(1j * om * np.array(offsets)))), abs=3e-3)


def test_two_axles_cancel_a_wave_of_twice_their_spacing():
    assert abs(wheelbase_transfer(2 * math.pi / 3.6, [0.0, 1.8])) < 1e-12
    assert wheelbase_transfer(0.0, [-5.0, 1.0, 2.0]) == pytest.approx(1.0)


def test_alignment_curvature_of_a_sinusoid():
    ds, om = 0.25, 2 * math.pi / 20
    s = ds * np.arange(800)
    y = 0.01 * np.sin(om * s)
    k = alignment_curvature(y, ds)
    np.testing.assert_allclose(k, -(om**2) * y, atol=0.01 * om**2 * (om * ds) ** 2)
    q = alignment_curvature(3.0 * s**2, ds)  # exact for quadratics, ends included
    np.testing.assert_allclose(q, 6.0, rtol=1e-9)


def test_cross_level_angle():
    np.testing.assert_allclose(cross_level_angle([0.0149, -0.00745], 1.49), [0.01, -0.005])
    with pytest.raises(ParameterError):
        cross_level_angle([0.01], 0.0)


# ---------------------------------------------------------------------- (d) measured CSV
def test_write_read_round_trip_is_exact(tmp_path):
    prof = realise_profile(spectrum("erri", "high"), length=500, ds=0.25, seed=8)
    path = write_irregularity_csv(
        tmp_path / "irr.csv",
        prof.station,
        prof.cross_level,
        prof.alignment,
        comments=["generated", "seed: 8"],
    )
    back = read_irregularity_csv(path)
    for k in ("station", "cross_level", "alignment"):
        assert np.array_equal(getattr(back, k), getattr(prof, k))
    same = load_irregularity(path, prof.station)
    assert np.array_equal(same.alignment, prof.alignment)
    assert back.meta["seed"] == "8" and sorted(p.name for p in tmp_path.iterdir()) == ["irr.csv"]


def test_resampling_is_linear_and_accepts_extra_columns(tmp_path):
    f = tmp_path / "car.csv"
    f.write_text(
        "# recorded\nStation, gauge ,alignment,cross_level\n0,1,0,0\n10,1,0.01,-0.02\n20,1,0.03,0\n"
    )
    prof = load_irregularity(f, np.arange(0.0, 20.5, 2.5))
    np.testing.assert_allclose(prof.alignment[[1, 4, 6]], [0.0025, 0.01, 0.02])
    np.testing.assert_allclose(prof.cross_level[[2, 5]], [-0.01, -0.015])


BAD_FILES = {
    "missing column": ("station,cross_level\n0,0\n1,0\n", "line 1", "'alignment' missing"),
    "no header": ("# only a comment\n", "no header", ""),
    "not a number": ("station,cross_level,alignment\n0,0,0\n1,abc,0\n", "line 3", "'cross_level'"),
    "empty value": ("station,cross_level,alignment\n0,0,0\n1,0,\n", "line 3", "'alignment'"),
    "nan": ("station,cross_level,alignment\n0,0,0\n1,nan,0\n", "line 3", "NaN"),
    "infinite": ("station,cross_level,alignment\n0,0,0\n1,0,inf\n", "line 3", "infinite"),
    "decreasing": (
        "station,cross_level,alignment\n0,0,0\n# c\n2,0,0\n2,0,0\n",
        "line 5",
        "station",
    ),
    "cells": ("station,cross_level,alignment\n0,0,0\n1,0\n", "line 3", "2 values"),
    "one row": ("station,cross_level,alignment\n0,0,0\n", "1 data row", ""),
    "duplicate": ("station,station,cross_level,alignment\n0,0,0,0\n", "line 1", "twice"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_file_is_a_one_line_track_error(tmp_path, case):
    text, where, what = BAD_FILES[case]
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(TrackError) as err:
        read_irregularity_csv(f)
    msg = str(err.value)
    assert "\n" not in msg and str(f) in msg and where in msg and what in msg


def test_file_that_does_not_cover_the_grid(tmp_path):
    f = tmp_path / "short.csv"
    write_irregularity_csv(f, [0.0, 100.0], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(
        TrackError, match=r"short\.csv: covers stations 0-100 m, but the grid needs 0-200 m"
    ):
        load_irregularity(f, np.arange(0.0, 201.0))
    with pytest.raises(TrackError, match="no such file"):
        read_irregularity_csv(tmp_path / "absent.csv")


# ---------------------------------------------------------------------- (e) CLI
def _cli(*args, cwd):
    env = dict(os.environ, PYTHONPATH=str(REPO / "model"))
    return subprocess.run(
        [sys.executable, "-m", "railslosh", "irregularity", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
    )


@pytest.mark.slow
def test_cli_generate_then_psd(tmp_path):
    gen = _cli(
        "generate",
        "--spectrum",
        "fra",
        "--class",
        "4",
        "--length",
        "5000",
        "--ds",
        "0.25",
        "--seed",
        "1",
        "--out",
        "irr.csv",
        cwd=tmp_path,
    )
    assert gen.returncode == 0, gen.stderr
    assert gen.stdout.startswith("wrote irr.csv: 20001 stations") and "FRA class 4" in gen.stdout
    prof = read_irregularity_csv(tmp_path / "irr.csv")
    lib = realise_profile(spectrum("fra", 4), length=5000, ds=0.25, seed=1)
    assert np.array_equal(prof.alignment, lib.alignment) and prof.meta["spectrum"] == "fra"
    psd = _cli(
        "psd", "irr.csv", "--spectrum", "fra", "--class", "4", "--out", "psd.png", cwd=tmp_path
    )
    assert psd.returncode == 0, psd.stderr
    assert psd.stdout.startswith("wrote psd.png") and "cross-level" in psd.stdout
    assert (tmp_path / "psd.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["irr.csv", "psd.png"]


GOOD = ["--length", "200", "--ds", "0.5", "--out", "x.csv"]
BAD_CLI = {
    "spectrum": (["--spectrum", "iso", "--class", "4", "--seed", "1"], "--spectrum 'iso'"),
    "fra class": (["--spectrum", "fra", "--class", "7", "--seed", "1"], "--class '7'"),
    "erri level": (["--spectrum", "erri", "--class", "4", "--seed", "1"], "ERRI level '4'"),
    "band order": (
        ["--spectrum", "fra", "--class", "4", "--seed", "1", "--band", "150", "3"],
        "must be below",
    ),
    "band sign": (
        ["--spectrum", "fra", "--class", "4", "--seed", "1", "--band", "-3", "150"],
        "--band must be positive",
    ),
    "seed negative": (["--spectrum", "fra", "--class", "4", "--seed=-1"], "--seed -1"),
    "seed fraction": (["--spectrum", "fra", "--class", "4", "--seed", "1.5"], "--seed '1.5'"),
}


@pytest.mark.parametrize("case", sorted(BAD_CLI))
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, case):
    args, what = BAD_CLI[case]
    proc = _cli("generate", *args, *GOOD, cwd=tmp_path)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert lines[0].startswith("railslosh: error:") and what in lines[0]
    assert not list(tmp_path.iterdir())


def test_cli_bad_file_is_one_line_and_exit_2(tmp_path):
    (tmp_path / "bad.csv").write_text("station,cross_level,alignment\n0,0,0\n1,x,0\n")
    for name in ("bad.csv", "absent.csv"):
        proc = _cli("psd", name, "--out", "p.png", cwd=tmp_path)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(lines) == 1 and name in lines[0], proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]
