"""A ``tracks:`` entry ``{network: FILE, select: {...}}``: its expansion into one track per
running track (study/config/tracks.py) and the messages of a bad entry, before any job."""

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from railslosh.errors import UserError
from railslosh.study.config import track_entries, validate_study

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TINY = yaml.safe_load((ROOT / "tests" / "configs" / "tiny.yaml").read_text())


def _way(ident, lat, lon0, lon1, **tags):
    coords = [[round(lon0 + (lon1 - lon0) * k / 10, 7), lat] for k in range(11)]
    return {
        "type": "Feature",
        "properties": {"@id": f"way/{ident}", "railway": "rail", **tags},
        "geometry": {"type": "LineString", "coordinates": coords},
    }


@pytest.fixture
def network(tmp_path):
    """Double-track 'Nordbahn' (two ways each, ~7.5 km), single-track 'Kürzl' (~3.7 km), a
    siding, and a short 'Stub'."""
    m = dict(name="Nordbahn", usage="main", maxspeed="100")
    feats = [
        _way(1, 48.0, 15.0, 15.05, **m),
        _way(2, 48.0, 15.05, 15.1, **m),
        _way(3, 48.00004, 15.0, 15.05, **m),
        _way(4, 48.00004, 15.1, 15.05, **m),
        _way(5, 48.01, 15.0, 15.05, name="Kürzl", usage="branch"),
        _way(6, 48.0001, 15.01, 15.04, service="siding"),
        _way(7, 48.02, 15.0, 15.01, name="Stub", usage="main"),
    ]
    path = tmp_path / "net.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return path


def study(tracks, **over):
    cfg = copy.deepcopy(TINY)
    cfg.update(tracks=tracks, **over)
    return cfg


def test_expansion(network):
    cfg = validate_study(
        study(
            [
                {"network": str(network), "ds": 1.0},
                {
                    "network": str(network),
                    "select": {"lines": ["Kürzl"]},
                    "irregularity": {"spectrum": "fra", "class": 4},
                },
            ]
        ),
        SCHEMA,
    )
    entries = track_entries(cfg)
    assert [e["name"] for e in entries] == ["nordbahn-1", "nordbahn-2", "kuerzl", "kuerzl-fra4"]
    first = entries[0]
    assert first["file"] == str(network) and first["options"]["ds"] == 1.0
    assert first["options"]["network"] == first["network"]  # what prepare_track gets
    assert first["network"]["line"] == "Nordbahn" and first["network"]["number"] == 1
    assert [c[1:] for c in first["network"]["chain"]] == [["way/1", True], ["way/2", True]]
    # the second running track in the direction of its first way, way/4 reversed
    assert [c[1:] for c in entries[1]["network"]["chain"]] == [["way/3", True], ["way/4", False]]
    assert entries[3]["irregularity"]["spectrum"] == "fra" and entries[2]["irregularity"] is None
    assert [e["entry"] for e in entries] == [0, 0, 0, 1]


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (
            {"select": {"lines": ["Südbahn"]}},
            "tracks[0].select.lines: 'Südbahn' is not a line of the network",
        ),
        (
            {"select": {"line": ["Nordbahn"]}},
            "tracks[0].select.line: unknown key; allowed: lines, usage, service, min_length_m",
        ),
        (
            {"select": {"service": ["depot"]}},
            "tracks[0].select.service[0]: 'depot' is not one of yard, siding, crossover, spur",
        ),
        ({"select": {"min_length_m": -5}}, "tracks[0].select.min_length_m: must be >= 0"),
        ({"select": {"min_length_m": 1e5}}, "tracks[0]: the selection keeps no track"),
        ({"name": "x"}, "tracks[0].name: not taken by a network entry"),
        ({"line_name": "Nordbahn"}, "tracks[0].line_name: not taken by a network entry"),
        ({"file": "x.geojson"}, "tracks[0].file: not taken by a network entry"),
    ],
)
def test_bad_entries(network, entry, message):
    with pytest.raises(UserError) as err:
        validate_study(study([{"network": str(network), **entry}]), SCHEMA)
    assert message in str(err.value)


def test_missing_file_and_key(tmp_path):
    with pytest.raises(UserError, match=r"tracks\[0\]\.network: file '.*nope.geojson' does not"):
        validate_study(study([{"network": str(tmp_path / "nope.geojson")}]), SCHEMA)
    with pytest.raises(UserError, match=r"tracks\[0\]: missing key 'file' .* or 'network'"):
        validate_study(study([{"ds": 1.0}]), SCHEMA)


def test_the_command_line_check(network, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(study([{"network": str(network), "select": {"usage": "x"}}])))
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(study([{"network": str(network)}])))
    run = [sys.executable, "-m", "railslosh.study.config", "--schema", str(SCHEMA)]
    out = subprocess.run([*run, str(bad)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 1 and "Traceback" not in out.stderr
    assert "tracks[0].select.usage: needs a list" in out.stderr
    out = subprocess.run([*run, str(good)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert "3 tracks" in out.stdout


def test_a_network_smooth_beside_irregular(network):
    from railslosh.study.config import scenario_pairs

    irr = {"spectrum": "erri", "level": "low"}
    cfg = validate_study(
        study([{"network": str(network)}, {"network": str(network), "irregularity": irr}]),
        SCHEMA,
    )
    assert scenario_pairs(cfg) == [
        ("nordbahn-1", "nordbahn-1-erri-low"),
        ("nordbahn-2", "nordbahn-2-erri-low"),
        ("kuerzl", "kuerzl-erri-low"),
    ]


def test_an_option_of_a_network_entry_is_named_by_its_entry(network):
    tracks = [str(ROOT / "tracks" / "paper-path.yaml"), {"network": str(network), "ds": 0.3}]
    with pytest.raises(UserError, match=r"tracks\[1\]\.ds = 0\.3 m: model\.segment_length"):
        validate_study(study(tracks), SCHEMA)
    twice = [{"network": str(network)}, {"network": str(network)}]
    with pytest.raises(UserError, match=r"tracks\[1\]: two tracks named 'nordbahn-1' .*select"):
        validate_study(study(twice), SCHEMA)
