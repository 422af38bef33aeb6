"""The speed-profile keys of a study (docs/speed.md) checked before any job: the per-track
``speed_limits`` option, the rule for a track with limits in a study that gives
``speed_kmh``, the new run quantities; and the runner's path (a profile per run to
damage_batch) with a recording stand-in for damage_batch."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from conftest import CONFIGS, ROOT, SCHEMA, tiny_config
from railslosh.constants import KMH
from railslosh.errors import UserError
from railslosh.study.config import validate_study
from railslosh.study.config.tracks import file_has_limits, track_entries
from railslosh.track.readers import load_track
from railslosh.track.speed import limit_steps, speed_profile

TTOBENCH = ROOT.parent / "shared" / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"
PROFILE_PARAMETERS = {
    "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.9},
    "speed_factor": {"distribution": "uniform", "low": 0.8, "high": 1.05},
}


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _check(path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "railslosh.study.config", str(path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )


def test_bundled_tracks_have_limits_and_the_default_study_runs_profiles():
    for name in ("paper-path", "mountain-freight", "main-line"):
        assert file_has_limits(f"tracks/{name}.yaml"), name
    run = _check(ROOT / "config.yaml")
    assert run.returncode == 0, run.stderr
    assert not file_has_limits("tests/data/tracks/elements.yaml")


def test_speed_kmh_on_a_track_with_limits_is_refused_naming_track_and_key(tmp_path):
    cfg = tiny_config(track_options={})  # tiny's tracks with their limits, speed_kmh sampled
    with pytest.raises(UserError) as err:
        validate_study(cfg, SCHEMA)
    text = str(err.value)
    assert "tracks[0] (tracks/paper-path.yaml) has speed limits" in text
    assert "parameters.speed_kmh" in text and "speed_factor" in text
    assert "tracks[0].speed_limits: none" in text
    # fixed speed_kmh: the same rule
    params = {**PROFILE_PARAMETERS}
    cfg = tiny_config(track_options={}, parameters=params, fixed={"speed_kmh": 50})
    with pytest.raises(UserError, match=r"fixed.speed_kmh"):
        validate_study(cfg, SCHEMA)
    # the CLI check: one line, non-zero exit, no traceback
    path = tmp_path / "study.yaml"
    import yaml

    path.write_text(yaml.safe_dump(tiny_config(track_options={})))
    run = _check(path)
    assert run.returncode != 0 and "Traceback" not in run.stderr
    assert "has speed limits" in run.stderr + run.stdout


def test_speed_limits_none_keeps_the_constant_speed_path():
    cfg = validate_study(
        tiny_config(
            tracks=[{"file": "tracks/paper-path.yaml", "speed_limits": "none"}],
            track_options={},
        ),
        SCHEMA,
    )
    assert track_entries(cfg)[0]["options"]["speed_limits"] == "none"
    assert load_track("tracks/paper-path.yaml", speed_limits="none").speed_limit is None


@pytest.mark.parametrize(
    "value, message",
    [
        ("fast", r"tracks\[0\].speed_limits: 'fast' is not allowed; allowed: from_file"),
        (0, r"tracks\[0\].speed_limits: 0 km/h; a limit must be in \(0, 400\]"),
        ([[10, 80]], r"tracks\[0\].speed_limits\[0\]: the first step must start at 0 m"),
        ([[0, 80], [0, 60]], r"tracks\[0\].speed_limits\[1\]: from_m 0 m is not after 0 m"),
        ([[0, 80], [100]], r"tracks\[0\].speed_limits\[1\]: \[100\] is not a step"),
        ([[0, 500]], r"tracks\[0\].speed_limits\[0\]: 500 km/h; a limit must be in"),
        (True, r"tracks\[0\].speed_limits: True is not allowed"),
    ],
)
def test_bad_speed_limits_fail_before_any_job(value, message):
    cfg = tiny_config(
        tracks=[{"file": "tracks/paper-path.yaml", "speed_limits": value}],
        parameters=PROFILE_PARAMETERS,
    )
    with pytest.raises(UserError, match=message):
        validate_study(cfg, SCHEMA)


def test_speed_limits_number_and_steps_replace_the_files():
    t = load_track("tracks/paper-path.yaml", speed_limits=[[0, 40], [1000, 60]])
    steps = limit_steps(t.speed_limit, t.station)
    # a step up on a station: that station keeps the lower limit (ds = 0.5 m)
    assert [(s, round(v / KMH, 9)) for s, v in steps] == [(0.0, 40.0), (1000.5, 60.0)]
    assert np.allclose(t.speed_limit[t.station < 1000] / KMH, 40)
    assert np.allclose(t.speed_limit[t.station > 1000] / KMH, 60)
    t = load_track("tracks/main-line.yaml", speed_limits=80)
    assert np.allclose(t.speed_limit / KMH, 80)
    cfg = tiny_config(
        tracks=[{"file": "tests/data/tracks/elements.yaml", "speed_limits": 60}],
        parameters=PROFILE_PARAMETERS,
    )
    validate_study(cfg, SCHEMA)
    cfg["parameters"] = {
        **PROFILE_PARAMETERS,
        "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
    }
    with pytest.raises(UserError, match=r"tracks\[0\].*has speed limits \(speed_limits\)"):
        validate_study(cfg, SCHEMA)


def test_new_run_quantities_are_checked_against_their_ranges():
    cfg = tiny_config(
        track_options={},
        parameters={
            **PROFILE_PARAMETERS,
            "acceleration": {"distribution": "uniform", "low": 0.1, "high": 0.3},
        },
        fixed={"max_speed_kmh": 100, "braking": 0.35},
    )
    validate_study(cfg, SCHEMA)
    cfg["parameters"]["speed_factor"] = {"distribution": "uniform", "low": 0.5, "high": 2.0}
    with pytest.raises(UserError, match=r"parameters.speed_factor.*\(0, 1.5\]"):
        validate_study(cfg, SCHEMA)
    cfg["parameters"]["speed_factor"] = PROFILE_PARAMETERS["speed_factor"]
    cfg["fixed"]["braking"] = 0.0
    with pytest.raises(UserError, match=r"fixed.braking: 0 m/s2 is outside"):
        validate_study(cfg, SCHEMA)


def test_ttobench_study_passes_the_check():
    if not TTOBENCH.is_file():
        pytest.skip(f"shared TTOBench track not found at {TTOBENCH} (needs the ../shared checkout)")
    run = _check(CONFIGS / "ttobench-profile.yaml")
    assert run.returncode == 0, run.stderr
    assert "ttobench-profile" in run.stdout + run.stderr


def test_runner_passes_each_runs_profile_to_damage_batch(monkeypatch):
    """The runner's profile path with a stand-in for damage_batch that records its
    arguments (the variable-speed engine is another part of issue 22)."""
    from railslosh.damage import batch
    from railslosh.study.design import runner

    calls = []

    def fake(track, params, **kw):
        calls.append(kw)
        n = len(next(iter(params.values())))
        return xr.Dataset({"stable": ("run", np.ones(n, dtype=bool))})

    monkeypatch.setattr(batch, "damage_batch", fake)
    track = load_track("tracks/mountain-freight.yaml", ds=1.0)
    f = np.array([0.8, 0.9, 1.05])
    samples = xr.Dataset(
        {"speed_factor": ("run", f), "fill_level": ("run", np.full(3, 0.5))},
        coords={"run": np.arange(3)},
    )
    res = runner.run_chunk(track, samples, 0, 3, fixed={"acceleration": 0.2})
    (kw,) = calls
    assert "speed_kmh" not in kw
    prof = kw["speed_profile"]
    assert prof.shape == (3, track.n_stations)
    expected = speed_profile(
        track, speed_factor=f, max_speed=100 * KMH, acceleration=0.2, braking=0.35
    )
    assert np.array_equal(prof, expected)  # the same computation
    assert np.all(res["valid"].values)
    # speed_kmh on the track with limits: refused by the runner too (one message)
    samples["speed_kmh"] = ("run", np.full(3, 50.0))
    with pytest.raises(UserError, match="has speed limits"):
        runner.run_chunk(track, samples, 0, 3)
    # a track without limits: the constant speed_kmh, as before
    calls.clear()
    flat = load_track("tracks/mountain-freight.yaml", ds=1.0, speed_limits="none")
    runner.run_chunk(flat, samples, 0, 3)
    assert np.array_equal(calls[0]["speed_kmh"], np.full(3, 50.0))
    assert "speed_profile" not in calls[0]
