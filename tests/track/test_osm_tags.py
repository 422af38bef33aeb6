"""OSM maxspeed values to km/h (track/osm_tags.py): units by their exact definitions, lists
and ranges by their lower value, the words and zones without a number, the direction."""

import pytest
from railslosh.track.osm_tags import parse_maxspeed, way_maxspeed

MPH = 1.609344  # km/h: the international yard and pound (1959), exact
KNOT = 1.852  # km/h: the international nautical mile (1929), exact


@pytest.mark.parametrize(
    ("value", "kmh", "reason"),
    [
        ("100", 100.0, "km/h"),
        (" 80 ", 80.0, "km/h"),
        (120, 120.0, "km/h"),
        ("62.5", 62.5, "km/h"),
        ("60 km/h", 60.0, "km/h"),
        ("60 kmh", 60.0, "km/h"),
        ("60 mph", 96.56064, "mph"),
        ("60mph", 60 * MPH, "mph"),
        ("10 knots", 10 * KNOT, "knots"),
        ("80;100", 80.0, "km/h, lowest of a list"),
        ("100;80", 80.0, "km/h, lowest of a list"),
        ("signals;60", 60.0, "km/h, lowest of a list"),
        ("80-100", 80.0, "km/h, lowest of a range"),
        ("30-40 mph", 30 * MPH, "mph, lowest of a range"),
        (None, None, "missing"),
        ("", None, "missing"),
        ("signals", None, "'signals'"),
        ("none", None, "'none'"),
        ("walk", None, "'walk'"),
        ("RO:urban", None, "implicit zone"),
        ("AT:rural", None, "implicit zone"),
        ("fast", None, "unreadable 'fast'"),
        ("60 furlongs", None, "unknown unit '60 furlongs'"),
        ("0", None, "not a positive speed '0'"),
        (True, None, "unreadable True"),
    ],
)
def test_parse_maxspeed(value, kmh, reason):
    got, why = parse_maxspeed(value)
    assert why == reason
    if kmh is None:
        assert got is None
    else:
        assert got == pytest.approx(kmh, rel=1e-15)


def test_direction_of_travel():
    tags = {"maxspeed": "100", "maxspeed:forward": "80", "maxspeed:backward": "60 mph"}
    assert way_maxspeed(tags, True) == (80.0, "km/h", "maxspeed:forward")
    v, why, tag = way_maxspeed(tags, False)
    assert (v, why, tag) == (pytest.approx(60 * MPH), "mph", "maxspeed:backward")
    # only one direction tagged: the other falls back to maxspeed
    assert way_maxspeed({"maxspeed": "100", "maxspeed:forward": "80"}, False)[:2] == (100.0, "km/h")
    # a directional word without a number falls back to maxspeed, else keeps its reason
    assert way_maxspeed({"maxspeed": "90", "maxspeed:backward": "signals"}, False)[0] == 90.0
    assert way_maxspeed({"maxspeed:backward": "signals"}, False) == (
        None,
        "'signals'",
        "maxspeed:backward",
    )
    assert way_maxspeed({}, True) == (None, "missing", "maxspeed")
