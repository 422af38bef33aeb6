# Convergence-controlled sampling (docs/workflow.md): the design of n = 16, 32, 64, ... base
# samples is analysed until the widest 95 % confidence interval of ST (ST_conf) of every
# output on every track is below until_ci, or n reaches max_n.  2 tracks, 3 parameters
# (80 runs per track at n = 16); with until_ci 0.65 it stops at n = 64 (tests/test_until_ci.py:
# the widest ST_conf is 2.78, 1.11, 0.63, 0.48 at n = 16, 32, 64, 128 since the cant rolls the car).
#   snakemake --cores 2 --configfile tests/configs/until-ci.yaml
study: until-ci
tracks:
  - tracks/paper-path.yaml
  - tracks/main-line.yaml
parameters:
  fill_level:      {distribution: uniform, low: 0.3,  high: 0.9}
  liquid_damping:  {distribution: uniform, low: 1000, high: 5000}
  speed_kmh:       {distribution: uniform, low: 30,   high: 70}
fixed:
  damage_exponent: 3
sampling: {method: sobol, n: 16, seed: 5, until_ci: 0.65, max_n: 128}
analysis: {num_resamples: 50, convergence_resamples: 20}
outputs:
  - {quantity: hot_spot_ratio, transform: log}
  - {quantity: sloshing_effect_damped}
chunk_size: 160
paper: {enabled: false}
# the constant-speed path (speed_kmh) on the bundled tracks, which carry speed limits
track_options: {speed_limits: none}
