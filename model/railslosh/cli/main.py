"""Command-line interface ``railslosh`` (also ``python -m railslosh``).

Sub-commands: ``simulate``, ``free-response``, ``modes`` (here), ``track ...``
(:mod:`railslosh.cli.track`), ``irregularity ...`` (:mod:`railslosh.cli.irregularity`) and
``map`` (:mod:`railslosh.cli.map`).  Any :class:`railslosh.errors.UserError` is printed as a
single line on stderr with exit status 2; no traceback for user mistakes.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from railslosh.cli.args import finite_float
from railslosh.errors import ParameterError, UserError

_PYTHON_SHOWWARNING = warnings.showwarning


def _params(assignments: list[str] | None) -> dict[str, float]:
    from railslosh.vehicle.parameters import parse_assignment

    out: dict[str, float] = {}
    for text in assignments or []:
        name, value = parse_assignment(text)
        out[name] = value
    return out


def _check_out(path: str | None) -> None:
    """Refuse an --out that cannot be a file before any work is done."""
    from pathlib import Path

    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise UserError(f"--out {path}: is a directory; give a file name, e.g. {p / 'run.nc'}")
    parent = next((q for q in p.parents if q.exists()), None)
    if parent is not None and not parent.is_dir():
        raise UserError(f"--out {path}: {parent} is a file, not a directory")


def _write(ds, path: str, **kw) -> None:
    from railslosh.io.netcdf import write_netcdf

    try:
        write_netcdf(ds, path, **kw)
    except OSError as exc:
        raise UserError(f"--out {path}: cannot write the file ({exc.strerror or exc})") from None
    print(f"wrote {path}")


def add_cant_options(p: argparse.ArgumentParser) -> None:
    """--cant and --design-speed-kmh (docs/tracks.md, "Cant where the data has none")."""
    p.add_argument(
        "--cant",
        choices=["from_file", "design_rule", "none"],
        default="from_file",
        help="the track's cant: the file's (default), the design rule's at --design-speed-kmh, "
        "or none",
    )
    p.add_argument(
        "--design-speed-kmh",
        type=float,
        default=None,
        metavar="KMH",
        help="the line's speed in km/h for --cant design_rule",
    )


def _add_vehicle_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help="override a vehicle parameter (SI units; see docs/model.md), repeatable",
    )
    p.add_argument(
        "--sloshing-model",
        choices=["paper", "modal"],
        default="paper",
        help="pendulum of the paper (all liquid at r_d) or the linear-theory first mode",
    )


def _cmd_simulate(args) -> int:
    from railslosh.damage.batch import damage
    from railslosh.simulation.response import simulate

    _check_out(args.out)
    params = _params(args.set)
    track = _irregular_track(args, _track_of(args))
    res = simulate(
        track,
        params,
        speed_kmh=args.speed_kmh,
        cargo=args.cargo,
        sloshing_model=args.sloshing_model,
        hold=args.hold,
        ds=args.ds,
        cant_roll=not args.no_cant_roll,
        wheel_offsets=_offsets(args.layout),
    )
    out = res
    status = 0
    if args.damage_exponent is not None:
        dmg = damage(
            res,
            exponent=args.damage_exponent,
            layout=args.layout,
            cars=args.cars,
            segment_length=args.segment_length,
        )
        out = res.merge(dmg, combine_attrs="no_conflicts")
        if args.summary:
            _print_summary(dmg)
        status = _warn_invalid(dmg)
    elif args.summary:
        raise ParameterError("--summary needs --damage-exponent")
    else:
        status = _warn_invalid(res)
    if args.out:
        _write(
            out,
            args.out,
            title="Tank-car response along a track (railslosh simulate)",
            config={
                "params": params,
                "speed_kmh": args.speed_kmh,
                "cargo": args.cargo,
                "track": str(args.track),
                "cant": track.cant_source,
                "cant_roll": not args.no_cant_roll,
            },
        )
    return status


def _offsets(layout: str):
    from railslosh.damage.layout import axle_layout

    return axle_layout(layout).offsets


def _track_of(args):
    """The track of --track with the track options (--ds, --line-name, --cant,
    --design-speed-kmh)."""
    from railslosh.simulation.setup import as_track
    from railslosh.track.cant import apply_cant_option
    from railslosh.track.geometry import DEFAULT_DS
    from railslosh.track.readers import load_track

    if str(args.track).endswith(".nc"):  # a prepared track
        return apply_cant_option(as_track(args.track), args.cant, args.design_speed_kmh)
    return load_track(
        args.track,
        ds=DEFAULT_DS if args.ds is None else args.ds,
        line_name=args.line_name,
        cant=args.cant,
        design_speed_kmh=args.design_speed_kmh,
    )


def _irregular_track(args, track):
    """The track, with the irregularity of --irregularity attached."""
    if not args.irregularity:
        return track
    from pathlib import Path

    from railslosh.excitation import irregular

    text = args.irregularity
    if Path(text).suffix.lower() == ".csv" or Path(text).exists():
        source = text
    else:
        name, sep, level = text.partition(":")
        if not sep or not level:
            raise UserError(
                f"--irregularity {text!r}: give SPECTRUM:LEVEL (fra:1 .. fra:6, "
                "erri:low, erri:high) or a measured CSV file"
            )
        key = "class" if name == "fra" else "level"
        if name == "fra":
            try:
                level = float(level)
            except ValueError:
                raise UserError(
                    f"--irregularity {text!r}: the FRA class is a number 1-6 (fra:4)"
                ) from None
        source = {
            "spectrum": name,
            key: level,
            "seed": args.irregularity_seed,
        }
        if args.irregularity_band:
            source["band"] = list(args.irregularity_band)
    from railslosh.damage.layout import axle_layout

    # the car feels the irregularity averaged over its wheels (paper layout: one point)
    offsets = axle_layout(args.layout).offsets
    return irregular.attach(track, irregular.irregularity_for(track, source, offsets=offsets))


#: exit status of a run whose result is not valid (a wheel lifted off: the linear model no
#: longer holds); 2 is a user error, 0 a valid result
EXIT_INVALID = 3


def _warn_invalid(ds) -> int:
    """One warning line per rail whose wheels lift off; EXIT_INVALID if any did."""
    if "min_force" in ds:
        fmin = ds["min_force"]
        at = ds["unloading_station"] if "unloading_station" in ds else None
        rails = [str(r) for r in ds["rail"].values]
        lifted = [
            (r, float(at.sel(rail=r)) if at is not None else float("nan"))
            for r in rails
            if float(fmin.sel(rail=r)) < 0
        ]
    else:  # forces only (no --damage-exponent)
        lifted = [
            (r, float(ds["station"][int(ds[f"force_{r}"].argmin())]))
            for r in ("right", "left")
            if float(ds[f"force_{r}"].min()) < 0
        ]
    for rail, s in lifted:
        print(
            f"warning: wheel lift-off on the {rail} rail at {s:.0f} m: the linear model does "
            "not hold past it; the damage measures are withheld (NaN)",
            file=sys.stderr,
        )
    return EXIT_INVALID if lifted else 0


def _print_summary(dmg) -> None:
    names = [
        "hot_spot_ratio",
        "hot_spot_ratio_p99_p50",
        "hot_spot_station",
        "damage_total",
        "damage_index",
        "peak_force",
        "min_force",
        "unloading_ratio",
        "unloading_station",
        "lift_off",
        "unsafe",
    ]
    print(f"{'measure':<24}" + "".join(f"{r:>14}" for r in dmg["rail"].values))
    for n in names:
        unit = dmg[n].attrs.get("units", "")
        print(f"{n + ' [' + unit + ']':<24}" + "".join(f"{float(v):>14.5g}" for v in dmg[n].values))
    if "overturning_acceleration" in dmg:
        a = float(dmg["overturning_acceleration"])
        print(
            f"overturning acceleration {a:.3g} m/s^2 (quasi-static lateral acceleration of "
            f"lift-off); unloading limit {dmg.attrs.get('unloading_limit', 0.6):g}"
        )


def _cmd_free_response(args) -> int:
    from railslosh.simulation.response import free_response

    _check_out(args.out)
    res = free_response(
        _params(args.set),
        initial_slosh_rate=args.initial_slosh_rate,
        duration=args.duration,
        dt=args.dt,
        cargo=args.cargo,
        sloshing_model=args.sloshing_model,
    )
    _write(res, args.out, title="Free response of roll and slosh (railslosh free-response)")
    return 0


def _cmd_modes(args) -> int:
    from railslosh.simulation.response import natural_modes

    params = _params(args.set)
    rows = []
    for cargo in args.cargo or ["sloshing", "frozen", "damped"]:
        m = natural_modes(params, cargo=cargo, sloshing_model=args.sloshing_model)
        for k in range(m.sizes["mode"]):
            rows.append(
                f"{cargo:<10}{k + 1:>5}{float(m['undamped_frequency'][k]):>17.4f}"
                f"{float(m['damped_frequency'][k]):>15.4f}{float(m['damping_ratio'][k]):>15.4f}"
            )
    print(
        f"{'cargo':<10}{'mode':>5}{'f_undamped [Hz]':>17}{'f_damped [Hz]':>15}{'damping ratio':>15}"
    )
    print("\n".join(rows))
    print("(an over-damped mode has damped frequency 0 and damping ratio > 1)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="railslosh",
        description="Rail damage potentials of sloshing cargo: tank-car model, tracks and damage.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("simulate", help="simulate one car along a track; optional damage measures")
    p.add_argument("--track", required=True, help="track file (any format of docs/tracks.md)")
    p.add_argument(
        "--speed-kmh",
        "--speed",
        dest="speed_kmh",
        type=finite_float,
        required=True,
        metavar="KMH",
        help="running speed in km/h",
    )
    p.add_argument("--cargo", choices=["sloshing", "frozen", "damped"], default="sloshing")
    p.add_argument(
        "--hold", choices=["foh", "zoh"], default="foh", help="input hold of the discretisation"
    )
    p.add_argument("--ds", type=finite_float, default=None, help="station step in m (default 0.5)")
    add_cant_options(p)
    p.add_argument("--line-name", default=None, help="GeoJSON: the line to chain (OSM tag name)")
    p.add_argument(
        "--no-cant-roll",
        action="store_true",
        help="the paper's assumption: the cant tilts gravity but does not roll the car "
        "(docs/model.md, 'The cant rolls the car')",
    )
    p.add_argument(
        "--irregularity",
        default=None,
        metavar="SPEC|CSV",
        help="track irregularities: a spectrum and level (fra:4, erri:low) or a "
        "measured CSV of station,cross_level,alignment (docs/irregularities.md)",
    )
    p.add_argument(
        "--irregularity-seed",
        type=int,
        default=1,
        metavar="SEED",
        help="realisation of the spectrum (default 1)",
    )
    p.add_argument(
        "--irregularity-band",
        type=finite_float,
        nargs=2,
        default=None,
        metavar=("MIN", "MAX"),
        help="wavelength band in m (default 3 150)",
    )
    p.add_argument(
        "--damage-exponent",
        type=finite_float,
        default=None,
        metavar="N",
        help="add damage profile and measures with power law N (1-10)",
    )
    p.add_argument("--layout", choices=["paper", "tank-car"], default="paper")
    p.add_argument("--cars", type=int, default=1)
    p.add_argument(
        "--segment-length", type=finite_float, default=10.0, help="damage segment length in m"
    )
    p.add_argument("--summary", action="store_true", help="print the damage measures as a table")
    p.add_argument("--out", help="output NetCDF file")
    _add_vehicle_options(p)
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser(
        "free-response", help="free response to an initial slosh rate (paper Fig. 3)"
    )
    p.add_argument("--initial-slosh-rate", type=finite_float, default=0.1, help="phi'(0) in rad/s")
    p.add_argument("--duration", type=finite_float, default=200.0, help="s")
    p.add_argument("--dt", type=finite_float, default=1e-3, help="s")
    p.add_argument("--cargo", choices=["sloshing", "frozen", "damped"], default="sloshing")
    p.add_argument("--out", required=True, help="output NetCDF file")
    _add_vehicle_options(p)
    p.set_defaults(func=_cmd_free_response)

    p = sub.add_parser("modes", help="natural frequencies and damping ratios")
    p.add_argument("--cargo", action="append", choices=["sloshing", "frozen", "damped"])
    _add_vehicle_options(p)
    p.set_defaults(func=_cmd_modes)

    from railslosh.cli import irregularity as irregularity_cli
    from railslosh.cli import map as map_cli
    from railslosh.cli import network as network_cli
    from railslosh.cli import track as track_cli

    track_cli.register(sub)
    network_cli.register(sub)
    irregularity_cli.add_parser(sub)
    map_cli.register(sub)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """A track's plausibility warning as one line; any other warning as Python shows it."""
    from railslosh.track.plausibility import TrackWarning

    if issubclass(category, TrackWarning):
        print(f"warning: {message}", file=sys.stderr)
    else:
        _PYTHON_SHOWWARNING(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        from railslosh.track.plausibility import TrackWarning

        with warnings.catch_warnings():
            warnings.simplefilter("always", TrackWarning)  # the tool's own, even with -W ignore
            warnings.showwarning = _show_warning
            return int(args.func(args) or 0)
    except UserError as exc:
        print(f"railslosh: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like: not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # a file or folder the io helpers did not name (reading, say)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"railslosh: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
