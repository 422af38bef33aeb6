"""The ``irregularity`` excitation channel: signals, gains, attaching, the two sources."""

import numpy as np
import pytest
from railslosh.constants import GRAVITY
from railslosh.engine import stream
from railslosh.engine.history import history
from railslosh.errors import ParameterError
from railslosh.excitation import CHANNELS, inputs_of, irregular
from railslosh.excitation.irregularity import measured, realisation, spectra
from railslosh.simulation.response import simulate
from railslosh.simulation.setup import prepare_batch
from railslosh.track.geometry import Track, track_from_arrays

SPEC = {"spectrum": "fra", "class": 4, "band": [3, 150], "seed": 7, "scale": 1.0}
TANK_CAR = (-7.09, -5.31, 5.31, 7.09)  # the tank-car layout's wheel offsets (m)


def _track(length=600.0, ds=0.25, radius=None):
    station = np.arange(0.0, length + ds / 2, ds)
    kappa = (
        np.zeros_like(station)
        if radius is None
        else np.interp(station, [0, 100, 200, length], [0, 0, 1 / radius, 1 / radius])
    )
    return track_from_arrays(station, kappa, name="t", ds=ds)


def test_registered_and_drives_both_inputs():
    assert CHANNELS["irregularity"] is irregular
    assert inputs_of(("lateral",)) == ("lateral_acceleration",)
    assert inputs_of(("lateral", "irregularity")) == (
        "lateral_acceleration",
        "track_roll_acceleration",
    )


def test_spectrum_source_is_the_generated_realisation():
    trk = _track()
    irr = irregular.from_spectrum(trk, SPEC)
    sp = spectra.spectrum("fra", 4)
    kw = dict(length=trk.length, ds=trk.ds, seed=7, band=(3, 150))
    np.testing.assert_array_equal(irr.cross_level, realisation.realise(sp, "cross_level", **kw))
    np.testing.assert_array_equal(irr.alignment, realisation.realise(sp, "alignment", **kw))
    assert irr.derivatives == "spectral" and irr.meta["seed"] == 7
    # the paper layout's single contact point is no filter
    same = irregular.from_spectrum(trk, SPEC, offsets=(0.0,))
    np.testing.assert_array_equal(same.alignment_d2, irr.alignment_d2)


@pytest.mark.parametrize("kind", ["cross_level", "alignment"])
def test_spectral_second_derivative_and_finite_differences_agree_to_second_order(kind):
    errs = []
    for ds in (0.25, 0.125):
        irr = irregular.from_spectrum(_track(ds=ds), SPEC)
        y, y2 = (
            (irr.cross_level, irr.cross_level_d2)
            if kind == "cross_level"
            else (irr.alignment, irr.alignment_d2)
        )
        fd = realisation.alignment_curvature(y, ds)
        errs.append(np.std((fd - y2)[2:-2]) / np.std(y2))
    assert errs[0] < 0.03 and 0.15 < errs[1] / errs[0] < 0.35  # O(ds^2): a quarter


def test_spectral_wheelbase_filter_is_the_wheelbase_average():
    trk = _track(length=800.0)
    raw = irregular.from_spectrum(trk, SPEC)
    filt = irregular.from_spectrum(trk, SPEC, offsets=TANK_CAR)
    avg = realisation.wheelbase_average(raw.alignment, trk.ds, TANK_CAR)
    inner = slice(int(10 / trk.ds), -int(10 / trk.ds))  # wheels on the realisation
    assert np.std((filt.alignment - avg)[inner]) < 0.01 * np.std(avg[inner])
    # the average of the curvature is the curvature of the average
    avg2 = realisation.wheelbase_average(raw.alignment_d2, trk.ds, TANK_CAR)
    assert np.std((filt.alignment_d2 - avg2)[inner]) < 0.02 * np.std(avg2[inner])
    assert filt.meta["wheel_offsets"] == list(TANK_CAR)


