"""Rule `prepare_track`: read a track file once (any format), check it, and store the
resampled track as NetCDF for the simulate jobs.

By hand: python workflow/scripts/prepare_track.py [--configfile FILE] [track=NAME]
"""

import dataclasses
import json
import warnings

from _helpers import history, job_name, mock_snakemake
from railslosh.io.logs import job_log
from railslosh.io.netcdf import write_netcdf
from railslosh.track.plausibility import TrackWarning
from railslosh.track.readers import load_track
from railslosh.track.store import track_dataset


def main(snakemake):
    options = {k: v for k, v in snakemake.params.options.items() if v is not None}
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        with warnings.catch_warnings(record=True) as caught:  # plausibility: in the log
            warnings.simplefilter("always", TrackWarning)
            track = load_track(snakemake.input[0], **options)
        for w in caught:
            log.warning("warning: %s", w.message)
        # the study's name of the track (a scenario may run one file with irregularities)
        track = dataclasses.replace(track, name=snakemake.wildcards.track)
        data = track_dataset(track)
        irr = snakemake.params.irregularity
        data.attrs["irregularity"] = json.dumps(irr) if irr else "none (smooth design geometry)"
        write_netcdf(
            data,
            snakemake.output[0],
            title=f"Track {track.name} resampled at ds = {track.ds:g} m (railslosh)",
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
