"""The study report (Markdown, from templates), its figures and maps."""

from railslosh.study.report.document import write_report
from railslosh.study.report.maps import plot_along_track, plot_dominant_map, plot_map
from railslosh.study.report.plots import (
    plot_convergence,
    plot_indices,
    plot_message,
    plot_profiles,
    plot_scatter,
    plot_validity,
)
from railslosh.study.report.scenarios import irregularity_label

__all__ = [
    "irregularity_label",
    "plot_along_track",
    "plot_convergence",
    "plot_dominant_map",
    "plot_indices",
    "plot_map",
    "plot_message",
    "plot_profiles",
    "plot_scatter",
    "plot_validity",
    "write_report",
]
