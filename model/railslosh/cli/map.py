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
    p.set_defaults(func=cmd_map)


def cmd_map(args) -> int:
    import xarray as xr

    from railslosh.study.analysis.along_rail import geojson, refusal, xy_of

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
    fc = geojson(field, path=out)
    print(f"wrote {out} ({len(fc['features'])} segments, CRS {field.attrs.get('crs', 'local')})")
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
