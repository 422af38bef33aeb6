"""Speed limits and stops read from the track files: TTOBench, a points CSV's
speed_limit_kmh column, speed_limit_kmh on YAML and CSV design elements; bad values are
refused naming the file and the line or element."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from railslosh.errors import TrackError
from railslosh.track.readers import load_track
from railslosh.track.speed import KMH, describe_limits, limit_steps

ROOT = Path(__file__).resolve().parents[2]
TTOBENCH = ROOT.parent / "shared" / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"


def test_ttobench_limits_and_stops():
    if not TTOBENCH.is_file():
        pytest.skip(f"shared TTOBench track not found at {TTOBENCH} (needs the ../shared checkout)")
    t = load_track(TTOBENCH, ds=1.0)
    raw = json.loads(TTOBENCH.read_text())["speed limits"]["values"]
    steps = limit_steps(t.speed_limit, t.station)
    assert len(steps) == 13 == len(raw)
    kmh = np.array([v for _, v in steps]) / KMH
    assert np.allclose(kmh, [v for _, v in raw], rtol=1e-12)
    assert kmh.min() == pytest.approx(80) and kmh.max() == pytest.approx(125)
    # each step at its position to within one station (between two stations, the lower
    # limit holds both: a step down one station early, a step up one station late)
    for (s, _), (p, _) in zip(steps, raw, strict=True):
        assert abs(s - p) <= 1.0
    for (s, _), (_, before) in zip(steps[1:], raw[:-1], strict=True):
        k = int(s)  # ds = 1 m
        assert t.speed_limit[k - 1] / KMH == pytest.approx(before)
    assert t.length == pytest.approx(29556.0) and t.stops == (0.0, t.length)
    assert not np.isnan(t.speed_limit).any()
    assert "TTOBench" in t.speed_limit_source
    text = "\n".join(describe_limits(t))
    assert "13 steps, 80-125 km/h" in text and "stops: 2" in text


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_points_csv_column(tmp_path):
    p = _write(
        tmp_path,
        "pts.csv",
        "station,curvature,speed_limit_kmh\n100,0,\n300,0,72\n500,0,\n700,0,36\n900,0,\n",
    )
    t = load_track(p, ds=1.0)  # stations from the first row: 0..800 m
    lim = t.speed_limit / KMH
    assert np.isnan(lim[:200]).all()  # before the first limit: none
    # blank cells: the limit above goes on; on a step the lower of the two
    assert np.allclose(lim[200:600], 72) and np.allclose(lim[600:], 36)
    assert "speed_limit_kmh column" in t.speed_limit_source
    assert "25.0% of the line without a limit" in t.speed_limit_source


def test_design_elements_yaml_and_csv(tmp_path):
    y = _write(
        tmp_path,
        "el.yaml",
        "elements:\n"
        "  - {kind: straight, length: 100, speed_limit_kmh: 80}\n"
        "  - {kind: arc, length: 100, radius: 300}\n"
        "  - {kind: straight, length: 100, speed_limit_kmh: 60}\n",
    )
    c = _write(
        tmp_path,
        "el.csv",
        "kind,length,radius,speed_limit_kmh\nstraight,100,,80\narc,100,300,\nstraight,100,,60\n",
    )
    for p in (y, c):
        t = load_track(p, ds=0.5)
        lim = t.speed_limit / KMH
        # the element without one keeps the limit before it; the step down at 200 m
        assert np.allclose(lim[:400], 80) and np.allclose(lim[400:], 60), p
        assert t.stops == ()


@pytest.mark.parametrize(
    "name, text, message",
    [
        (
            "bad.yaml",
            "elements:\n  - {kind: straight, length: 100}\n"
            "  - {kind: straight, length: 10, speed_limit_kmh: -5}\n",
            r"bad.yaml: element 2: speed_limit_kmh -5 km/h is not a speed limit; "
            r"allowed: \(0, 400\]",
        ),
        (
            "bad.csv",
            "station,curvature,speed_limit_kmh\n0,0,80\n10,0,fast\n",
            r"bad.csv: line 3: speed_limit_kmh is 'fast', not a number",
        ),
        (
            "bad2.csv",
            "kind,length,speed_limit_kmh\nstraight,100,900\n",
            r"bad2.csv: line 2: speed_limit_kmh 900 km/h is not a speed limit",
        ),
    ],
)
def test_bad_limits_name_the_file_and_line(tmp_path, name, text, message):
    with pytest.raises(TrackError, match=message):
        load_track(_write(tmp_path, name, text), ds=0.5)


def test_ttobench_bad_limit_units(tmp_path):
    data = {
        "curvatures": {"values": [[0, "infinity", "infinity"]]},
        "stops": {"unit": "m", "values": [0, 100]},
        "speed limits": {"units": {"position": "m", "velocity": "mph"}, "values": [[0, 50]]},
    }
    p = _write(tmp_path, "t.json", json.dumps(data))
    with pytest.raises(TrackError, match=r"t.json: speed limits.units.velocity: 'mph'"):
        load_track(p)
    data["speed limits"] = {"units": {"velocity": "km/h"}, "values": [[0, 50], [0, 60]]}
    p.write_text(json.dumps(data))
    with pytest.raises(TrackError, match=r"speed limits: entry 2: position 0 m is not after"):
        load_track(p)
    data["speed limits"] = {"units": {"velocity": "m/s"}, "values": [[0, 10], [50, 20]]}
    p.write_text(json.dumps(data))
    t = load_track(p, ds=1.0)
    assert t.speed_limit[0] == pytest.approx(10) and t.speed_limit[-1] == pytest.approx(20)
    assert t.stops == (0.0, 100.0)


def test_design_rule_cant_at_each_curves_limit():
    """cant: design_rule without design_speed_kmh on a track with limits: each curve gets
    the design rule's cant at its own (highest) limit; by hand for R = 300 m at 80 km/h:
    u = 1.5 v^2 / (g R) - 0.100 m = 1.5 (80/3.6)^2 / (9.80665 x 300) - 0.1 = 0.15179 m,
    capped at 0.160 m: 0.1518 m; R = 600 m at 60 km/h: 1.5 (60/3.6)^2 / (9.80665 x 600) - 0.1
    = -0.0292: no cant."""
    import tempfile

    text = (
        "elements:\n"
        "  - {kind: straight, length: 200, speed_limit_kmh: 80}\n"
        "  - {kind: transition, length: 100, radius_start: inf, radius_end: 300}\n"
        "  - {kind: arc, length: 300, radius: 300}\n"
        "  - {kind: transition, length: 100, radius_start: 300, radius_end: inf}\n"
        "  - {kind: straight, length: 600, speed_limit_kmh: 60}\n"
        "  - {kind: transition, length: 100, radius_start: inf, radius_end: -600}\n"
        "  - {kind: arc, length: 300, radius: -600}\n"
        "  - {kind: transition, length: 100, radius_start: -600, radius_end: inf}\n"
        "  - {kind: straight, length: 200}\n"
    )
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "two.yaml"
        p.write_text(text)
        t = load_track(p, ds=1.0, cant="design_rule")
        fixed = load_track(p, ds=1.0, cant="design_rule", design_speed_kmh=80)
    hand = 1.5 * (80 / 3.6) ** 2 / (9.80665 * 300) - 0.1
    assert hand == pytest.approx(0.15179, abs=1e-5)
    assert t.cant[450] == pytest.approx(hand, rel=1e-12)  # in the arc (ds = 1 m)
    assert np.all(t.cant[1300:1700] == 0.0)  # the 600 m curve at 60 km/h: none
    assert fixed.cant[1450] < 0  # at 80 km/h it would have some
    assert t.cant_source == "design_rule at each curve's speed limit (60-80 km/h)"
    with pytest.raises(TrackError, match="needs design_speed_kmh"):
        load_track(ROOT / "tests/data/tracks/elements.yaml", cant="design_rule")
