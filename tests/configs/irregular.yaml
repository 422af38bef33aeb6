# A tiny study on irregular track: the main line smooth and, as a scenario, with FRA
# irregularities, the track class and the realisation sampled with the liquid damping and the
# speed (inert on the smooth track).  From the repository root:
#   snakemake --cores 2 --configfile tests/configs/irregular.yaml
study: irregular
tracks:
  - tracks/main-line.yaml
  - {file: tracks/main-line.yaml, name: main-line-fra,
     irregularity: {spectrum: fra, band: [3, 150], seed: 11, pool: 4}}
parameters:
  liquid_damping:     {distribution: uniform, low: 1000, high: 5000}
  speed_kmh:          {distribution: uniform, low: 30,   high: 70}
  irregularity_class: {distribution: uniform, low: 4.5,  high: 6}
  irregularity_seed:  {distribution: uniform, low: 0,    high: 1}
model: {layout: tank-car}
sampling: {method: sobol, n: 16, seed: 5}
analysis: {num_resamples: 50}
outputs:
  - {quantity: unloading_ratio, rail: left}
  - {quantity: peak_force}
  - {quantity: hot_spot_ratio, transform: log}
chunk_size: 96
paper: {enabled: false}
# the constant-speed path (speed_kmh) on the bundled tracks, which carry speed limits
track_options: {speed_limits: none}
