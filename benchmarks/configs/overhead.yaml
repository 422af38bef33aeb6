# The per-track overhead study (issue 23, item 4): 6 short tracks (the 3 bundled ones, each
# at ds 0.5 m and, placed on the Earth by an origin so that they are geographic and get a
# GeoJSON as every track of a network does, at 1 m), 4 parameters, N = 16 (96 runs per
# track, one chunk each), no paper.
# Small on purpose: what is measured is the cost of every job but simulate, per track.
#   python benchmarks/overhead.py
study: overhead
tracks:
  - tracks/paper-path.yaml
  - tracks/main-line.yaml
  - tracks/mountain-freight.yaml
  - {file: tracks/paper-path.yaml, name: paper-path-1m, ds: 1.0,
     origin: {lon: 15.6, lat: 48.2, bearing_deg: 30}}
  - {file: tracks/main-line.yaml, name: main-line-1m, ds: 1.0,
     origin: {lon: 15.65, lat: 48.2, bearing_deg: 30}}
  - {file: tracks/mountain-freight.yaml, name: mountain-freight-1m, ds: 1.0,
     origin: {lon: 15.7, lat: 48.2, bearing_deg: 30}}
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
chunk_size: 96
paper: {enabled: false}
