"""Track file formats: readers, canonical writer, malformed input."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from railslosh.errors import OutputError, TrackError
from railslosh.track.readers import load_track, write_track_csv

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data" / "tracks"
BAD = DATA / "bad"
SHARED = REPO.parent / "shared"
TTOBENCH = SHARED / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"


def at(track, s):
    return float(track.curvature[int(round(s / track.ds))])


# ---------------------------------------------------------------------- format 1: points
def test_points_csv_with_curvature_and_cant():
    t = load_track(DATA / "points_curvature.csv", ds=0.5)
    assert t.name == "points_curvature" and not t.estimated
    assert t.description == "hand-made test track, points with curvature and cant"
    assert t.length == 300.0
    assert (
        at(t, 50) == 0.0 and at(t, 125) == pytest.approx(0.002, abs=1e-15) and at(t, 200) == 0.004
    )
    assert t.cant[int(125 / 0.5)] == pytest.approx(0.05, abs=1e-15)
    assert t.min_radius == pytest.approx(250.0)


def test_points_csv_with_signed_radius_blank_and_inf():
    t = load_track(DATA / "points_radius.csv", ds=0.5)
    # without a "# description:" line the leading comment lines are the description
    assert t.description.startswith("hand-made test track: signed radius")
    assert at(t, 25) == 0.0 and at(t, 50) == 0.0
    assert at(t, 100) == pytest.approx(-1 / 500, abs=1e-15)
    assert t.curves[0].direction == -1 and np.all(t.cant == 0)


# ---------------------------------------------------------------------- format 2: design elements
@pytest.mark.parametrize("name", ["elements.csv", "elements.yaml"])
def test_design_elements_csv_and_yaml(name):
    t = load_track(DATA / name, ds=0.25)
    assert t.length == 260.25
    assert t.n_curves == 1 and t.min_radius == pytest.approx(300.0)
    assert at(t, 120) == pytest.approx(0.5 / 300, abs=1e-15)  # mid-clothoid
    assert at(t, 170) == 1 / 300
    assert t.cant[int(120 / 0.25)] == pytest.approx(0.04, abs=1e-15)
    assert t.max_cant == pytest.approx(0.08)
    assert at(t, 250) == 0.0


def test_csv_and_yaml_elements_agree():
    a = load_track(DATA / "elements.csv")
    b = load_track(DATA / "elements.yaml")
    assert b.name == "small-elements" and b.description == "hand-made design elements as YAML"
    assert np.array_equal(a.curvature, b.curvature) and np.array_equal(a.cant, b.cant)


# ---------------------------------------------------------------------- format 3: TTOBench
def test_small_ttobench_sign_flip_and_length():
    t = load_track(DATA / "ttobench_small.json", ds=0.5)
    assert t.name == "small_tto" and t.length == 500.0
    assert at(t, 50) == 0.0
    assert at(t, 125) == pytest.approx(0.5 / 400, abs=1e-15)  # TTOBench -400 = left = kappa > 0
    assert at(t, 200) == 1 / 400
    assert at(t, 300) == -1 / 600  # TTOBench +600 = right-hand
    assert at(t, 450) == 0.0
    assert [c.direction for c in t.curves] == [1, -1]


@pytest.fixture(scope="module")
def stgallen():
    if not TTOBENCH.is_file():
        pytest.skip(f"shared TTOBench track not found at {TTOBENCH} (needs the ../shared checkout)")
    return load_track(TTOBENCH, ds=0.5)


def test_ttobench_stgallen_wil(stgallen):
    t = stgallen
    assert abs(t.length - 29556.0) <= 1.0  # stops: 29556.1 m, grid ends at floor(L/ds) ds
    assert t.min_radius == pytest.approx(340.1, abs=1e-6)
    # [1106.1, -850, -850] in the file: a LEFT-hand arc of 850 m -> kappa = +1/850
    assert at(t, 1150.0) == pytest.approx(1 / 850, abs=1e-15)
    # [2235.8, 508, 508]: a right-hand arc
    assert at(t, 2300.0) == pytest.approx(-1 / 508, abs=1e-15)
    # [28788.8, -340.1, -340.1]: the tightest curve is left-hand
    assert at(t, 28830.0) == pytest.approx(1 / 340.1, abs=1e-15)
    # [3705.7, 2896.2, 6246.2] to 3755.7: a transition between two right-hand radii, linear in kappa
    k = t.curvature[(t.station > 3705.7) & (t.station < 3755.7)]
    assert np.all(k < 0) and np.max(np.abs(np.diff(k, 2))) < 1e-15
    assert t.n_curves > 40 and t.max_cant == 0.0


# ---------------------------------------------------------------------- writer
@pytest.mark.parametrize("name", ["elements.yaml", "points_curvature.csv"])
def test_canonical_csv_round_trip(tmp_path, name):
    t = load_track(DATA / name, ds=0.5)
    out = write_track_csv(t, tmp_path / "out.csv")
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]  # no temp file left behind
    head = out.read_text().splitlines()[:7]
    assert head[0].startswith("# railslosh track, format 1")
    assert f"# name: {t.name}" in head and any(h.startswith("# converted from: ") for h in head)
    assert "station,curvature,cant" in head
    back = load_track(out, ds=0.5)
    assert back.name == t.name and back.description == t.description and not back.estimated
    assert np.array_equal(back.station, t.station)
    assert np.array_equal(back.curvature, t.curvature)
    assert np.array_equal(back.cant, t.cant)


def test_canonical_csv_keeps_estimated_flag(tmp_path):
    path = tmp_path / "xy.csv"
    s = np.linspace(0, 150, 40)
    path.write_text(
        "x,y\n"
        + "\n".join(f"{200 * math.sin(a / 200)!r},{200 * (1 - math.cos(a / 200))!r}" for a in s)
    )
    t = load_track(path, smoothing_length=20)
    assert t.estimated
    back = load_track(write_track_csv(t, tmp_path / "canon.csv"))
    assert back.estimated and np.array_equal(back.curvature, t.curvature)


def test_write_into_missing_directory(tmp_path):
    t = load_track(DATA / "elements.yaml")
    with pytest.raises(OutputError, match=r"nope: cannot write x.csv there \(No such file or dir"):
        write_track_csv(t, tmp_path / "nope" / "x.csv")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- malformed input
BAD_CASES = [
    # file, keyword arguments, substrings the one-line message must contain
    (
        "missing_column.csv",
        {},
        ["missing_column.csv", "line 1", "exactly one of the columns 'curvature'"],
    ),
    (
        "unknown_column.csv",
        {},
        ["line 1", "unknown column 'speed'", "allowed: station, curvature, radius, cant"],
    ),
    ("curvature_and_radius.csv", {}, ["exactly one of the columns"]),
    ("non_numeric.csv", {}, ["non_numeric.csv", "line 4", "curvature is 'abc', not a number"]),
    ("nan_value.csv", {}, ["line 3", "curvature is NaN"]),
    ("not_increasing.csv", {}, ["line 4", "station 50 m is not after 50 m", "strictly increasing"]),
    ("zero_radius.csv", {}, ["line 3", "radius is 0", "non-zero"]),
    ("zero_radius.yaml", {}, ["element 1 (arc)", "radius is 0"]),
    ("cant_too_large.csv", {}, ["line 3", "cant 0.25 m is too large", "|cant| <= 0.2 m"]),
    ("cant_too_large.yaml", {}, ["element 2 (arc)", "cant 0.25 m", "|cant| <= 0.2 m"]),
    (
        "transition_no_radius.yaml",
        {},
        ["element 2 (transition)", "'radius_start' missing", "inf for the straight end"],
    ),
    (
        "unknown_kind.yaml",
        {},
        ["element 2", "unknown element kind 'spiral'", "straight, arc, transition"],
    ),
    ("nonpositive_length.yaml", {}, ["element 2 (arc)", "length 0 m", "must be > 0"]),
    ("broken.yaml", {}, ["broken.yaml", "not valid YAML", "line"]),
    ("no_linestring.geojson", {}, ["no_linestring.geojson", "no LineString"]),
    ("two_points.csv", {}, ["two_points.csv", "at least 3 points, got 2"]),
    ("close_points.csv", {}, ["line 3 and line 4", "0.5 mm apart", "at least 1 mm"]),
    (
        "branches.geojson",
        {"line_name": "Gabelbahn"},
        ["'Gabelbahn'", "branches", "3 ways meet", "way/1"],
    ),
    (
        "gaps.geojson",
        {"line_name": "Lueckenbahn"},
        ["'Lueckenbahn'", "has gaps", "2 separate pieces"],
    ),
    ("ttobench_zero_radius.json", {}, ["entry 2", "radius at start is 0"]),
    ("ttobench_not_increasing.json", {}, ["entry 3", "strictly increasing"]),
    ("track.txt", {}, ["track.txt", "unknown track format '.txt'", "allowed: .csv"]),
    ("does_not_exist.csv", {}, ["does_not_exist.csv", "no such track file"]),
]


@pytest.mark.parametrize("name, kwargs, parts", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_input_gives_one_clear_track_error(name, kwargs, parts):
    with pytest.raises(TrackError) as info:
        load_track(BAD / name, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, message


def test_several_linestrings_need_a_line_name():
    with pytest.raises(TrackError) as info:
        load_track(DATA / "two_lines.geojson")
    message = str(info.value)
    assert (
        "4 LineStrings" in message
        and "'Testbahn' (3 ways)" in message
        and "'Andere Bahn' (1 way)" in message
    )
    with pytest.raises(TrackError, match="no LineString has name 'Nordbahn'.*'Testbahn'"):
        load_track(DATA / "two_lines.geojson", line_name="Nordbahn")


def test_polyline_options_are_ignored_for_design_data():
    # one set of workflow track_options serves tracks of mixed formats
    plain = load_track(DATA / "elements.yaml")
    t = load_track(DATA / "elements.yaml", line_name="Traisentalbahn", smoothing_length=80)
    assert np.array_equal(t.curvature, plain.curvature) and not t.estimated


def test_json_that_is_neither_format(tmp_path):
    p = tmp_path / "other.json"
    p.write_text(json.dumps({"hello": 1}))
    with pytest.raises(TrackError, match="neither a TTOBench track"):
        load_track(p)


def test_bad_ds():
    with pytest.raises(TrackError, match="ds must be a positive number"):
        load_track(DATA / "elements.yaml", ds=-1)


def test_reverse_cant_is_rejected_naming_the_station_unless_allowed():
    path = BAD / "reverse_cant.yaml"
    with pytest.raises(
        TrackError,
        match=r"reverse_cant.yaml: cant -0.002 m at station 101 m "
        r"lies on the inner rail",
    ):
        load_track(path, ds=0.5)
    t = load_track(path, ds=0.5, allow_reverse_cant=True)
    assert t.cant.min() == pytest.approx(-0.08)


def test_track_info_warns_when_a_track_starts_in_a_curve(tmp_path, capsys):
    from railslosh.cli.main import main

    path = tmp_path / "in-curve.yaml"
    path.write_text("name: in-curve\nelements:\n  - {kind: arc, length: 200, radius: 500}\n")
    assert main(["track", "info", str(path)]) == 0
    assert "warning: the track starts inside a curve" in capsys.readouterr().out
