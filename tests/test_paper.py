"""The paper reproduction (railslosh.paper): coarse report generation and the physics it must
show."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from railslosh import paper
from railslosh.simulation.response import free_response

ROOT = Path(__file__).resolve().parents[1]
TRACK = ROOT / "tracks" / "paper-path.yaml"
G = 9.80665

try:
    from railslosh.vehicle.sloshing import modal_pendulum

    modal_pendulum(0.5)
    MODAL = True
except Exception:  # pragma: no cover - only while model/sloshing.py is unfinished
    MODAL = False

needs_modal = pytest.mark.skipif(
    not MODAL,
    reason="railslosh.vehicle.sloshing.modal_pendulum is not available "
    "(the report's 'Beyond the paper' part needs sloshing_model='modal')",
)


@pytest.fixture(scope="module")
def rep(tmp_path_factory):
    if not MODAL:
        pytest.skip("railslosh.vehicle.sloshing.modal_pendulum is not available")
    out = tmp_path_factory.mktemp("paper")
    r = paper.reproduce(TRACK, out / "paper-reproduction.md", out / "paper", coarse=True)
    r.out = out
    return r


def effect(rep, ref, speed, damping, law, grid="paper"):
    g = rep.grids[grid]
    return float(
        g[f"sloshing_effect_{ref}"].sel(speed=speed, damping=damping, law=law, rail="right")
    )


# ----------------------------------------------------------------------------- generation


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_coarse_generation_records_its_timings(rep):
    # the time itself is a benchmark's business (benchmarks/README.md), not a test's
    t = rep.timings
    assert t["total"] > 0 and np.isfinite(t["total"])
    assert all(np.isfinite(v) and v >= 0 for v in t.values())


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_every_figure_png_and_svg_written(rep):
    for stem in paper.FIGURES:
        for suffix in (".png", ".svg"):
            f = rep.out / "paper" / f"{stem}{suffix}"
            assert f.exists(), f
            assert f.stat().st_size > 10_000, f"{f} is only {f.stat().st_size} bytes"


REQUIRED_ROWS = [
    "roll_over_slosh",
    "freq_slosh",
    "freq_pendulum",
    "freq_roll",
    "peak_increment_low_damped",
    "peak_increment_high_damped",
    "peak_increment_low_frozen",
    "peak_increment_high_frozen",
    *[
        f"effect70_n{n}_{lvl}_{ref}"
        for n in (3, 4)
        for lvl in ("light", "heavy")
        for ref in ("damped", "frozen")
    ],
    *[f"halving_n{n}_{ref}" for n in (3, 4) for ref in ("damped", "frozen")],
    *[f"speed_exponent_n{n}_{ref}" for n in (3, 4) for ref in ("damped", "frozen")],
    "ratio70_n4",
    "ratio70_n3",
]


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_table_has_a_row_for_each_required_quantity(rep):
    text = (rep.out / "paper-reproduction.md").read_text()
    keys = {r.key for r in rep.rows}
    missing = [k for k in REQUIRED_ROWS if k not in keys]
    assert not missing
    for r in rep.rows:
        assert f"| {r.quantity} |" in text, r.quantity
        if r.key in REQUIRED_ROWS:
            assert r.ours is not None and math.isfinite(r.ours), r.key
            assert r.note, r.key
    for r in rep.rows:
        if r.paper is not None:
            assert r.ratio == pytest.approx(r.ours / r.paper)
    for heading in (
        "## The paper's numbers side by side",
        "## Inconsistencies in the paper",
        "## Beyond the paper",
        "modal",
        "Tank-car layout",
        "## Sensitivity to the track",
        "### Irregular track",
    ):
        assert heading in text
    for stem in paper.FIGURES:
        assert f"paper/{stem}.png" in text  # figures linked relative to the report
    assert "34 %" in text and "1000, 5000 and 3000" in text  # two of the inconsistencies


def test_rule_declares_every_figure():
    """The rule's PNGs are the figure list's, one label each (paper.smk iterates it)."""
    from railslosh.paper.figure_names import FIGURES, LABELS

    smk = (ROOT / "workflow" / "rules" / "paper.smk").read_text()
    assert list(LABELS) == list(FIGURES) == list(paper.FIGURES)
    assert 'f"{REPORTS}/paper/{name}.png"' in smk
    assert "for name, label in PAPER_LABELS.items()" in smk


def test_script_help():
    proc = subprocess.run(
        [sys.executable, str(ROOT / "workflow" / "scripts" / "paper.py"), "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert "--coarse" in proc.stdout


# ----------------------------------------------------------------------------- qualitative claims


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
@pytest.mark.parametrize("ref", ["damped", "frozen"])
def test_fourth_law_effect_larger_than_third(rep, ref):
    for c in paper.DAMPINGS.values():
        for v in (50.0, 70.0):
            e3, e4 = effect(rep, ref, v, c, 3), effect(rep, ref, v, c, 4)
            assert e4 > e3 > 0, (ref, v, c, e3, e4)


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
@pytest.mark.parametrize("ref", ["damped", "frozen"])
def test_effect_larger_at_70_than_30(rep, ref):
    for c in paper.DAMPINGS.values():
        for n in (3, 4):
            assert effect(rep, ref, 70.0, c, n) > effect(rep, ref, 30.0, c, n)


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_heavy_damping_smaller_effect_than_light_against_damped(rep):
    for n in (3, 4):
        light = effect(rep, "damped", 70.0, paper.DAMPINGS["light"], n)
        medium = effect(rep, "damped", 70.0, paper.DAMPINGS["medium"], n)
        heavy = effect(rep, "damped", 70.0, paper.DAMPINGS["heavy"], n)
        assert heavy < medium < light


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_ratio4_close_to_ratio3_power_four_thirds(rep):
    # one contact point: both ratios come from the same force extremes, D ~ F^n
    g = rep.grids["paper"]
    r3 = g["hot_spot_ratio"].sel(law=3).values
    r4 = g["hot_spot_ratio"].sel(law=4).values
    np.testing.assert_allclose(r4, r3 ** (4 / 3), rtol=0.03)


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_damped_reference_keeps_the_static_liquid_shift(rep):
    # deep in the 229 m arc (quasi-static) the sloshing and damped forces agree, frozen does not
    h = rep.hist.sel(speed=70.0).sel(station=2200.0)
    fs, fd, ff = (float(h["force_right"].sel(cargo=c)) for c in ("sloshing", "damped", "frozen"))
    assert abs(fs / fd - 1) < 5e-3
    assert fs / ff - 1 > 0.03
    # the quasi-static slosh angle there is phi = a/g (+ roll): a = v^2 / R
    a = (70 / 3.6) ** 2 / 229.0
    phi = float(h["slosh"].sel(cargo="damped"))
    assert phi == pytest.approx(a / G, rel=0.1)


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_abrupt_curvature_changes_excite_more_sloshing(rep):
    """Steps in curvature excite the slosh and roll modes: more effect where the run is valid;
    at 70 km/h the overshoot lifts the inner wheels (checked against the forces) and the
    damage measures are withheld (NaN), never a number from an invalid run."""
    ab = rep.grids["abrupt"]
    assert ab.attrs["track"] == "paper-path-abrupt"
    for n in (3, 4):
        for c in paper.DAMPINGS.values():
            assert effect(rep, "damped", 50.0, c, n, grid="abrupt") > effect(
                rep, "damped", 50.0, c, n
            )
            lifted = (
                float(
                    ab["min_force"].sel(speed=70.0, damping=c, law=n, cargo="sloshing", rail="left")
                )
                < 0
                if "cargo" in ab["min_force"].dims
                else float(ab["min_force"].sel(speed=70.0, damping=c, law=n, rail="left")) < 0
            )
            assert lifted
            assert np.isnan(effect(rep, "damped", 70.0, c, n, grid="abrupt"))


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_batch_and_history_paths_agree(rep):
    # the streaming damage_batch and damage() on the full force histories give the same
    # sloshing effect
    for v in paper.SPEEDS_KMH:
        for n in (3, 4):
            p = rep.prof.sel(speed=v, law=n, rail="right")["damage_total"]
            for ref in ("damped", "frozen"):
                from_hist = 100 * (float(p.sel(cargo="sloshing")) / float(p.sel(cargo=ref)) - 1)
                assert from_hist == pytest.approx(
                    effect(rep, ref, v, paper.DAMPINGS["medium"], n), rel=1e-6, abs=1e-9
                )


@pytest.mark.slow  # the coarse paper reproduction (11 s, once)
@needs_modal
def test_tank_car_layout_smooths_hot_spots(rep):
    g, t = rep.grids["paper"], rep.grids["tank-car"]
    for n in (3, 4):
        a = float(g["hot_spot_ratio"].sel(speed=70.0, damping=3000.0, law=n, rail="right"))
        b = float(t["hot_spot_ratio"].sel(speed=70.0, damping=3000.0, law=n, rail="right"))
        assert 1 < b < a


# --------------------------------------------------------------- numbers fixed by the physics


def test_free_response_log_grid_matches_the_fine_step_response():
    params = paper.scenario_params(liquid_damping=np.array([1000.0, 5000.0]))
    fast = paper.free_response_log(params, duration=5.0, dt=0.02, t_switch=1.0, n_log=50)
    ref = free_response(params, duration=5.0, dt=1e-3)
    t = fast["time"].values
    uniform = t > 1.0
    idx = np.rint(t[uniform] / 1e-3).astype(int)
    for var in ("roll", "slosh"):
        np.testing.assert_allclose(
            fast[var].values[:, uniform], ref[var].values[:, idx], rtol=0, atol=1e-9
        )
    # the log-spaced part against the ODE solved independently
    from railslosh.simulation.response import prepare
    from scipy.integrate import solve_ivp

    _, _, _, system = prepare(paper.scenario_params(liquid_damping=1000.0), 1.0)
    A = system.A[0]
    sol = solve_ivp(
        lambda _t, x: A @ x,
        (0, 1.0),
        [0, 0.1, 0, 0],
        t_eval=t[(t > 0) & (t <= 1.0)],
        rtol=1e-10,
        atol=1e-13,
        method="DOP853",
    )
    np.testing.assert_allclose(fast["slosh"].values[0, (t > 0) & (t <= 1.0)], sol.y[0], atol=1e-9)
    np.testing.assert_allclose(fast["roll"].values[0, (t > 0) & (t <= 1.0)], sol.y[2], atol=1e-9)


def test_roll_over_slosh_is_the_quasi_static_coupling():
    # Table 1: m = 780 kg/m3 * 113.55 m3 * 0.5, K = 4 k_s (SW/2)^2
    m, mB, rc, L = 780 * 113.55 * 0.5, 8000.0, 0.7, 2.52
    K = 4 * 5e6 * 1.0**2
    expected = m * G * L / (K - G * (mB * rc + m * L))
    assert paper.quasi_static_roll_ratio() == pytest.approx(expected, rel=1e-9)
    f = paper.free_response_log(
        paper.scenario_params(liquid_damping=3000.0), duration=40.0, n_log=100
    )
    ratio = float(np.abs(f["roll"]).max() / np.abs(f["slosh"]).max())
    assert ratio == pytest.approx(expected, rel=0.05)


def test_pendulum_frequency_of_the_paper():
    r_d = 4 * 1.54 / (3 * math.pi)
    assert float(paper.pendulum_frequency(0.5)) == pytest.approx(
        math.sqrt(G / r_d) / (2 * math.pi), rel=1e-9
    )


@needs_modal
def test_modal_pendulum_is_slower():
    assert float(paper.pendulum_frequency(0.5, "modal")) < float(
        paper.pendulum_frequency(0.5, "paper")
    )


def test_speed_exponent_fit():
    v = np.arange(20.0, 81.0, 5.0)
    p, n = paper.speed_exponent(v, 3e-4 * v**2)
    assert p == pytest.approx(2.0, abs=1e-12) and n == v.size
    e = 1e-6 * v**6
    e[:2] = [0.0, -1.0]  # non-positive effects are left out
    p, n = paper.speed_exponent(v, e)
    assert p == pytest.approx(6.0, abs=1e-9) and n == v.size - 2


def test_settings_sweep_includes_the_paper_speeds():
    for step, coarse in ((5, False), (7, False), (5, True)):
        s = paper.Settings.make(step, coarse)
        sw = s.sweep_speeds()
        assert sw.min() == 20.0 and sw.max() <= 80.0
        assert set(paper.SPEEDS_KMH) <= set(sw.tolist())
        assert set(paper.DAMPINGS.values()) <= set(s.damping_grid().tolist())
    with pytest.raises(ValueError):
        paper.Settings.make(0)


def test_abrupt_track_replaces_ramps_by_steps():
    from railslosh.track.readers import load_track

    trk = load_track(TRACK)
    ab = paper.abrupt_track(trk)
    assert ab is not None and ab.station.size == trk.station.size
    assert paper.transition_lengths(trk).min() == pytest.approx(60.0, abs=1.0)
    assert paper.transition_lengths(ab).size == 0
    # the same arcs (curvature plateaus of the original), now joined by steps
    k = trk.curvature
    flat = (
        (np.abs(np.diff(k[:-1])) < 1e-12) & (np.abs(np.diff(k[1:])) < 1e-12) & (np.abs(k[1:-1]) > 0)
    )
    arcs = set(np.round(1 / k[1:-1][flat], 6).tolist())
    assert set(np.round(1 / ab.curvature[np.abs(ab.curvature) > 0], 6).tolist()) == arcs
    assert min(abs(r) for r in arcs) == pytest.approx(229.0)
