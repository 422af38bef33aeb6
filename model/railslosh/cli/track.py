"""``railslosh track`` sub-commands: info, plot, convert."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from railslosh.cli.args import finite_float
from railslosh.errors import TrackError
from railslosh.simulation.lead_in import DEFAULT_LEAD_IN
from railslosh.track.geometry import CURVE_THRESHOLD, DEFAULT_DS, starts_in_curve


def register(subparsers) -> None:
    """Add ``track`` with its actions ``info``, ``plot`` and ``convert`` to the main parser."""
    track = subparsers.add_parser(
        "track",
        help="track geometry: info, plot, convert",
        description="Read a track file (CSV, YAML design elements, TTOBench JSON, GeoJSON) "
        "and show, plot or convert it. See docs/tracks.md.",
    )
    actions = track.add_subparsers(dest="track_action", required=True, metavar="ACTION")

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "file", metavar="FILE", help="track file (.csv, .yaml/.yml, .json, .geojson)"
    )
    common.add_argument(
        "--ds",
        type=finite_float,
        default=DEFAULT_DS,
        help=f"station step in m (default {DEFAULT_DS})",
    )
    common.add_argument(
        "--line-name", default=None, help="GeoJSON: the line to chain (OSM tag name)"
    )
    common.add_argument(
        "--smoothing-length",
        type=finite_float,
        default=None,
        metavar="M",
        help="plan-view polylines: Gaussian smoothing length in m (default 50)",
    )
    common.add_argument(
        "--allow-reverse-cant",
        action="store_true",
        help="accept cant on the inner rail of a curve (real reverse-cant data)",
    )
    from railslosh.cli.main import add_cant_options

    add_cant_options(common)

    info = actions.add_parser(
        "info", parents=[common], help="print length, curves, min radius, max cant"
    )
    info.add_argument("--curves", action="store_true", help="also list every curve")
    info.set_defaults(func=cmd_info)

    plot = actions.add_parser(
        "plot", parents=[common], help="plan view, curvature and cant (PNG/SVG/PDF)"
    )
    plot.add_argument("--out", required=True, help="figure file; the extension picks the format")
    plot.add_argument(
        "--radius", action="store_true", help="plot signed radius instead of curvature"
    )
    plot.set_defaults(func=cmd_plot)

    convert = actions.add_parser(
        "convert", parents=[common], help="write the canonical CSV (format 1)"
    )
    convert.add_argument("--out", required=True, help="output .csv file")
    convert.set_defaults(func=cmd_convert)


def _load(args):
    from railslosh.track.readers import load_track

    return load_track(
        args.file,
        ds=args.ds,
        smoothing_length=args.smoothing_length,
        line_name=args.line_name,
        allow_reverse_cant=args.allow_reverse_cant,
        cant=args.cant,
        design_speed_kmh=args.design_speed_kmh,
    )


def _cant_note(track) -> str:
    if track.cant_source != "from_file":
        return ""
    if track.max_cant == 0 and "ttobench" in (track.source + track.description).lower():
        return " (the TTOBench format carries no cant)"
    if track.max_cant == 0 and track.estimated:
        return " (plan-view data carries no cant)"
    return ""


def _cant_used(track) -> str:
    """Which cant the track carries (the option --cant, docs/tracks.md)."""
    if track.cant_source == "from_file":
        return "from the file" + (" (none there)" if track.max_cant == 0 else "")
    if track.cant_source == "none":
        return "none (--cant none)"
    from railslosh.track import cant as tc

    return (
        f"{track.cant_source}: 1.5 v^2/(g R) - {tc.DESIGN_DEFICIENCY * 1e3:g} mm, at most "
        f"{tc.MAX_DESIGN_CANT * 1e3:g} mm, ramps <= {tc.RAMP_GRADIENT * 1e3:g} mm/m "
        "(docs/tracks.md)"
    )


def _fmt_radius(r: float) -> str:
    return "inf (straight)" if math.isinf(r) else f"{r:.1f} m"


def cmd_info(args) -> int:
    track = _load(args)
    if track.estimated:
        how = "yes (curvature estimated from plan-view points)"
    else:
        how = "no (curvature from design data)"
    rows = [
        ("name", track.name),
        ("source", track.source),
        ("description", track.description or "-"),
        ("length", f"{track.length:.1f} m"),
        ("curves", f"{track.n_curves} (runs with |curvature| > {CURVE_THRESHOLD:g} 1/m)"),
        ("min radius", _fmt_radius(track.min_radius)),
        ("max cant", f"{track.max_cant:.3f} m" + _cant_note(track)),
        ("cant", _cant_used(track)),
        ("ds", f"{track.ds:g} m ({track.n_stations} stations)"),
        ("estimated", how),
    ]
    width = max(len(k) for k, _ in rows) + 1
    for key, value in rows:
        print(f"{key + ':':<{width}} {value}")
    from railslosh.track.speed import describe_limits

    for line in describe_limits(track):  # the steps (km, km/h), the share without, the stops
        print(line)
    _print_osm_speed_limits(track, width)
    if starts_in_curve(track):
        print(
            f"warning: the track starts inside a curve (curvature {track.curvature[0]:+.4g} 1/m, "
            f"cant {track.cant[0]:+.3f} m at station 0); simulations add a lead-in of "
            f"{DEFAULT_LEAD_IN:g} m from a straight (docs/model.md, 'Initial state')"
        )
    if args.curves:
        print(f"{'#':>3} {'start m':>10} {'end m':>10} {'side':>5} {'min R m':>9}")
        for i, c in enumerate(track.curves, start=1):
            side = "left" if c.direction > 0 else "right"
            print(f"{i:>3} {c.start:>10.1f} {c.end:>10.1f} {side:>5} {c.min_radius:>9.1f}")
    return 0


def _print_osm_speed_limits(track, width: int) -> None:
    """An OSM line's speed limits: their range, the share of the line without one, and the
    ways per fallback reason (``maxspeed``, docs/tracks.md "OSM speed limits")."""
    if not track.speed_limit_source.startswith("OSM maxspeed"):
        return
    import numpy as np

    lim = track.speed_limit
    known = lim[np.isfinite(lim)] * 3.6
    span = f"{known.min():g}-{known.max():g} km/h" if known.size else "none"
    none = 100 * float(np.mean(~np.isfinite(lim)))
    print(f"{'speed limits:':<{width}} {span}, {none:.0f} % of the line without one (NaN)")
    print(f"{'maxspeed:':<{width}} {track.speed_limit_source}")


def cmd_plot(args) -> int:
    from railslosh.track.plot import plot_track

    track = _load(args)
    out = plot_track(track, args.out, radius=args.radius)
    print(f"wrote {out}")
    return 0


def cmd_convert(args) -> int:
    from railslosh.track.readers import write_track_csv

    out = Path(args.out)
    if out.suffix.lower() != ".csv":
        raise TrackError(
            f"{out}: convert writes the canonical CSV; the output name must end in .csv"
        )
    if out.exists() and Path(args.file).exists() and out.resolve() == Path(args.file).resolve():
        raise TrackError(f"{out}: the output would overwrite the input file")
    track = _load(args)
    write_track_csv(track, out, converted_from=str(args.file))
    print(f"wrote {out} ({track.n_stations} stations, ds {track.ds:g} m)")
    return 0
