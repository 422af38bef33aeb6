# Default sensitivity study of railslosh (see docs/workflow.md for every key).
# Run it with:  snakemake --cores all        (results/ and reports/default.md)
study: default

# Track files, any format of docs/tracks.md; a track's name is its file stem.  A mapping
# {file, name, irregularity} is a scenario: the same file with track irregularities
# (docs/irregularities.md); the report sets each beside its smooth track.
# The bundled tracks carry speed limits (speed_limit_kmh per element): each run follows its
# speed profile along the line (docs/speed.md).  paper-path has no cant in its file (the
# paper's assumption): here it gets the design rule's at its 70 km/h limit (docs/tracks.md).
tracks:
  - {file: tracks/paper-path.yaml, cant: design_rule, design_speed_kmh: 70}
  - tracks/mountain-freight.yaml
  - tracks/main-line.yaml
  - {file: tracks/paper-path.yaml, cant: design_rule, design_speed_kmh: 70,
     irregularity: {spectrum: erri, level: low}}
  - {file: tracks/mountain-freight.yaml, irregularity: {spectrum: erri, level: low}}
  - {file: tracks/main-line.yaml, irregularity: {spectrum: erri, level: low}}
track_options:
  ds: 0.5          # m, station step of the simulation

# Sampled parameters: names as in docs/model.md (SI units), plus speed_factor (the running
# speed as a fraction of the line's limit; the train's max_speed_kmh, acceleration and
# braking take their defaults, docs/speed.md; a study of tracks without limits samples
# speed_kmh instead), damage_exponent (the power n of the damage law) and the irregularity
# factors: the amplitude factor on the spectrum and the realisation (a pool of
# irregularity.pool tracks); on the smooth tracks the two have no effect (their indices
# there are zero).
parameters:
  fill_level:         {distribution: uniform, low: 0.3,   high: 0.9,   unit: "1"}
  liquid_damping:     {distribution: uniform, low: 1000,  high: 5000,  unit: N m s/rad}
  spring_stiffness:   {distribution: uniform, low: 3.5e+6, high: 6.5e+6, unit: N/m}
  speed_factor:       {distribution: uniform, low: 0.8,   high: 1.05,  unit: "1"}
  damage_exponent:    {distribution: uniform, low: 3,     high: 4,     unit: "1"}
  irregularity_scale: {distribution: uniform, low: 0.5,   high: 1.0,   unit: "1"}
  irregularity_seed:  {distribution: uniform, low: 0,     high: 1,     unit: "1"}

# Values of the parameters that are not sampled (Table 1 of the paper by default).
fixed: {}

model:
  sloshing_model: paper    # paper | modal (linear sloshing theory, docs/sloshing.md)
  hold: foh                # first-order hold: exact for clothoid transitions
  layout: tank-car         # paper: one contact point per side | tank-car: 2 bogies x 2 axles
                           # (the irregularities are averaged over the wheels: docs/irregularities.md)
  cars: 1
  segment_length: 10.0     # m
  references: [frozen, damped]

sampling:
  method: sobol            # sobol (Saltelli/Sobol sequence) | morris (screening)
  n: 2048                  # base samples (power of two); runs = n (k + 2) per track
  second_order: false
  scramble: true
  seed: 20261212

analysis:
  num_resamples: 500       # bootstrap resamples for the confidence intervals
  convergence_resamples: 100   # resamples on the prefixes N/8, N/4, N/2 of the design
  conf_level: 0.95
  seed: 1

# Quantities that get Sobol indices (per track).
# The first is the hot-spot output of the figures: the log of the max/min ratio (the raw
# ratio is strongly right-skewed; its indices describe the tail, and it gets PAWN beside Sobol).
outputs:
  - {quantity: hot_spot_ratio, rail: right, transform: log}
  - {quantity: hot_spot_ratio, rail: left, transform: log}
  - {quantity: hot_spot_ratio, rail: right}
  - {quantity: sloshing_effect_damped, rail: right}
  - {quantity: damage_index, rail: right}
  - {quantity: peak_force, rail: right}
  - {quantity: unloading_ratio, rail: left}   # safety: defined for every run

# Indices and hot spots along the rail (field.nc, maps, segments.geojson; docs/field.md)
field:
  threshold: 2.0       # relative segment damage whose exceedance probability is mapped
  ci_segments: 32      # segments with bootstrap CIs of their indices

figures:
  svg: false               # true: also an SVG (vector) copy beside each PNG of reports/default/

chunk_size: 2048           # runs per simulate job (9 per track); at variable speed a job holds ~64 B per run and station

paper:
  enabled: true
  track: tracks/paper-path.yaml
