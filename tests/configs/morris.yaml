# Morris screening of the tiny study's parameters on one track (8 trajectories, 40 runs).
#   snakemake --cores 2 --configfile tests/configs/morris.yaml
study: morris
tracks: [tracks/paper-path.yaml]
parameters:
  fill_level:      {distribution: uniform, low: 0.3,  high: 0.9}
  liquid_damping:  {distribution: uniform, low: 1000, high: 5000}
  speed_kmh:       {distribution: uniform, low: 30,   high: 70}
  damage_exponent: {distribution: uniform, low: 3,    high: 4}
sampling: {method: morris, n: 8, seed: 2}
analysis: {num_resamples: 50}
outputs:
  - {quantity: hot_spot_ratio}
  - {quantity: hot_spot_ratio, transform: log}
  - {quantity: sloshing_effect_damped}
chunk_size: 100
paper: {enabled: false}
# the constant-speed path (speed_kmh) on the bundled tracks, which carry speed limits
track_options: {speed_limits: none}
