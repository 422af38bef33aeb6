# Reproduction of the paper's Figures 3-9 and the side-by-side table (docs/paper.md).
# Target: snakemake --cores 2 paper   (also part of the default target unless paper.enabled is false)
import os

from railslosh.paper.figure_names import FIGURES as PAPER_FIGURES
from railslosh.paper.figure_names import LABELS as PAPER_LABELS


rule paper:
    input:
        track=STUDY["paper"]["track"],
    output:
        table=f"{REPORTS}/paper-reproduction.md",
        # one PNG per figure of railslosh.paper.figure_names, in the HTML report
        figures=[
            report(
                f"{REPORTS}/paper/{name}.png",
                caption="../report/paper.rst",
                category="Paper reproduction",
                labels={"figure": label},
            )
            for name, label in PAPER_LABELS.items()
        ],
        svg=expand(f"{REPORTS}/paper/{{name}}.svg", name=PAPER_FIGURES),
    log:
        # not under the study: the reproduction is the same for every study
        f"{STUDY['results_dir']}/paper/paper.log",
    conda:
        "../envs/railslosh.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        figures=lambda wildcards, output: os.path.dirname(output.figures[0]),
        speed_step_kmh=STUDY["paper"]["speed_step_kmh"],
    script:
        "../scripts/paper.py"
