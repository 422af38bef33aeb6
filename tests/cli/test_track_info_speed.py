"""``railslosh track info`` prints the line's limits: steps in km and km/h, the share
without a limit and its fallback, the stops."""

from __future__ import annotations

from pathlib import Path

import pytest
from railslosh.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
TTOBENCH = ROOT.parent / "shared" / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"


def test_info_prints_the_limits_and_the_unknown_share(capsys, tmp_path):
    p = tmp_path / "el.yaml"
    p.write_text(
        "elements:\n"
        "  - {kind: straight, length: 250}\n"
        "  - {kind: arc, length: 500, radius: 600, speed_limit_kmh: 80}\n"
        "  - {kind: straight, length: 250, speed_limit_kmh: 100}\n"
    )
    assert main(["track", "info", str(p)]) == 0
    out = capsys.readouterr().out
    assert "speed limits: 3 steps, 80-100 km/h" in out
    assert "from km 0.000: none (fallback)" in out
    assert "from km 0.250: 80 km/h" in out and "from km 0.750: 100 km/h" in out
    # 250 m of 1000 m without a limit (the station on the step takes the 80)
    assert "without a limit: 25.0% of the line (fallback: the train's max_speed_kmh)" in out
    assert "stops: none" in out


def test_info_of_a_track_without_limits(capsys):
    assert main(["track", "info", str(ROOT / "tests/data/tracks/elements.yaml")]) == 0
    assert "speed limits: none in the file (constant speed_kmh per run)" in capsys.readouterr().out


def test_info_of_the_ttobench_line(capsys):
    if not TTOBENCH.is_file():
        pytest.skip(f"shared TTOBench track not found at {TTOBENCH} (needs the ../shared checkout)")
    assert main(["track", "info", str(TTOBENCH), "--ds", "2"]) == 0
    out = capsys.readouterr().out
    assert "speed limits: 13 steps, 80-125 km/h" in out
    assert "from km 28.456: 80 km/h" in out  # the last step (28456.1 m: on the station after)
    assert "stops: 2 (km 0.000, km 29.556)" in out
