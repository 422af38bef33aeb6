# The tiny test study: 2 tracks, 4 parameters, N = 16 (96 runs per track, 3 chunks of 40).
# About 25 s on 2 cores.  From the repository root:
#   snakemake --cores 2 --configfile tests/configs/tiny.yaml
study: tiny
tracks:
  - tracks/paper-path.yaml
  - tracks/main-line.yaml
parameters:
  fill_level:      {distribution: uniform, low: 0.3,  high: 0.9}
  liquid_damping:  {distribution: uniform, low: 1000, high: 5000}
  speed_kmh:       {distribution: uniform, low: 30,   high: 70}
  damage_exponent: {distribution: uniform, low: 3,    high: 4}
sampling: {method: sobol, n: 16, seed: 5}
analysis: {num_resamples: 50}
outputs:
  - {quantity: hot_spot_ratio}
  - {quantity: hot_spot_ratio, transform: log}
  - {quantity: sloshing_effect_damped}
chunk_size: 40
figures: {svg: true}   # (the default is PNG only: the SVG path is tested here)
paper: {enabled: false}
# the constant-speed path (speed_kmh) on the bundled tracks, which carry speed limits
track_options: {speed_limits: none}
