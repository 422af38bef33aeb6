"""Hot spots by curve: the segments merged into the curve (or straight) they belong to,
checked on a synthetic track with two curves whose stations, radii and sides are known."""

import numpy as np
import pytest
import xarray as xr
from railslosh.errors import StudyError
from railslosh.study.analysis.curves import curve_table, hot_spots_by_curve, track_elements
from railslosh.study.analysis.rail_field import hot_spot_table
from railslosh.track.geometry import CURVE_THRESHOLD

DS = 1.0
SEG = 10.0


def two_curve_track():
    """0-300 straight, 300-400 clothoid into R 400 m left to 700, clothoid out to 800,
    straight to 1200, R 250 m right 1200-1500 (no transitions), straight to 2000."""
    s = np.arange(0.0, 2000.0 + DS / 2, DS)
    k = np.zeros_like(s)
    k = np.where((s >= 300) & (s < 400), (s - 300) / 100 / 400, k)
    k = np.where((s >= 400) & (s < 700), 1 / 400, k)
    k = np.where((s >= 700) & (s < 800), (800 - s) / 100 / 400, k)
    k = np.where((s >= 1200) & (s < 1500), -1 / 250, k)
    return s, k


def field_of(p_right, p95_right):
    s, k = two_curve_track()
    n_seg = int(2000 / SEG)
    start = np.arange(n_seg) * SEG
    q = np.array([0.05, 0.5, 0.95])
    rel = np.ones((3, 2, n_seg))
    rel[2, 0] = p95_right
    rel[1, 0] = 1 + 0.5 * (p95_right - 1)
    p = np.zeros((2, n_seg))
    p[0] = p_right
    p[1, 100] = 1.0  # the left rail's hot spot always on the straight at 1000-1010 m
    return xr.Dataset(
        {
            "p_hot_spot": (("rail", "segment"), p),
            "relative_damage_quantile": (("quantile", "rail", "segment"), rel),
            "relative_damage_mean": (("rail", "segment"), rel[1]),
            "curvature": ("station", k),
        },
        coords={
            "rail": ["right", "left"],
            "segment": np.arange(n_seg),
            "segment_start": ("segment", start),
            "segment_end": ("segment", start + SEG),
            "segment_centre": ("segment", start + SEG / 2),
            "quantile": q,
            "station": s,
        },
        attrs={"crs": "local"},
    )


def test_track_elements_of_two_curves():
    s, k = two_curve_track()
    el = track_elements(s, k)
    assert el["kind"].tolist() == ["straight", "curve", "straight", "curve", "straight"]
    # a curve is where |k| > 1e-4 (R < 10 km): on the clothoids k = (s - 300) / 40 000 and
    # (800 - s) / 40 000, so the curve holds the stations 305..795 m
    assert CURVE_THRESHOLD == 1e-4
    np.testing.assert_allclose(el["start"], [0, 305, 796, 1200, 1500])
    np.testing.assert_allclose(el["end"], [305, 796, 1200, 1500, 2000])
    assert el["side"].tolist() == ["", "left", "", "right", ""]
    np.testing.assert_allclose(el["radius_m"].values[[1, 3]], [400.0, 250.0])
    assert np.isnan(el["radius_m"].values[[0, 2, 4]]).all()


def test_one_row_per_curve_with_its_km_and_radius():
    n_seg = 200
    p = np.zeros(n_seg)
    p95 = np.ones(n_seg)
    # 0.7 on five segments of the R 250 curve (1300-1350 m), 0.3 on three of the R 400 one
    p[130:135] = 0.7 / 5
    p[45:48] = 0.1
    p95[130:135] = [2.0, 2.4, 3.1, 2.2, 2.0]  # the worst: segment 132, centre 1325 m
    p95[45:48] = [1.5, 1.9, 1.7]  # segment 46, centre 465 m
    df = hot_spots_by_curve(field_of(p, p95), rails=["right"])
    assert len(df) == 2  # one row per curve, none for the segments with p = 0
    first, second = df.iloc[0], df.iloc[1]
    assert first["kind"] == "curve" and first["side"] == "right"
    assert first["radius_m"] == pytest.approx(250.0)
    assert first["p_hot_spot"] == pytest.approx(0.7)
    assert first["km_worst"] == pytest.approx(1.325)
    assert (first["km_start"], first["km_end"]) == pytest.approx((1.2, 1.5))
    assert first["relative_damage_p95"] == pytest.approx(3.1)
    assert second["side"] == "left" and second["radius_m"] == pytest.approx(400.0)
    assert second["p_hot_spot"] == pytest.approx(0.3)
    assert second["km_worst"] == pytest.approx(0.465)


def test_the_table_prints_km_to_three_decimals_and_both_rails():
    p = np.zeros(200)
    p[132] = 1.0
    f = field_of(p, np.ones(200))
    head, *body = curve_table(f)
    assert head[0] == "km (worst segment)"
    # equally likely (1 each): by km, the left rail's straight, then the right rail's curve
    assert [row[0] for row in body] == ["1.005", "1.325"]
    assert [row[4] for row in body] == ["left", "right"]
    assert body[0][2] == "–" and body[1][2] == "250"
    md = hot_spot_table(f)
    assert md.count("\n") == 3  # header, rule, two rows
    assert "curve 1.200-1.500" in md and "straight 0.796-1.200" in md


def test_geographic_track_gets_lon_lat_to_five_decimals():
    p = np.zeros(200)
    p[132] = 1.0
    f = field_of(p, np.ones(200))
    lon = 15.6 + np.arange(200) * 1e-4
    lat = 48.2 + np.arange(200) * 1e-5
    f = f.assign_coords(x=("segment", lon), y=("segment", lat))
    f.attrs["crs"] = "EPSG:4326"
    head, *body = curve_table(f, rails=["right"])
    assert head[-2:] == ["lon", "lat"]
    assert body[0][-2:] == [f"{lon[132]:.5f}", f"{lat[132]:.5f}"]


def test_bad_field_is_refused():
    with pytest.raises(StudyError, match="no 'curvature'"):
        hot_spots_by_curve(field_of(np.zeros(200), np.ones(200)).drop_vars("curvature"))
