# A study on the TTOBench line St. Gallen - Wil (29.6 km, 13 speed limits 80-125 km/h, stops
# at both ends) in ../shared: each run follows its speed profile (docs/speed.md), the speed
# factor sampled in [0.8, 1.05]; the design rule's cant, each curve at its own limit (the
# file has no cant).  From the repository root (needs the ../shared checkout):
#   snakemake --cores 2 --configfile tests/configs/ttobench-profile.yaml
study: ttobench-profile
tracks:
  - {file: ../shared/tracks/ttobench-stgallen-wil/CH_StGallen_Wil.json, cant: design_rule}
track_options: {ds: 1.0}
parameters:
  fill_level:      {distribution: uniform, low: 0.3,  high: 0.9}
  speed_factor:    {distribution: uniform, low: 0.8,  high: 1.05}
  acceleration:    {distribution: uniform, low: 0.1,  high: 0.3}
fixed: {max_speed_kmh: 100, braking: 0.35}
model: {segment_length: 10.0, references: [frozen]}
sampling: {method: sobol, n: 8, seed: 3}
analysis: {num_resamples: 20}
outputs:
  - {quantity: hot_spot_ratio, transform: log}
  - {quantity: unloading_ratio, rail: left}
chunk_size: 40
paper: {enabled: false}
