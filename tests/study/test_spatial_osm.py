"""Along the rail on a real OpenStreetMap line (St. Poelten, ../shared; skipped where absent):
the GeoJSON's segments lie on the input polyline and carry field.nc's numbers."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from railslosh.study.analysis.along_rail import along_rail, geojson
from railslosh.study.design import problem, run_chunk, sample_dataset
from railslosh.track.polyline import project_lonlat
from railslosh.track.readers import load_track
from railslosh.track.store import read_track_netcdf, write_track_netcdf

OSM = (
    Path(__file__).resolve().parents[3]
    / "shared"
    / "tracks"
    / "osm-st-poelten"
    / "Sankt_Poelten.geojson"
)
pytestmark = pytest.mark.skipif(
    not OSM.exists(), reason="../shared/tracks (OSM St. Poelten) not present"
)


def _distance_to_polyline(px, py, x, y):
    """Distance of points (px, py) to the polyline (x, y), by exact point-segment distances."""
    ax, ay, bx, by = x[:-1], y[:-1], x[1:], y[1:]
    dx, dy = bx - ax, by - ay
    L2 = np.maximum(dx * dx + dy * dy, 1e-30)
    t = np.clip(((px[:, None] - ax) * dx + (py[:, None] - ay) * dy) / L2, 0.0, 1.0)
    qx, qy = ax + t * dx, ay + t * dy
    return np.sqrt((px[:, None] - qx) ** 2 + (py[:, None] - qy) ** 2).min(axis=1)


def test_osm_segments_lie_on_the_input_polyline_and_match_field(tmp_path):
    track = load_track(OSM, line_name="Traisentalbahn")
    write_track_netcdf(track, tmp_path / "track.nc")  # the workflow's route keeps lon/lat
    track = read_track_netcdf(tmp_path / "track.nc")
    assert track.lonlat is not None
    prob = problem(
        {
            "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.8},
            "speed_kmh": {"distribution": "uniform", "low": 30, "high": 60},
        }
    )
    samples = sample_dataset(prob, {"method": "sobol", "n": 8, "seed": 3})
    runs = run_chunk(track, samples, 0, samples.sizes["run"])
    field = along_rail(runs, samples, track, analysis={"convergence_resamples": 20, "seed": 1})
    assert field.attrs["refused"] == "" and field.attrs["crs"] != "local"
    fc = geojson(field, path=tmp_path / "segments.geojson")
    lon, lat = track.lonlat[:, 0], track.lonlat[:, 1]
    seg_lon = np.concatenate(
        [np.asarray(f["geometry"]["coordinates"])[:, 0] for f in fc["features"]]
    )
    seg_lat = np.concatenate(
        [np.asarray(f["geometry"]["coordinates"])[:, 1] for f in fc["features"]]
    )
    x, y = project_lonlat(np.r_[lon, seg_lon], np.r_[lat, seg_lat])  # one local plane for both
    d = _distance_to_polyline(x[lon.size :], y[lon.size :], x[: lon.size], y[: lon.size])
    assert d.max() < 0.5, d.max()
    # the properties are field.nc's numbers (written and read back)
    field.to_netcdf(tmp_path / "field.nc")
    with xr.open_dataset(tmp_path / "field.nc") as stored:
        field = stored.load()
    for f in fc["features"][:: max(1, len(fc["features"]) // 25)]:
        prop = f["properties"]
        row = field.sel(rail=prop["rail"]).isel(segment=int(prop["segment"]))
        assert prop["p_hot_spot"] == pytest.approx(float(row["p_hot_spot"]), abs=1e-9)
        assert prop["dominant_parameter"] == str(row["dominant_parameter"].values)
