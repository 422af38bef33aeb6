# Reproduction of the paper's Figures 3-9 and the side-by-side table (docs/paper.md).
# Target: snakemake --cores 2 paper   (also part of the default target unless paper.enabled is false)
import os

from railslosh.paper.figure_names import FIGURES as PAPER_FIGURES


rule paper:
    input:
        track=STUDY["paper"]["track"],
    output:
        table=f"{REPORTS}/paper-reproduction.md",
        fig3=report(
            f"{REPORTS}/paper/fig3-free-response.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "Fig. 3 free response"},
        ),
        fig4_5=report(
            f"{REPORTS}/paper/fig4-5-track.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "Figs. 4-5 track"},
        ),
        fig6=report(
            f"{REPORTS}/paper/fig6-wheel-forces.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "Fig. 6 wheel forces"},
        ),
        fig7=report(
            f"{REPORTS}/paper/fig7-sloshing-effect.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "Fig. 7 sloshing effect"},
        ),
        fig8=report(
            f"{REPORTS}/paper/fig8-damage-distribution.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "Fig. 8 damage distribution"},
        ),
        fig9=report(
            f"{REPORTS}/paper/fig9-max-min-ratio.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "Fig. 9 max/min ratio"},
        ),
        modal=report(
            f"{REPORTS}/paper/modal-vs-paper.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "modal vs paper"},
        ),
        irregular=report(
            f"{REPORTS}/paper/irregular-track.png",
            caption="../report/paper.rst",
            category="Paper reproduction",
            labels={"figure": "irregular track"},
        ),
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
        figures=lambda wildcards, output: os.path.dirname(output.fig3),
        speed_step_kmh=STUDY["paper"]["speed_step_kmh"],
    script:
        "../scripts/paper.py"
