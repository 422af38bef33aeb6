"""railslosh.io.check: a whole result file passes, the same file cut short does not."""

import json
import struct
import zlib

import pytest
from railslosh.io.check import problem


def _png(width=3, height=2) -> bytes:
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    raw = b"".join(b"\x00" + b"\x80" * (3 * width) for _ in range(height))
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


GEOJSON = (
    json.dumps(
        {
            "type": "FeatureCollection",
            "features": [
                {
                    "type": "Feature",
                    "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},
                    "properties": {"rail": "left", "p_hot_spot": 0.25},
                }
            ],
        }
    )
    + "\n"
)
CSV = "output,parameter,S1,ST\nhot_spot_ratio_right,speed_kmh,0.5,0.6\nx,fill_level,0.1,0.2\n"
SVG = '<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg">\n<g/>\n</svg>\n'
MD = "# Study\n\ntext\n\n## Configuration\n\n```yaml\nstudy: x\nn: 16\n```\n"

CASES = {
    "a.png": _png(),
    "a.geojson": GEOJSON.encode(),
    "a.json": b'{"stop": true}\n',
    "a.csv": CSV.encode(),
    "a.svg": SVG.encode(),
    "a.md": MD.encode(),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_whole_file_passes_and_every_cut_of_it_fails(tmp_path, name):
    data = CASES[name]
    path = tmp_path / name
    path.write_bytes(data)
    assert problem(path, last_section="## Configuration", ends_with="```\n") is None
    # cut after every byte (a few bytes into the file up to one byte short)
    for n in range(1, len(data)):
        path.write_bytes(data[:n])
        why = problem(path, last_section="## Configuration", ends_with="```\n")
        # a CSV cut exactly at a line end is a shorter but whole table, a JSON or SVG file
        # without its final newline a whole one
        if name == "a.csv" and data[:n].endswith(b"\n"):
            continue
        if name.endswith(("json", ".svg")) and data[:n] == data.rstrip():
            continue
        assert why, f"{name} cut at {n} of {len(data)} bytes passed"


def test_the_reason_names_what_is_wrong(tmp_path):
    png = tmp_path / "f.png"
    png.write_bytes(_png()[:-5])
    assert problem(png) == "truncated (no PNG end chunk)"
    png.write_bytes(b"GIF89a" + b"\x00" * 60)
    assert problem(png) == "not a PNG file (no PNG signature)"
    gj = tmp_path / "s.geojson"
    gj.write_text(GEOJSON[:40])
    assert problem(gj).startswith("not valid JSON")
    gj.write_text("[1, 2]\n")
    assert problem(gj) == "not a GeoJSON object (no 'type')"
    csv = tmp_path / "t.csv"
    csv.write_text("a,b\n1,2\n3\n")
    assert problem(csv) == "line 3 has 1 fields, the header 2"
    md = tmp_path / "r.md"
    md.write_text("# Study\n\n## Track\n")
    why = problem(md, last_section="## Configuration")
    assert why == "truncated (no '## Configuration' section)"
    md.write_bytes("# Étude\n".encode()[:3])
    assert "UTF-8" in problem(md)
    assert problem(tmp_path / "missing.png").startswith("unreadable")
    other = tmp_path / "x.nc"
    other.write_bytes(b"\x00")
    assert problem(other) is None  # NetCDF files are checked where a job reads them
