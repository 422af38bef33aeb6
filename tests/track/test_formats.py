"""The track-format registry: which files are in lon/lat, told without parsing them whole."""

import json

from conftest import ROOT
from railslosh.track.formats import FORMATS, format_of, is_geographic

TTOBENCH = ROOT.parent / "shared" / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"


def test_geographic_by_suffix_and_by_content(tmp_path):
    line = {"type": "LineString", "coordinates": [[16.0, 48.0], [16.01, 48.0]]}
    as_json = tmp_path / "line.json"
    as_json.write_text(json.dumps(line))
    tto = tmp_path / "tto.json"
    tto.write_text(json.dumps({"curvatures": {"values": [[0, "infinity", "infinity"]]}}))
    assert is_geographic(tmp_path / "any.geojson")  # every .geojson file is
    assert is_geographic(as_json) and format_of(as_json, line).geographic
    assert not is_geographic(tto) and not is_geographic(ROOT / "tracks" / "paper-path.yaml")
    assert not is_geographic(tmp_path / "missing.json")
    if TTOBENCH.exists():
        assert not is_geographic(TTOBENCH)
    assert [f.name for f in FORMATS.values() if f.geographic] == ["geojson"]
