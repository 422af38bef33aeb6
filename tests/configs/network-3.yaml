# A network study (docs/network.md): three lines of the OpenStreetMap export of St. Poelten in
# ../shared as one `tracks:` entry (one track per running track of each selected line), each
# run on its speed profile from the lines' maxspeed, the design rule's cant.  From the
# repository root (needs the ../shared checkout):
#   snakemake --cores 2 --configfile tests/configs/network-3.yaml
study: network-3
tracks:
  - network: ../shared/tracks/osm-st-poelten/Sankt_Poelten.geojson
    select: {lines: [Traisentalbahn, "103 02", Kremser Bahn]}
    cant: design_rule
track_options: {ds: 1.0}
parameters:
  fill_level:      {distribution: uniform, low: 0.3,  high: 0.9}
  speed_factor:    {distribution: uniform, low: 0.8,  high: 1.05}
fixed: {max_speed_kmh: 100, acceleration: 0.15, braking: 0.35}
model: {references: [frozen]}
sampling: {method: sobol, n: 8, seed: 3}
analysis: {num_resamples: 20, convergence_resamples: 20}
outputs:
  - {quantity: hot_spot_ratio, transform: log}
  - {quantity: unloading_ratio, rail: left}
chunk_size: 16
report: {figure_lines: 1}
paper: {enabled: false}
