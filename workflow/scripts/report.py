"""Rule `report`: write reports/<study>.md from the indices and figures of every track.

The configuration it shows is the provenance of the indices (the slices recorded in
indices.nc along the DAG) with the study's name, tracks and track options.

By hand: python workflow/scripts/report.py [--configfile FILE]
"""

import json
from pathlib import Path

from _helpers import Unreadable, job_name, mock_snakemake, provenance, read_netcdf, unreadable_error
from railslosh.io.figures import vector_copies
from railslosh.io.logs import job_log
from railslosh.study.analysis.stopping import stopping_lines
from railslosh.study.report.document import write_report
from railslosh.study.report.scenarios import irregularity_label

ORDER = [
    "study",
    "tracks",
    "track_options",
    "parameters",
    "fixed",
    "model",
    "sampling",
    "analysis",
    "outputs",
    "chunk_size",
]


def main(snakemake):
    p, inp = snakemake.params, snakemake.input
    svg = "svg" if p.svg else None
    with job_log(snakemake.log[0], job_name(snakemake)) as log, vector_copies(svg):
        try:
            first = read_netcdf(inp.indices[0])
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        config = provenance(
            first, study=p.study, tracks=list(p.track_entries), track_options=p.track_options
        )
        order = sorted(config, key=lambda k: ORDER.index(k) if k in ORDER else len(ORDER))
        config = {k: config[k] for k in order}
        labels = {name: irregularity_label(irr) for name, irr in p.irregularity.items() if irr}
        pairs = [tuple(pair) for pair in p.scenarios]
        stopping = []  # sampling.until_ci: where the doubling of n stopped, and why
        if inp.levels:
            decisions = [json.loads(Path(f).read_text()) for f in inp.levels]
            stopping = stopping_lines(decisions, p.max_n)
        # a network study's files (rule network), named net_runs, net_indices, ...
        network = {k[4:]: v for k, v in inp.items() if k.startswith("net_")}
        # the tracks whose figures are inputs (a network: the ranking's top, report.lines)
        names = {Path(f).name for f in inp.figures}
        shown = [t for t in p.tracks if f"{t}-indices.png" in names]
        write_report(
            snakemake.output.report,
            config=config,
            tracks=p.tracks,
            runs_paths=list(inp.runs),
            indices_paths=list(inp.indices),
            field_paths=list(inp.field),
            track_paths=list(inp.track_files),
            figure_dir=Path(snakemake.output.report).with_suffix(""),
            scenarios=pairs,
            scenario_labels=labels,
            scenario_figure=snakemake.output.scenarios[0] if pairs else None,
            sections=stopping,
            network=network or None,
            figure_tracks=shown,
        )
        log.info("wrote %s", snakemake.output.report)


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("report")
    main(snakemake)
