"""The figures of the paper reproduction: file stems and captions.

Plain data, no imports: ``workflow/rules/paper.smk`` reads :data:`FIGURES` when Snakemake
parses the DAG, which must not pay for numpy, xarray or matplotlib.
"""

#: figure file stems (PNG + SVG each) and what they show
FIGURES = {
    "fig3-free-response": (
        "Figure 3: free response of roll and slosh, three dampings, log time axis"
    ),
    "fig4-5-track": "Figures 4-5: plan view and radius of the paper-path track",
    "fig6-wheel-forces": (
        "Figure 6: right-side wheel force along the track, sloshing against non-sloshing"
    ),
    "fig7-sloshing-effect": "Figure 7: sloshing effect on the summed damage against damping",
    "fig8-damage-distribution": "Figure 8: damage per segment along the track",
    "fig9-max-min-ratio": "Figure 9: maximum-to-minimum segment damage against speed",
    "modal-vs-paper": ("Beyond the paper: the modal sloshing model against the paper's pendulum"),
    "irregular-track": (
        "Beyond the paper: hot-spot ratio and sloshing effect against speed on irregular track"
    ),
}

#: the short label of each figure in the HTML report (``snakemake --report``)
LABELS = {
    "fig3-free-response": "Fig. 3 free response",
    "fig4-5-track": "Figs. 4-5 track",
    "fig6-wheel-forces": "Fig. 6 wheel forces",
    "fig7-sloshing-effect": "Fig. 7 sloshing effect",
    "fig8-damage-distribution": "Fig. 8 damage distribution",
    "fig9-max-min-ratio": "Fig. 9 max/min ratio",
    "modal-vs-paper": "modal vs paper",
    "irregular-track": "irregular track",
}
assert LABELS.keys() == FIGURES.keys()

#: figures shown in their own section of the report, not in the list of figures
IN_SECTIONS = ("irregular-track",)
