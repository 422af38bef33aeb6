"""Rule `prepare_track`: read a track file once (any format), check it, and store the
resampled track as NetCDF for the simulate jobs.

By hand: python workflow/scripts/prepare_track.py [--configfile FILE] [track=NAME]
"""

import dataclasses
import warnings

from _helpers import history, job_name, mock_snakemake
from railslosh.io.logs import job_log
from railslosh.track.plausibility import TrackWarning
from railslosh.track.readers import load_track
from railslosh.track.store import write_track_netcdf


def main(snakemake):
    options = {k: v for k, v in snakemake.params.options.items() if v is not None}
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        with warnings.catch_warnings(record=True) as caught:  # plausibility: in the log
            warnings.simplefilter("always", TrackWarning)
            # (a track of an OSM network has its chain of ways in options["network"])
            track = load_track(snakemake.input[0], **options)
        for w in caught:
            log.warning("warning: %s", w.message)
        # the study's name of the track (a scenario may run one file with irregularities)
        track = dataclasses.replace(track, name=snakemake.wildcards.track)
        irr = snakemake.params.irregularity
        write_track_netcdf(
            track,
            snakemake.output[0],
            irregularity=irr,
            config={"track_options": snakemake.params.options, "irregularity": irr},
            history=history(snakemake),
        )
        log.info(
            "%s: %s", snakemake.input[0], ", ".join(f"{k}={v}" for k, v in track.summary().items())
        )


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("prepare_track", track="paper-path")
    main(snakemake)
