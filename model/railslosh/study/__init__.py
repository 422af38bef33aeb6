"""A study: its configuration, its design and runs, their analysis and the report.

One subpackage per concern, each with a facade (its ``__init__``) that the workflow's
scripts import; they import downward only, in the order

    methods  <  config  <  design  <  analysis  <  report

* :mod:`.methods`: the sensitivity methods, one module each (spec, design, indices);
* :mod:`.config`: the configuration checks of DAG time (no numpy, no xarray);
* :mod:`.design`: the SALib problem, the design matrix, the runs (chunks), their outputs
  and validity;
* :mod:`.analysis`: indices of the outputs, along the rail (per segment), hot spots,
  convergence-controlled stopping;
* :mod:`.report`: the study report, its figures and maps.

See docs/architecture.md.
"""
