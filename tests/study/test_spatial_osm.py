"""Along the rail on a real OpenStreetMap line (St. Poelten, ../shared; skipped where absent):
the GeoJSON, read back with geopandas, has both rails beside the OSM way and carries field.nc's
numbers."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from railslosh.study.analysis.rail_field import along_rail, geojson
from railslosh.study.design import problem, run_chunk, sample_dataset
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


def test_osm_segments_lie_on_the_input_polyline_and_match_field(tmp_path):
    track = load_track(OSM, line_name="Traisentalbahn", speed_limits="none")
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
    path = tmp_path / "segments.geojson"
    fc = geojson(field, path=path)
    assert "crs" not in fc  # RFC 7946: WGS84 lon/lat, no crs member
    # read back as a GIS reads it: geopandas, in a metric plane around the line
    import geopandas as gpd
    from shapely.geometry import LineString, Point

    gdf = gpd.read_file(path)
    assert gdf.crs is not None and gdf.crs.to_epsg() == 4326
    assert len(gdf) == len(fc["features"]) and set(gdf["rail"]) == {"right", "left"}
    lon, lat = track.lonlat[:, 0], track.lonlat[:, 1]
    lon0, lat0 = 0.5 * (lon.min() + lon.max()), 0.5 * (lat.min() + lat.max())
    metric = f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +ellps=WGS84 +units=m"
    way = gpd.GeoSeries([LineString(np.c_[lon, lat])], crs=4326).to_crs(metric).iloc[0]
    rails = gdf.to_crs(metric)
    for rail, side in (("right", -1.0), ("left", 1.0)):
        pts = [Point(c) for g in rails[rails["rail"] == rail].geometry for c in g.coords]
        d = np.array([way.distance(p) for p in pts[::7]])
        # each rail half the contact arm (0.745 m) beside the OSM way: within 1 m of it
        assert d.max() < 1.0 and abs(np.median(d) - 0.745) < 0.01, (rail, d.max())
        # on its own side: the right rail to the right of the running direction
        g = rails[rails["rail"] == rail].geometry.iloc[len(pts) // 40]
        c = np.asarray(g.coords)
        q = way.interpolate(way.project(Point(c[0])))
        q2 = way.interpolate(way.project(Point(c[0])) + 1.0)
        t = np.array([q2.x - q.x, q2.y - q.y])
        o = c[0] - np.array([q.x, q.y])
        assert np.sign(t[0] * o[1] - t[1] * o[0]) == side
    # the properties are field.nc's numbers (written and read back)
    field.to_netcdf(tmp_path / "field.nc")
    with xr.open_dataset(tmp_path / "field.nc") as stored:
        field = stored.load()
    for f in fc["features"][:: max(1, len(fc["features"]) // 25)]:
        prop = f["properties"]
        row = field.sel(rail=prop["rail"]).isel(segment=int(prop["segment"]))
        assert prop["p_hot_spot"] == pytest.approx(float(row["p_hot_spot"]), abs=1e-9)
        assert prop["dominant_parameter"] == str(row["dominant_parameter"].values)
