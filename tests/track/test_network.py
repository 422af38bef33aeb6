"""An OSM network as a track source: grouping, exclusions, through-path chaining, accounting,
names (track/network.py); the tracks built from their chains with their speed limits
(track/polyline.py); the St. Poelten export (../shared, skipped where absent)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from railslosh.errors import TrackError
from railslosh.study.config.tracks import RESERVED_TRACK_NAMES, TRACK_NAME
from railslosh.track.network import check_select, read_network, slug
from railslosh.track.polyline import load_geojson, load_network_track

REPO = Path(__file__).resolve().parents[2]
OSM = REPO.parent / "shared" / "tracks" / "osm-st-poelten" / "Sankt_Poelten.geojson"
LON0, LAT0 = 15.6, 48.2
# metres per degree at LAT0 on the WGS84 ellipsoid (the test's own, for building positions)
_W = 1 - 6.69437999014e-3 * math.sin(math.radians(LAT0)) ** 2
M_LON = math.radians(1) * math.cos(math.radians(LAT0)) * 6378137.0 / math.sqrt(_W)
M_LAT = math.radians(1) * 6378137.0 * (1 - 6.69437999014e-3) / _W**1.5


def pt(x, y):
    """[lon, lat] of a point x m east, y m north of (LON0, LAT0), rounded as OSM stores it."""
    return [round(LON0 + x / M_LON, 7), round(LAT0 + y / M_LAT, 7)]


def line(x0, y0, x1, y1, n=5):
    return [pt(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n + 1)]


def way(ident, coords, **tags):
    props = {"@id": f"way/{ident}", "railway": "rail", **tags}
    return {
        "type": "Feature",
        "properties": props,
        "geometry": {"type": "LineString", "coordinates": coords},
    }


MAIN = {"name": "Alpha", "usage": "main"}
D = math.radians(10.0)  # the branch leaves at 10 degrees


def synthetic():
    """A double-track line with a crossover and a branch, a yard, a line with a gap, and ways
    that every exclusion applies to; returns the FeatureCollection."""
    bx, by = 2000 + 2500 * math.cos(D), -2500 * math.sin(D)
    feats = [
        # track A (y = 0): 0-1000-2000-3000, in file order and direction
        way(1, line(0, 0, 1000, 0), maxspeed="100", **MAIN),
        # track B (y = 4): 0-1100-2000-3000, its middle way drawn backwards
        way(2, line(0, 4, 1100, 4), maxspeed="90", **MAIN),
        way(
            3,
            line(2000, 0, 1000, 0)[::-1],
            **{"maxspeed": "120", "maxspeed:forward": "80", "maxspeed:backward": "60"},
            **MAIN,
        ),
        way(
            4,
            line(2000, 4, 1100, 4),
            **{"maxspeed:forward": "70", "maxspeed:backward": "50"},
            **MAIN,
        ),
        way(5, line(2000, 0, 3000, 0), maxspeed="signals", **MAIN),
        way(6, line(2000, 4, 3000, 4), maxspeed="60 mph", **MAIN),
        # a crossover A(1000, 0) -> B(1100, 4) tagged as part of the line: not a through route
        way(7, line(1000, 0, 1100, 4, 2), **MAIN),
        # a branch of the same line leaving A at 2000 m by 10 degrees: a path of its own
        way(8, line(2000, 0, bx, by), maxspeed="80;100", **MAIN),
        # a yard beside A, and a crossover tagged as one
        way(9, line(500, -10, 2500, -10), service="yard", name="Alpha"),
        way(10, line(1500, 0, 1600, 4, 2), service="crossover"),
        # a line with a gap of 50 m, and a short third piece
        way(11, line(0, 500, 2500, 500), name="Güterbahn Pölten", usage="branch"),
        way(12, line(2550, 500, 5000, 500), name="Güterbahn Pölten", usage="branch"),
        way(13, line(6000, 500, 6300, 500), name="Güterbahn Pölten", usage="branch"),
        # a way with a ref only; the exclusions
        way(14, line(0, 900, 2100, 900), ref="101 01", usage="main"),
        way(15, line(0, 1000, 3000, 1000), usage="main"),  # no name, no ref
        way(16, line(0, 1100, 3000, 1100), name="Museum", usage="tourism"),
        way(17, line(0, 1200, 3000, 1200), name="Old", usage="main", railway="disused"),
        {
            "type": "Feature",
            "properties": {"@id": "node/18"},
            "geometry": {"type": "Point", "coordinates": pt(0, 0)},
        },
        way(19, line(0, 1300, 3000, 1300), name="Logs", usage="main"),  # a reserved name
    ]
    return {
        "type": "FeatureCollection",
        "copyright": "OpenStreetMap contributors",
        "features": feats,
    }


@pytest.fixture
def net_file(tmp_path):
    path = tmp_path / "net.geojson"
    path.write_text(json.dumps(synthetic()))
    return path


def chains(net):
    return {t.name: [(ident, fwd) for _, ident, fwd in t.chain] for t in net.tracks}


def test_tracks_their_ways_and_directions(net_file):
    net = read_network(net_file, reserved=RESERVED_TRACK_NAMES)
    assert chains(net) == {
        # track A: the through route at 1000 m (not the crossover), at 2000 m (not the branch)
        "alpha-1": [("way/1", True), ("way/3", True), ("way/5", True)],
        # track B in the direction of its first way: way/4 run against its node order
        "alpha-2": [("way/2", True), ("way/4", False), ("way/6", True)],
        "alpha-3": [("way/8", True)],  # the branch, 2500 m
        "gueterbahn-poelten-1": [("way/11", True)],  # the gap splits the line
        "gueterbahn-poelten-2": [("way/12", True)],
        "101-01": [("way/14", True)],
        "logs-b": [("way/19", True)],  # 'logs' is reserved
    }
    assert {t.name: t.line for t in net.tracks}["101-01"] == "101 01"
    assert [t.number for t in net.tracks if t.line == "Alpha"] == [1, 2, 3]
    lengths = {t.name: t.length_m for t in net.tracks}
    assert lengths["alpha-1"] == pytest.approx(3000.0, rel=1e-5)
    assert lengths["alpha-3"] == pytest.approx(2500.0, rel=1e-4)  # (the test's flat degrees)


def test_every_way_accounted_with_its_reason(net_file):
    net = read_network(net_file, reserved=RESERVED_TRACK_NAMES)
    reasons = {ident: why for ident, _, why in net.skipped.values()}
    assert reasons == {
        "way/7": "shorter than min_length_m (2000 m)",
        "way/9": "service=yard",
        "way/10": "service=crossover",
        "way/13": "shorter than min_length_m (2000 m)",
        "way/15": "unnamed (no name or ref)",
        "way/16": "usage=tourism not selected",
        "way/17": "railway=disused",
        "node/18": "not a LineString (Point)",
    }
    in_tracks = [i for t in net.tracks for i, _, _ in t.chain]
    assert len(in_tracks) == len(set(in_tracks))
    assert sorted(in_tracks + list(net.skipped)) == list(range(net.n_ways))


def test_selection(net_file):
    net = read_network(net_file, {"service": ["yard"], "lines": ["Alpha"], "min_length_m": 50})
    assert "way/9" in [i for t in net.tracks for _, i, _ in t.chain]  # the yard, taken in
    assert "way/7" in [i for t in net.tracks for _, i, _ in t.chain]  # 100 m, now long enough
    assert {t.line for t in net.tracks} == {"Alpha"}
    assert {why for _, line, why in net.skipped.values() if line == "Güterbahn Pölten"} == {
        "line not selected"
    }
    tourism = read_network(net_file, {"usage": ["tourism"]})
    assert [t.name for t in tourism.tracks] == ["museum"]


@pytest.mark.parametrize(
    ("select", "message"),
    [
        ({"lines": "Alpha", "colour": 1}, "select.colour: unknown key; allowed: lines"),
        ({"service": ["depot"]}, "select.service: 'depot' is not one of yard, siding"),
        ({"min_length_m": -1}, "select.min_length_m: a length in m >= 0"),
        ({"usage": [1]}, "select.usage: a list of names"),
    ],
)
def test_bad_selection(select, message):
    with pytest.raises(TrackError, match=message.replace(".", r"\.")):
        check_select(select)


def test_names():
    assert slug("Güterzugumfahrung St. Pölten") == "gueterzugumfahrung-st-poelten"
    assert slug("Straße  Ärger/Öl-Ü") == "strasse-aerger-oel-ue"
    assert slug("Čierna nad Tisou") == "cierna-nad-tisou"
    assert slug("---") == "line"


def test_network_track_polyline_is_the_ways_in_chain_order(net_file):
    net = read_network(net_file)
    feats = synthetic()["features"]
    t = next(t for t in net.tracks if t.name == "alpha-2")
    track = load_network_track(net_file, t.entry(), ds=1.0)
    assert "way/2, way/4 (reversed), way/6" in track.description
    expect = []
    for i, _, forward in t.chain:
        c = feats[i]["geometry"]["coordinates"]
        c = c if forward else c[::-1]
        expect += c if not expect else c[1:]
    np.testing.assert_allclose(track.lonlat, np.array(expect), rtol=0, atol=1e-9)
    assert "line 'Alpha', track 2" in track.description and "way/4 (reversed)" in track.description
    assert track.length == pytest.approx(3000.0, abs=1.0)  # floor(L / ds) ds, L ~ 3000 m


def test_network_track_speed_limits_by_direction(net_file):
    net = read_network(net_file)
    by = {t.name: t for t in net.tracks}
    a = load_network_track(net_file, by["alpha-1"].entry(), ds=1.0)
    b = load_network_track(net_file, by["alpha-2"].entry(), ds=1.0)
    kmh = lambda tr, s: tr.speed_limit[int(round(s / tr.ds))] * 3.6  # noqa: E731
    # A: 100; way/3 run along its node order: maxspeed:forward 80; 'signals': no limit
    assert kmh(a, 500) == pytest.approx(100.0, rel=1e-12)
    assert kmh(a, 1500) == pytest.approx(80.0, rel=1e-12)
    assert math.isnan(kmh(a, 2500))
    # B: way/4 run against its node order: maxspeed:backward 50; 60 mph = 96.56064 km/h
    assert kmh(b, 500) == pytest.approx(90.0, rel=1e-12)
    assert kmh(b, 1500) == pytest.approx(50.0, rel=1e-12)
    assert kmh(b, 2500) == pytest.approx(96.56064, rel=1e-12)
    # the boundaries: the stations either side of 1100 m along B belong to way/2 and way/4
    assert kmh(b, 1098) == pytest.approx(90.0) and kmh(b, 1102) == pytest.approx(50.0)
    assert "OSM maxspeed on 2 of 3 ways" in a.speed_limit_source
    assert "1 'signals'" in a.speed_limit_source
    branch = load_network_track(net_file, by["alpha-3"].entry(), ds=1.0)
    assert np.nanmax(branch.speed_limit) * 3.6 == pytest.approx(80.0)  # "80;100": the lower
    ref = load_network_track(net_file, by["101-01"].entry(), ds=1.0)
    assert ref.speed_limit is None and ref.speed_limit_source == ""  # no maxspeed tag at all


def test_a_changed_file_is_named(net_file):
    net = read_network(net_file)
    entry = net.tracks[0].entry()
    entry["chain"][0][1] = "way/999"
    with pytest.raises(TrackError, match="not way/999: the file changed"):
        load_network_track(net_file, entry, ds=1.0)


def test_the_expansion_imports_no_numpy(net_file):
    code = (
        "import sys\n"
        "from railslosh.study.config.tracks import track_entries\n"
        f"e = track_entries({{'tracks': [{{'network': {str(net_file)!r}}}]}})\n"
        "assert len(e) == 7, e\n"
        "print(' '.join(m for m in ('numpy', 'xarray', 'pandas', 'scipy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


# ---------------------------------------------------------------------- St. Poelten (../shared)
needs_osm = pytest.mark.skipif(not OSM.exists(), reason="../shared OSM export not present")


@needs_osm
def test_st_poelten_accounting_and_names():
    net = read_network(OSM, reserved=RESERVED_TRACK_NAMES)
    raw = json.loads(OSM.read_text())["features"]
    in_tracks = [i for t in net.tracks for i, _, _ in t.chain]
    assert len(in_tracks) == len(set(in_tracks))
    assert sorted(in_tracks + list(net.skipped)) == list(range(len(raw))) and len(raw) == 1779
    for t in net.tracks:
        assert TRACK_NAME.fullmatch(t.name) and t.name not in RESERVED_TRACK_NAMES
        assert t.length_m >= 2000
        for i, ident, _ in t.chain:  # only main and branch running lines
            props = raw[i]["properties"]
            assert props["@id"] == ident and "service" not in props
            assert props["usage"] in ("main", "branch")
    assert len({t.name for t in net.tracks}) == len(net.tracks)
    # every service way skipped for its service tag (665 in the file)
    assert sum(n for r, n in net.reasons().items() if r.startswith("service=")) == 665
    lines = net.by_line()
    # double track: two running tracks of nearly the same length (within 1 %)
    for name in ("Güterzugumfahrung St. Pölten",):
        a, b = (t.length_m for t in lines[name])
        assert abs(a - b) < 0.02 * max(a, b)
    assert len(lines["Kremser Bahn"]) == 1 and len(lines["Westbahn"]) == 4


@needs_osm
def test_st_poelten_kremser_bahn_as_the_single_line_read():
    net = read_network(OSM)
    (t,) = net.by_line()["Kremser Bahn"]
    track = load_network_track(OSM, t.entry(), ds=1.0)
    single = load_geojson(OSM, ds=1.0, line_name="Kremser Bahn")
    assert 15e3 < track.length < 20e3
    assert track.length == pytest.approx(single.length, abs=1.0)
    assert t.length_m == pytest.approx(track.length, rel=1e-3)  # pure-Python vs projected
    # the same polyline, possibly run the other way round
    a, b = track.lonlat, single.lonlat
    if np.abs(a[0] - b[0]).max() > 1e-9:
        b = b[::-1]
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    # the limits on each way are its tags (40..80 km/h) for the direction of travel
    raw = json.loads(OSM.read_text())["features"]
    starts = np.cumsum([0] + [len(raw[i]["geometry"]["coordinates"]) - 1 for i, _, _ in t.chain])
    from railslosh.track.polyline import project_lonlat

    x, y = project_lonlat(a[:, 0], a[:, 1])
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))
    for k, (i, _, forward) in enumerate(t.chain):
        props = raw[i]["properties"]
        key = "maxspeed:forward" if forward else "maxspeed:backward"
        want = float(props.get(key, props.get("maxspeed")))
        lo, hi = arc[starts[k]], arc[starts[k + 1] if k + 1 < len(t.chain) else -1]
        if hi - lo < 4 * track.ds:
            continue
        mid = 0.5 * (lo + hi)
        station = min(int(mid // track.ds), track.n_stations - 1)
        assert track.speed_limit[station] * 3.6 == pytest.approx(want, rel=1e-12)
    assert track.speed_limit_source == single.speed_limit_source


def test_the_order_of_the_file_does_not_matter(tmp_path, net_file):
    top = synthetic()
    top["features"] = top["features"][::-1]
    shuffled = tmp_path / "reversed.geojson"
    shuffled.write_text(json.dumps(top))
    a = read_network(net_file, reserved=RESERVED_TRACK_NAMES)
    b = read_network(shuffled, reserved=RESERVED_TRACK_NAMES)
    assert chains(b) == chains(a)
    assert sorted(r for _, r in (v[::2] for v in b.skipped.values())) == sorted(
        r for _, r in (v[::2] for v in a.skipped.values())
    )
