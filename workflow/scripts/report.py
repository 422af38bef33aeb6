"""Rule `report`: write reports/<study>.md from the indices and figures of every track.

The configuration it shows is the provenance of the indices (the slices recorded in
sobol.nc along the DAG) with the study's name, tracks and track options.

By hand: python workflow/scripts/report.py [--configfile FILE]
"""

import json
from pathlib import Path

from _helpers import Unreadable, job_name, mock_snakemake, provenance, read_netcdf, unreadable_error
from railslosh.io.logs import job_log
from railslosh.study.report import write_report
from railslosh.study.scenarios import plot_side_by_side
from railslosh.study.stopping import stopping_lines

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
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        try:
            first = read_netcdf(inp.sobol[0])
        except Unreadable as exc:
            raise unreadable_error([exc]) from None
        config = provenance(
            first, study=p.study, tracks=list(p.track_entries), track_options=p.track_options
        )
        order = sorted(config, key=lambda k: ORDER.index(k) if k in ORDER else len(ORDER))
        config = {k: config[k] for k in order}
        labels = {name: label(irr) for name, irr in p.irregularity.items() if irr}
        pairs = [tuple(pair) for pair in p.scenarios]
        figure = snakemake.output.scenarios[0] if pairs else None
        if pairs:
            indices = {}
            for name in {n for pair in pairs for n in pair}:
                indices[name] = read_netcdf(sobol_path(inp.sobol, name))
            plot_side_by_side(pairs, indices, figure)
        stopping = []  # sampling.until_ci: where the doubling of n stopped, and why
        if inp.levels:
            decisions = [json.loads(Path(f).read_text()) for f in inp.levels]
            stopping = stopping_lines(decisions, p.max_n)
        write_report(
            snakemake.output.report,
            config=config,
            tracks=p.tracks,
            runs_paths=list(inp.runs),
            sobol_paths=list(inp.sobol),
            field_paths=list(inp.field),
            figure_dir=Path(inp.figures[0]).parent,
            scenarios=pairs,
            scenario_labels=labels,
            scenario_figure=figure,
            sections=stopping,
        )
        log.info("wrote %s", snakemake.output.report)


def label(irr) -> str:
    """'ERRI B176 low disturbance, band 3-150 m' for an irregularity spec."""
    from railslosh.excitation.irregularity.spectra import spectrum

    level = irr.get("class", irr.get("level"))
    lo, hi = irr["band"]
    if level is not None:
        what = spectrum(irr["spectrum"], level).label
    else:  # the class is a factor of the design
        what = f"{irr['spectrum'].upper()} spectra, class sampled (irregularity_class)"
    return f"{what}, band {lo:g}-{hi:g} m"


def sobol_path(paths, name):
    return next(x for x in paths if Path(x).parent.name == name)


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("report")
    main(snakemake)
