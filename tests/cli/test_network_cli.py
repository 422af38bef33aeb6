"""``railslosh network info``: the lines and tracks of a network, the skipped ways by reason,
the totals; the Markdown form; a bad selection named without a traceback."""

import json

import pytest
from railslosh.cli.main import main


def _way(ident, lat, lon0, lon1, **tags):
    coords = [[round(lon0 + (lon1 - lon0) * k / 20, 7), lat] for k in range(21)]
    return {
        "type": "Feature",
        "properties": {"@id": f"way/{ident}", "railway": "rail", **tags},
        "geometry": {"type": "LineString", "coordinates": coords},
    }


@pytest.fixture
def network(tmp_path):
    feats = [
        _way(1, 48.0, 15.0, 15.05, name="Nordbahn", usage="main", maxspeed="100"),
        _way(2, 48.0, 15.05, 15.1, name="Nordbahn", usage="main", maxspeed="signals"),
        _way(3, 48.01, 15.0, 15.05, name="Kürzl", usage="branch", maxspeed="50 mph"),
        _way(4, 48.0001, 15.01, 15.04, service="siding"),
        _way(5, 48.02, 15.0, 15.01, name="Stub", usage="main"),
    ]
    path = tmp_path / "net.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return path


def test_info(network, capsys):
    assert main(["network", "info", str(network), "--verbose"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line}
    assert rows["nordbahn"][2] == "7.46"  # 0.1 deg of longitude at 48 N: 7.46 km
    assert rows["nordbahn"][-2:] == ["100", "50%"]  # one of its two ways has a limit
    assert rows["kuerzl"][-2:] == ["80.4672", "0%"]  # 50 mph
    assert "1  service=siding" in out and "1  shorter than min_length_m (2000 m)" in out
    assert "way/5" in out  # --verbose lists the skipped ways
    assert "total: 5 ways in the file = 3 in tracks + 2 skipped" in out


def test_markdown_and_selection(network, capsys):
    args = ["network", "info", str(network), "--markdown", "--service", "siding"]
    assert main([*args, "--min-length-m", "500"]) == 0
    out = capsys.readouterr().out
    assert "| Nordbahn | `nordbahn` | 7.46 | 2 |" in out
    # the siding taken in by its service tag, but it has no name or ref
    assert "| unnamed (no name or ref) | 1 |" in out
    assert "Ways in the file: 5 = 4 in tracks + 1 skipped." in out


def test_bad_line(network, capsys):
    assert main(["network", "info", str(network), "--lines", "Südbahn"]) == 2
    err = capsys.readouterr().err
    assert "--lines: 'Südbahn' is not a line of the network" in err and "Traceback" not in err