def test_inputs_are_the_cant_term_the_curvature_and_the_roll_acceleration():
    trk = _track(radius=400.0)
    irr = irregular.from_spectrum(trk, SPEC)
    e = np.array([1.45, 1.5])
    bt = prepare_batch(
        trk, {"contact_arm": e}, speed_kmh=np.array([36.0, 72.0]), irregularity=irr, cant_roll=False
    )
    exc = bt.excitation
    assert exc.inputs == ("lateral_acceleration", "track_roll_acceleration")
    assert exc.signal_names == (
        "curvature",
        "cant",
        "cross_level",
        "cross_level_d2",
        "alignment_d2",
    )
    v = np.array([10.0, 20.0])[:, None]
    u = exc.series()
    lateral = v**2 * (trk.curvature + irr.alignment_d2) - GRAVITY / e[:, None] * (
        trk.cant + irr.cross_level
    )
    np.testing.assert_allclose(u[:, 0], lateral, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(u[:, 1], v**2 / e[:, None] * irr.cross_level_d2, rtol=1e-14)
    # the streaming formulation (numpy) gives the reference forces for two inputs
    z = history(bt.system, bt.disc, bt.x0, exc)
    np.testing.assert_allclose(stream.forces(bt.system, bt.disc, bt.x0, exc), z[:, 0], rtol=1e-11)


def test_inputs_of_the_plane_roll_are_cant_and_cross_level_by_angle_and_rate():
    """The default: cant and cross-level roll the plane by psi = (u + c)/e, psi' = v (u + c)'/e
    (central differences on the grid), the same gravity and alignment terms on a."""
    trk = _track(radius=400.0)
    n = trk.n_stations
    trk = Track("c", trk.station, trk.curvature, np.full(n, 0.04), trk.ds)
    irr = irregular.from_spectrum(trk, SPEC)
    e = np.array([1.45, 1.5])
    bt = prepare_batch(trk, {"contact_arm": e}, speed_kmh=np.array([36.0, 72.0]), irregularity=irr)
    exc = bt.excitation
    assert exc.inputs == ("lateral_acceleration", "track_roll", "track_roll_rate")
    v = np.array([10.0, 20.0])[:, None]
    u = exc.series()
    lateral = v**2 * (trk.curvature + irr.alignment_d2) - GRAVITY / e[:, None] * (
        trk.cant + irr.cross_level
    )
    np.testing.assert_allclose(u[:, 0], lateral, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(u[:, 1], (trk.cant + irr.cross_level) / e[:, None], rtol=1e-13)
    h = trk.ds
    c = irr.cross_level
    slope = (c[2:] - c[:-2]) / (2 * h)  # the cant is constant: its slope is zero
    np.testing.assert_allclose(u[:, 2, 1:-1], v / e[:, None] * slope, rtol=1e-10, atol=1e-15)
    z = history(bt.system, bt.disc, bt.x0, exc)
    np.testing.assert_allclose(stream.forces(bt.system, bt.disc, bt.x0, exc), z[:, 0], rtol=1e-11)


def test_constant_cross_level_is_cant():
    trk = _track(length=300.0)
    n = trk.n_stations
    canted = Track("c", trk.station, trk.curvature, np.full(n, 0.05), trk.ds)
    zero = np.zeros(n)  # a constant cross-level of 0.05 m: no curvature of either channel
    level = irregular.Irregularity(np.full(n, 0.05), zero, zero, zero, trk.ds)
    flat = irregular.attach(trk, level)
    za = simulate(canted, speed_kmh=60.0)
    zb = simulate(flat, speed_kmh=60.0)  # the attached irregularity is felt by default
    np.testing.assert_allclose(zb["force_right"], za["force_right"], rtol=1e-13)
    np.testing.assert_allclose(zb["lateral_acceleration"], za["lateral_acceleration"], rtol=1e-13)


def test_attached_track_without_the_channel_is_the_design_track():
    trk = _track(radius=300.0)
    att = irregular.attach(trk, irregular.from_spectrum(trk, SPEC))
    assert isinstance(att, Track) and trk.curvature is not att.curvature
    a = prepare_batch(trk, None, speed_kmh=50.0)
    b = prepare_batch(att, None, speed_kmh=50.0, channels=("lateral",))
    assert a.system.n_inputs == b.system.n_inputs == 1
    np.testing.assert_array_equal(
        history(b.system, b.disc, b.x0, b.excitation), history(a.system, a.disc, a.x0, a.excitation)
    )


def test_measured_csv_source(tmp_path):
    trk = _track(length=200.0, ds=0.5)
    rng = np.random.default_rng(1)
    s = -5.0 + np.cumsum(0.3 + 0.05 * rng.uniform(-1, 1, 800))  # a non-uniform recording
    c, y = 0.004 * np.sin(2 * np.pi * s / 17.0), 0.006 * np.cos(2 * np.pi * s / 41.0)
    path = measured.write_irregularity_csv(tmp_path / "irr.csv", s, c, y, comments=["seed: 3"])
    bt = prepare_batch(trk, None, speed_kmh=60.0, irregularity=str(path))
    irr = bt.track.irregularity
    assert irr.derivatives == "finite differences" and irr.meta["source"] == str(path)
    np.testing.assert_allclose(irr.cross_level, np.interp(trk.station, s, c), rtol=1e-12)
    exact = -((2 * np.pi / 41.0) ** 2) * 0.006 * np.cos(2 * np.pi * trk.station / 41.0)
    assert np.max(np.abs(irr.alignment_d2 - exact)) < 0.01 * np.max(np.abs(exact))


def test_errors_name_what_is_wrong():
    trk = _track(length=100.0)
    with pytest.raises(ParameterError, match="needs an irregularity attached"):
        prepare_batch(trk, None, speed_kmh=50.0, channels=("lateral", "irregularity"))
    with pytest.raises(ParameterError, match="unknown keys"):
        irregular.from_spectrum(trk, {**SPEC, "colour": 1})
    with pytest.raises(ParameterError, match="'seed' is required"):
        irregular.from_spectrum(trk, {"spectrum": "fra", "class": 4})
    with pytest.raises(ParameterError, match="exactly one of 'class' and 'level'"):
        irregular.from_spectrum(trk, {"spectrum": "erri", "seed": 1})
    other = irregular.from_spectrum(_track(length=120.0), SPEC)
    with pytest.raises(ParameterError, match="stations"):
        irregular.attach(trk, other)
    with pytest.raises(ParameterError, match="one value per station"):
        irregular.Irregularity(np.zeros(5), np.zeros(4), np.zeros(5), np.zeros(5), 0.5)
