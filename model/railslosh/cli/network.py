"""``railslosh network`` sub-commands: info (the lines, tracks and skipped ways of an
OpenStreetMap network export, docs/tracks.md "Networks")."""

from __future__ import annotations

import math

from railslosh.cli.args import finite_float
from railslosh.errors import TrackError
from railslosh.track.network import SELECT_DEFAULTS, SERVICES


def register(subparsers) -> None:
    """Add ``network`` with its action ``info`` to the main parser."""
    network = subparsers.add_parser(
        "network",
        help="an OpenStreetMap network export: its lines, tracks and skipped ways",
        description="Read an OSM GeoJSON export of railway ways as a network: group its ways "
        "into lines, chain them into tracks and account for every way. See docs/tracks.md.",
    )
    actions = network.add_subparsers(dest="network_action", required=True, metavar="ACTION")
    info = actions.add_parser(
        "info", help="each line and track (km, curves, min radius, speed limits), skipped ways"
    )
    info.add_argument("file", metavar="FILE", help="OSM GeoJSON export (.geojson)")
    info.add_argument("--lines", nargs="+", default=None, metavar="NAME", help="lines to take")
    info.add_argument(
        "--usage",
        nargs="+",
        default=SELECT_DEFAULTS["usage"],
        metavar="USAGE",
        help="OSM usage values of ways without service (none: untagged; default main branch)",
    )
    info.add_argument(
        "--service",
        nargs="*",
        default=[],
        choices=SERVICES,
        help="service tracks to take in (default none)",
    )
    info.add_argument(
        "--min-length-m",
        type=finite_float,
        default=SELECT_DEFAULTS["min_length_m"],
        metavar="M",
        help="drop tracks shorter than this (default %(default)g m)",
    )
    info.add_argument(
        "--ds", type=finite_float, default=1.0, help="station step in m (default %(default)g)"
    )
    info.add_argument(
        "--smoothing-length",
        type=finite_float,
        default=None,
        metavar="M",
        help="Gaussian smoothing length of the curvature estimate in m (default 50)",
    )
    info.add_argument("--verbose", action="store_true", help="list every skipped way")
    info.add_argument(
        "--markdown", action="store_true", help="print the accounting as Markdown (the report's)"
    )
    info.set_defaults(func=cmd_info)


def _limits(s: dict) -> str:
    lim = s["limits_kmh"]
    if lim is None:
        return "-"
    return f"{lim[0]:g}-{lim[1]:g}" if lim[0] != lim[1] else f"{lim[0]:g}"


def cmd_info(args) -> int:
    from railslosh.track.network import accounting_markdown, check_select, read_network
    from railslosh.track.polyline import network_stats

    select = {
        "lines": args.lines,
        "usage": args.usage,
        "service": args.service,
        "min_length_m": args.min_length_m,
    }
    net = read_network(args.file, check_select(select, "selection"))
    try:
        check_select(select, "selection", lines=net.lines)
    except TrackError as exc:  # (selection.lines: ... -> --lines: ...)
        raise TrackError(str(exc).replace("selection.lines", "--lines", 1)) from None
    stats = network_stats(net, ds=args.ds, smoothing_length=args.smoothing_length)
    if args.markdown:
        print(accounting_markdown(net, stats), end="")
        return 0
    sel = net.select
    lines = ", ".join(sel["lines"]) if sel["lines"] else "all"
    print(
        f"network: {args.file}: {net.n_ways} ways; selection: usage {', '.join(sel['usage'])}; "
        f"service {', '.join(sel['service']) or 'none'}; lines {lines}; "
        f"min length {sel['min_length_m']:g} m"
    )
    head = (
        f"{'track':<34} {'line':<30} {'km':>7} {'ways':>5} {'curves':>6} {'min R m':>8} "
        f"{'limits km/h':>12} {'no limit':>8}"
    )
    print(head)
    for t in net.tracks:
        s = stats[t.name]
        r = s["min_radius_m"]
        print(
            f"{t.name:<34} {t.line:<30} {s['length_m'] / 1e3:>7.2f} {len(t.chain):>5} "
            f"{s['curves']:>6} {'inf' if math.isinf(r) else f'{r:.0f}':>8} "
            f"{_limits(s):>12} {100 * s['no_limit_share']:>7.0f}%"
        )
    km = sum(s["length_m"] for s in stats.values()) / 1e3
    print(f"{len(net.tracks)} tracks of {len(net.by_line())} lines, {km:.1f} km")
    print("ways skipped, by reason:")
    for reason, n in sorted(net.reasons().items(), key=lambda kv: (-kv[1], kv[0])):
        print(f"  {n:>5}  {reason}")
    if args.verbose:
        print("skipped ways:")
        for i, (ident, line, reason) in sorted(net.skipped.items()):
            print(f"  feature {i + 1:>5}  {ident:<16} {line or '-':<30} {reason}")
    print(
        f"total: {net.n_ways} ways in the file = {net.n_in_tracks} in tracks + "
        f"{len(net.skipped)} skipped"
    )
    return 0
