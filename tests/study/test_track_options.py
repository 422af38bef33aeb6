"""Options per track (issue 22, item 5): a ``tracks:`` entry takes its own ``line_name``,
``ds``, ``cant`` and ``design_speed_kmh``, checked before any job runs; a GeoJSON file whose
ways all belong to one line needs no name."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ROOT, SCHEMA, tiny_config
from railslosh.errors import TrackError, UserError
from railslosh.study.config import validate_study
from railslosh.study.config.tracks import track_entries
from railslosh.track import polyline
from railslosh.track.readers import load_track

PAPER = "tracks/paper-path.yaml"
OSM = ROOT.parent / "shared" / "tracks" / "osm-st-poelten" / "Sankt_Poelten.geojson"


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _ways(tmp_path, names):
    """A GeoJSON file of consecutive ways along a gentle arc, one per name."""
    feats, lon = [], 16.0
    for i, name in enumerate(names):
        pts = [[lon + 0.001 * j, 48.0 + 1e-5 * (i * 10 + j) ** 2 / 50] for j in range(11)]
        lon = pts[-1][0]
        props = {} if name is None else {"name": name}
        feats.append(
            {
                "type": "Feature",
                "properties": props,
                "geometry": {"type": "LineString", "coordinates": pts},
            }
        )
        if i + 1 < len(names):  # the next way starts at this one's last node
            lon = pts[-1][0] - 0.001
    for i in range(1, len(feats)):
        feats[i]["geometry"]["coordinates"][0] = feats[i - 1]["geometry"]["coordinates"][-1]
    path = tmp_path / "line.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return path


def test_one_line_needs_no_name(tmp_path):
    path = _ways(tmp_path, ["Kremser Bahn", "Kremser Bahn", "Kremser Bahn"])
    assert polyline.check_line_choice(path) == "Kremser Bahn"
    named = load_track(path, line_name="Kremser Bahn")
    unnamed = load_track(path)
    np.testing.assert_array_equal(unnamed.curvature, named.curvature)
    assert unnamed.name == "Kremser Bahn"


def test_two_lines_need_a_name(tmp_path):
    path = _ways(tmp_path, ["A", "B"])
    with pytest.raises(TrackError, match="choose one line by its name"):
        polyline.check_line_choice(path)
    with pytest.raises(TrackError, match="choose one line by its name"):
        load_track(path)
    assert polyline.check_line_choice(path, "B") == "B"


def test_entry_options_override_the_study_options():
    cfg = validate_study(
        tiny_config(
            tracks=[
                PAPER,
                {
                    "file": PAPER,
                    "name": "canted",
                    "ds": 1.0,
                    "cant": "design_rule",
                    "design_speed_kmh": 60,
                },
            ],
            track_options={"ds": 0.5, "speed_limits": "none"},
        ),
        SCHEMA,
    )
    opts = {e["name"]: e["options"] for e in track_entries(cfg)}
    assert opts["paper-path"]["ds"] == 0.5 and opts["paper-path"]["cant"] == "from_file"
    assert opts["canted"]["ds"] == 1.0 and opts["canted"]["cant"] == "design_rule"
    assert opts["canted"]["design_speed_kmh"] == 60
    # the options are what load_track takes
    trk = load_track(PAPER, **{k: v for k, v in opts["canted"].items() if v is not None})
    assert trk.ds == 1.0 and trk.cant_source == "design_rule at 60 km/h"


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (
            {"file": PAPER, "cant": "design_rule"},
            "tracks[0] (tracks/paper-path.yaml): cant: design_rule needs design_speed_kmh",
        ),
        (
            {"file": PAPER, "design_speed_kmh": 80},
            "tracks[0].design_speed_kmh: only used with cant: design_rule",
        ),
        ({"file": PAPER, "ds": 7.0}, "tracks[0].ds = 7 m: the station step must be at most"),
        ({"file": PAPER, "ds": 0.3}, "tracks[0].ds = 0.3 m: model.segment_length = 10 m must be"),
        ({"file": PAPER, "cant": "design"}, "tracks[0].cant"),
        ({"file": PAPER, "speed_limit": 3}, "tracks[0].speed_limit: unknown key"),
    ],
)
def test_bad_track_options_fail_before_any_job(entry, message):
    with pytest.raises(UserError) as exc:
        validate_study(tiny_config(tracks=[entry]), SCHEMA)
    assert message in str(exc.value)


def test_a_geojson_study_without_its_line_fails_in_the_check(tmp_path):
    path = _ways(tmp_path, ["A", "B"])
    with pytest.raises(UserError, match=r"tracks\[0\]: .*choose one line by its name"):
        validate_study(tiny_config(tracks=[str(path)]), SCHEMA)
    validate_study(tiny_config(tracks=[{"file": str(path), "line_name": "A"}]), SCHEMA)
    with pytest.raises(UserError, match=r"tracks\[0\]: .*no LineString has name 'C'"):
        validate_study(tiny_config(tracks=[{"file": str(path), "line_name": "C"}]), SCHEMA)


@pytest.mark.skipif(not OSM.is_file(), reason="../shared/tracks is absent")
def test_osm_export_needs_its_line_name_in_the_check():
    with pytest.raises(UserError, match="choose one line by its name"):
        validate_study(tiny_config(tracks=[str(OSM)]), SCHEMA)
    cfg = validate_study(
        tiny_config(tracks=[{"file": str(OSM), "line_name": "Traisentalbahn"}]), SCHEMA
    )
    assert track_entries(cfg)[0]["options"]["line_name"] == "Traisentalbahn"


def test_origin_georeferences_a_local_track_for_its_geojson():
    """tracks[i].origin (lon, lat, bearing of the first heading) makes a local track one with
    a place on the Earth: it joins the tracks that get segments.geojson; a bad one is refused
    with one line naming the key."""
    from railslosh.study.config import geographic_tracks, track_origins

    cfg = tiny_config(
        tracks=[{"file": PAPER, "origin": {"lon": 9.3767, "lat": 47.4245, "bearing_deg": 30}},
                "tracks/main-line.yaml"]
    )  # fmt: skip
    study = validate_study(cfg, SCHEMA)
    assert geographic_tracks(study) == ["paper-path"]
    assert track_origins(study) == {
        "paper-path": {"lon": 9.3767, "lat": 47.4245, "bearing_deg": 30},
        "main-line": None,
    }
    bad = tiny_config(tracks=[{"file": PAPER, "origin": {"lon": 9.3767, "lat": 95}}])
    with pytest.raises(UserError, match=r"tracks\[0\]\.origin\.lat"):
        validate_study(bad, SCHEMA)
