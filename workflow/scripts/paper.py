"""Rule `paper`: the paper reproduction (Figures 3-9 and the side-by-side table).

By hand: python workflow/scripts/paper.py [--coarse] [--configfile FILE]  (the rule's files)
     or: python workflow/scripts/paper.py TRACK OUT.md FIG_DIR [--speed-step 5] [--coarse]
"""

import argparse

from _helpers import mock_snakemake, use_job_threads
from railslosh.io.logs import job_log
from railslosh.paper import reproduce


def main(track, table, figures, speed_step_kmh, coarse=False, log_path=None):
    with job_log(log_path, "paper"):  # the module loggers (railslosh.paper.*) write to it
        reproduce(track, table, figures, speed_step_kmh=float(speed_step_kmh), coarse=coarse)


def _by_hand():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "files",
        nargs="*",
        metavar="TRACK OUT.md FIG_DIR",
        help="track and outputs (default: those of the rule)",
    )
    parser.add_argument(
        "--speed-step",
        type=float,
        default=None,
        help="km/h step of the 20-80 km/h sweep (default: paper.speed_step_kmh)",
    )
    parser.add_argument("--coarse", action="store_true", help="the fast test-suite setting")
    parser.add_argument("--configfile", nargs="+", default=[], help="as for snakemake")
    args = parser.parse_args()
    if args.files:
        if len(args.files) != 3:
            parser.error("give TRACK OUT.md FIG_DIR, or nothing for the rule's own files")
        main(*args.files, args.speed_step or 5.0, args.coarse)
        return
    sm = mock_snakemake("paper", configfiles=args.configfile, argv=[])
    main(
        sm.input.track,
        sm.output.table,
        sm.params.figures,
        args.speed_step or sm.params.speed_step_kmh,
        args.coarse,
        sm.log[0],
    )


if __name__ == "__main__":
    if "snakemake" in globals():
        sm = snakemake  # noqa: F821
        use_job_threads(sm)  # (1: it runs beside a simulate job)
        main(
            sm.input.track,
            sm.output.table,
            sm.params.figures,
            sm.params.speed_step_kmh,
            log_path=sm.log[0],
        )
    else:
        _by_hand()
