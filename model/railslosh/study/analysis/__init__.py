"""The analysis of a study's runs: the indices of each output (:func:`analyse`, by the
study's method), the indices and hot spots along the rail (:func:`along_rail`), and the
decision of a level of convergence-controlled sampling (:func:`level_decision`)."""

from railslosh.study.analysis.indices import ANALYSIS_DEFAULTS, analyse, indices_table
from railslosh.study.analysis.rail_field import FIELD_DEFAULTS, along_rail, geojson, xy_of
from railslosh.study.analysis.stopping import level_decision, stopping_lines

__all__ = [
    "ANALYSIS_DEFAULTS",
    "FIELD_DEFAULTS",
    "along_rail",
    "analyse",
    "geojson",
    "indices_table",
    "level_decision",
    "stopping_lines",
    "xy_of",
]
