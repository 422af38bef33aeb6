"""The configuration of a study, checked when the DAG is built (no numpy, no xarray).

``python -m railslosh.study.config my.yaml`` checks a file without running anything.
"""

from railslosh.study.config.checks import (
    check_schema,
    load_yaml,
    main,
    n_chunks,
    n_runs,
    validate_study,
)
from railslosh.study.config.sampling import (
    STOPPING_KEYS,
    chunk_ranges,
    level_chunks,
    level_sampling,
    levels,
    runs_per_base,
)
from railslosh.study.config.tracks import (
    geographic_tracks,
    scenario_pairs,
    track_entries,
    track_irregularities,
    track_lines,
    track_names,
    track_networks,
    track_origins,
)

__all__ = [
    "STOPPING_KEYS",
    "check_schema",
    "chunk_ranges",
    "geographic_tracks",
    "level_chunks",
    "level_sampling",
    "levels",
    "load_yaml",
    "main",
    "n_chunks",
    "n_runs",
    "runs_per_base",
    "scenario_pairs",
    "track_entries",
    "track_irregularities",
    "track_lines",
    "track_names",
    "track_networks",
    "track_origins",
    "validate_study",
]
