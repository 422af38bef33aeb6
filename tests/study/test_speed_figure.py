"""The speed figure (limits, the runs' band and median, curves shaded) and the report's
sentence on the speed each track was run at."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from railslosh.constants import KMH
from railslosh.study.report.inputs import speed_text
from railslosh.study.report.plots import plot_speed_profile, run_speeds
from railslosh.track.readers import load_track
from railslosh.track.speed import speed_profile
from railslosh.track.store import track_dataset

ROOT = Path(__file__).resolve().parents[2]
MOUNTAIN = ROOT / "tracks" / "mountain-freight.yaml"


def _runs(**columns):
    n = len(next(iter(columns.values())))
    return xr.Dataset(
        {k: ("run", np.asarray(v, dtype=float)) for k, v in columns.items()},
        coords={"run": np.arange(n)},
    )


def test_figure_of_a_track_with_limits_and_one_without(tmp_path):
    track = load_track(MOUNTAIN, ds=2.0)
    runs = _runs(speed_factor=[0.8, 0.9, 1.0, 1.05], acceleration=[0.1, 0.2, 0.3, 0.2])
    v = run_speeds(track, runs, fixed={"braking": 0.4}, model={"train_length": 300.0})
    expected = speed_profile(
        track,
        speed_factor=runs["speed_factor"].values,
        max_speed=100 * KMH,
        acceleration=runs["acceleration"].values,
        braking=0.4,
        train_length=300.0,
    )
    assert np.array_equal(v, expected)
    out = tmp_path / "speed.png"
    plot_speed_profile(track, runs, out, fixed={"braking": 0.4})
    assert out.stat().st_size > 10_000
    flat = load_track(MOUNTAIN, ds=2.0, speed_limits="none")
    runs = _runs(speed_kmh=[40.0, 60.0])
    v = run_speeds(flat, runs)
    assert np.all(v[0] == 40.0 * KMH) and np.all(v[1] == 60.0 * KMH)
    plot_speed_profile(flat, runs, tmp_path / "flat.png")
    assert (tmp_path / "flat.png").stat().st_size > 10_000


def test_report_sentence_names_the_profile_or_the_constant_speed():
    ds = track_dataset(load_track(MOUNTAIN, ds=2.0))
    params = {"speed_factor": {"distribution": "uniform", "low": 0.8, "high": 1.05}}
    text = speed_text(params, {"braking": 0.4}, ds, {"honour_stops": True})
    assert text.startswith("Speed profile (docs/speed.md): line limits 50-80 km/h")
    assert "x speed factor 0.8-1.05 (sampled), max 100 km/h" in text
    assert "acceleration 0.15 m/s², braking 0.4 m/s², no stops in the file." in text
    flat = track_dataset(load_track(MOUNTAIN, ds=2.0, speed_limits="none"))
    speeds = {"speed_kmh": {"distribution": "uniform", "low": 30, "high": 70}}
    assert speed_text(speeds, {}, flat) == "Each run at one constant speed, 30-70 km/h (uniform)."
