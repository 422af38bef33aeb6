"""A resampled track as a small NetCDF file (the workflow reads tracks once, then this)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.io.netcdf import write_netcdf
from railslosh.track.geometry import Track


def track_dataset(track: Track) -> xr.Dataset:
    ds = _dataset(track)
    if track.lonlat is not None:  # the source polyline, for maps
        ds["lon"] = (
            "vertex",
            track.lonlat[:, 0],
            {"units": "degrees_east", "long_name": "longitude of the source polyline"},
        )
        ds["lat"] = (
            "vertex",
            track.lonlat[:, 1],
            {"units": "degrees_north", "long_name": "latitude of the source polyline"},
        )
    if track.speed_limit is not None:
        ds["speed_limit"] = (
            "station",
            track.speed_limit,
            {"units": "m s-1", "long_name": "line speed limit (NaN: none given)"},
        )
    if track.stops:
        ds["stop"] = (
            "stop",
            np.asarray(track.stops, dtype=float),
            {"units": "m", "long_name": "station of a scheduled stop"},
        )
    ds.attrs["speed_limit_source"] = track.speed_limit_source
    return ds


def _dataset(track: Track) -> xr.Dataset:
    return xr.Dataset(
        {
            "curvature": (
                "station",
                track.curvature,
                {"units": "m-1", "long_name": "horizontal curvature (+ left-hand curve)"},
            ),
            "cant": (
                "station",
                track.cant,
                {"units": "m", "long_name": "cant: outer over inner rail, signed like curvature"},
            ),
        },
        coords={
            "station": (
                "station",
                track.station,
                {"units": "m", "long_name": "distance along the track"},
            )
        },
        attrs={
            "name": track.name,
            "ds": track.ds,
            "track_source": str(track.source),
            "description": track.description,
            "estimated": int(track.estimated),
            "cant_source": track.cant_source,
        },
    )


def write_track_netcdf(track: Track, path, *, irregularity=None, **provenance) -> None:
    """``track.nc``: the track resampled on its grid (and its source polyline), with the
    irregularity spec it is run with (None: smooth) and ``provenance`` for
    :func:`railslosh.io.netcdf.write_netcdf` (``config``, ``history``)."""
    import json

    data = track_dataset(track)
    data.attrs["irregularity"] = (
        json.dumps(irregularity) if irregularity else "none (smooth design geometry)"
    )
    write_netcdf(
        data,
        path,
        title=f"Track {track.name} resampled at ds = {track.ds:g} m (railslosh)",
        **provenance,
    )


def read_track_netcdf(path) -> Track:
    with xr.open_dataset(path) as ds:
        ds.load()
    return Track(
        name=str(ds.attrs["name"]),
        station=ds["station"].values,
        curvature=ds["curvature"].values,
        cant=ds["cant"].values,
        ds=float(ds.attrs["ds"]),
        source=str(ds.attrs.get("track_source", path)),
        description=str(ds.attrs.get("description", "")),
        estimated=bool(ds.attrs.get("estimated", 0)),
        cant_source=str(ds.attrs.get("cant_source", "from_file")),
        lonlat=np.stack([ds["lon"].values, ds["lat"].values], axis=1) if "lon" in ds else None,
        speed_limit=ds["speed_limit"].values if "speed_limit" in ds else None,
        stops=tuple(ds["stop"].values) if "stop" in ds else (),
        speed_limit_source=str(ds.attrs.get("speed_limit_source", "")),
    )
