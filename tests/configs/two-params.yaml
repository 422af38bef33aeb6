# A self-contained study with two sampled parameters on one track (N = 16: 64 runs); every
# other vehicle parameter keeps its Table 1 value, speed its 50 km/h, unless under fixed.
#   snakemake --cores 2 --configfile tests/configs/two-params.yaml
study: two-params
tracks: [tracks/paper-path.yaml]
parameters:
  fill_level: {distribution: uniform, low: 0.4, high: 0.8}
  speed_kmh:  {distribution: uniform, low: 40,  high: 60}
fixed:
  damage_exponent: 3
sampling: {n: 16, seed: 3}
analysis: {num_resamples: 20, convergence_resamples: 20}
outputs:
  - {quantity: hot_spot_ratio, transform: log}
chunk_size: 64
paper: {enabled: false}
# the constant-speed path (speed_kmh) on the bundled tracks, which carry speed limits
track_options: {speed_limits: none}
