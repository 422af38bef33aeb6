"""Reproduction of the paper: its Figures 3-9 and a side-by-side table of its numbers.

Deterministic scenarios on the bundled ``paper-path`` track (:mod:`.settings` lists
them); beyond the paper, the ``modal`` sloshing model, the ``tank-car`` axle layout, a
variant of the track with abrupt curvature changes and 32 fixed realisations of irregular
track per FRA class 4 and 6 (:mod:`.beyond`).

Entry point: :func:`reproduce` (computations, figures, Markdown table).  The pieces can be
used on their own:

=====================  ==============================================================
``figure_names``       :data:`FIGURES`, plain data (read at Snakemake DAG-parse time)
``settings``           the fixed scenarios, the paper's stated numbers, :class:`Settings`
``physics``            Figure 3's free response, the pendulum alone, roll/slosh coupling
``tracks``             the abrupt-track variant, transition lengths, station descriptions
``scenarios``          the sweeps and :func:`compute` -> :class:`Reproduction`
``beyond``             the irregular track: :func:`irregular_study`, :class:`Spread`
``numbers``            the derived numbers (:func:`headline`, :func:`force_numbers`, ...)
``figures``            :func:`make_figures`
``table``              :func:`table_rows`, the side-by-side table
``report``             :func:`render_markdown` (prose in ``templates/``), :func:`reproduce`
``markdown``           number formatting, Markdown tables, the ``templates/`` loader
=====================  ==============================================================

Importing this package is cheap: the names below are loaded on first use.  No Snakemake
here; see ``workflow/scripts/paper.py``.
"""

from .figure_names import FIGURES

_LAZY = {
    "reproduce": "report",
    "render_markdown": "report",
    "beyond_markdown": "report",
    "inconsistencies": "report",
    "compute": "scenarios",
    "Reproduction": "scenarios",
    "scenario_grid": "scenarios",
    "histories": "scenarios",
    "profiles": "scenarios",
    "irregular_study": "scenarios",
    "IrregularStudy": "beyond",
    "Spread": "beyond",
    "spread": "beyond",
    "make_figures": "figures",
    "table_rows": "table",
    "Row": "table",
    "Settings": "settings",
    "scenario_params": "settings",
    "FILL_LEVEL": "settings",
    "SPEEDS_KMH": "settings",
    "DAMPINGS": "settings",
    "LAWS": "settings",
    "REFERENCES": "settings",
    "PAPER": "settings",
    "free_response_log": "physics",
    "pendulum_frequency": "physics",
    "quasi_static_roll_ratio": "physics",
    "abrupt_track": "tracks",
    "transition_lengths": "tracks",
    "describe_station": "tracks",
    "headline": "numbers",
    "Headline": "numbers",
    "force_numbers": "numbers",
    "ForceNumbers": "numbers",
    "amplitude_ratio": "numbers",
    "speed_exponent": "numbers",
    "lag_metres": "numbers",
    "local_hot_spot_increase": "numbers",
}

__all__ = ["FIGURES", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
