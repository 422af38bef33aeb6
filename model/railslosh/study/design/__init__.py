"""The design of a study and its runs: the SALib problem, the design matrix and its chunks,
the runs of a chunk (:func:`run_chunk`), gathered per track (:func:`gather`), the outputs
that the analysis reads and the runs' validity."""

from railslosh.errors import StudyError
from railslosh.study.design.outputs import check_complete, output_name, output_values, quantities
from railslosh.study.design.problem import DISTRIBUTIONS, long_name_of, problem, unit_of
from railslosh.study.design.runner import MODEL_DEFAULTS, gather, run_chunk
from railslosh.study.design.samples import (
    chunk_bounds,
    design,
    design_rows,
    n_chunks,
    n_runs_of,
    problem_of,
    sample_dataset,
)

__all__ = [
    "DISTRIBUTIONS",
    "MODEL_DEFAULTS",
    "StudyError",
    "check_complete",
    "chunk_bounds",
    "design",
    "design_rows",
    "gather",
    "long_name_of",
    "n_chunks",
    "n_runs_of",
    "output_name",
    "output_values",
    "problem",
    "problem_of",
    "quantities",
    "run_chunk",
    "sample_dataset",
    "unit_of",
]
