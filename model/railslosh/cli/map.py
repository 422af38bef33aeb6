"""``railslosh map RESULTS/<study>/<track> --out map.geojson``: a study's segments of one
track as GeoJSON (one LineString per segment and rail with the hot-spot statistics and the
indices along the rail as properties; QGIS opens it as is), and optionally the maps."""

from __future__ import annotations

from pathlib import Path

from railslosh.errors import UserError


def register(sub) -> None:
    p = sub.add_parser(
        "map", help="a study track's segments as GeoJSON (and maps)", description=__doc__
    )
    p.add_argument(
        "track_dir",
        metavar="RESULTS/STUDY/TRACK",
        help="the track's results folder (with field.nc), e.g. results/default/paper-path",
    )
    p.add_argument("--out", required=True, help="GeoJSON file to write (.geojson)")
    p.add_argument(
        "--png",
        default=None,
        help="also write the map coloured by the 95 %% relative damage (PNG + SVG)",
    )
    p.add_argument(
        "--rail", choices=["right", "left"], default="right", help="rail of the --png map"
    )
    p.add_argument(
        "--origin",
        default=None,
        metavar="LON,LAT,BEARING",
        help="georeference a track in local metres: the lon/lat (degrees, WGS84) of its start "
        "and the bearing of its first heading (degrees clockwise from north)",
    )
    p.set_defaults(func=cmd_map)


def _origin(text: str) -> dict:
    """'LON,LAT,BEARING' (degrees) as the origin of railslosh.track.planview.georeference."""
    import math

    try:
        lon, lat, bearing = (float(v) for v in text.split(","))
    except ValueError:
        raise UserError(
            f"--origin {text}: expected LON,LAT,BEARING in degrees, e.g. 9.3767,47.4245,30"
        ) from None
    if not all(math.isfinite(v) for v in (lon, lat, bearing)) or not (
        -180 <= lon <= 180 and -90 < lat < 90
    ):
        raise UserError(f"--origin {text}: lon in [-180, 180], lat in (-90, 90), all finite")
    return {"lon": lon, "lat": lat, "bearing_deg": bearing}


def cmd_map(args) -> int:
    import xarray as xr

    from railslosh.study.analysis.rail_field import geojson, refusal, xy_of

    folder = Path(args.track_dir)
    path = folder / "field.nc"
    if not path.is_file():
        raise UserError(
            f"{folder}: no field.nc there; give a track's results folder of a study "
            "(results/<study>/<track>, after `snakemake`)"
        )
    out = Path(args.out)
    if out.is_dir():
        raise UserError(
            f"--out {out}: is a directory; give a file name, e.g. {out / 'map.geojson'}"
        )
    if out.suffix.lower() not in (".geojson", ".json"):
        raise UserError(f"--out {out}: a GeoJSON file name ends in .geojson")
    try:
        with xr.open_dataset(path) as ds:
            field = ds.load()
    except (OSError, ValueError) as exc:
        raise UserError(f"{path}: unreadable ({exc}); rerun snakemake to rebuild it") from None
    why = refusal(field)
    if why:
        raise UserError(f"{path}: the study has no indices along the rail: {why}")
    origin = _origin(args.origin) if args.origin else None
    if origin is None and field.attrs.get("crs", "local") == "local":
        raise UserError(
            f"{path}: the track is in local metres (integrated from its curvature) and has no "
            "place on the Earth; give --origin LON,LAT,BEARING (its start and first heading) "
            "to georeference it, or read segments.csv beside field.nc for its local x/y"
        )
    fc = geojson(field, path=out, origin=origin)
    print(f"wrote {out} ({len(fc['features'])} features, RFC 7946: WGS84 lon/lat)")
    if args.png:
        from railslosh.study.report.maps import plot_map

        plot_map(
            field,
            xy_of(field),
            "relative_damage_p95",
            args.png,
            rail=args.rail,
            crs=field.attrs.get("crs", "local"),
        )
        print(f"wrote {args.png}")
    return 0
