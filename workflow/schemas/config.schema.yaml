$schema: "https://json-schema.org/draft/2020-12/schema"
title: railslosh study configuration
description: >
  Configuration of a sensitivity study (config.yaml, or a file given with --configfile,
  which replaces config.yaml rather than being merged into it). Every key is documented
  in docs/workflow.md. Unknown keys are errors. The defaults below are filled in for the
  keys a study omits; the checks a schema cannot express (parameter names and ranges,
  Sobol sizes, ds and segment length, track names) are in railslosh/study/config.py.
type: object
additionalProperties: false
properties:
  study:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    default: default
    description: name of the study; results go to <results_dir>/<study>/, the report to <reports_dir>/<study>.md
  results_dir:
    type: string
    default: results
    description: folder for the NetCDF results (relative to the working directory)
  reports_dir:
    type: string
    default: reports
    description: folder for the report and its figures
  tracks:
    type: array
    minItems: 1
    items:
      type: [string, object]
      description: "a track file, a scenario {file, name, irregularity}, or an OpenStreetMap network {network, select} (one track per running track of each selected line)"
      additionalProperties: false
      properties:
        file: {type: string, description: "track file (any format of docs/tracks.md)"}
        network:
          type: string
          description: "an OpenStreetMap GeoJSON export of railway ways: one track per running track of each selected line (docs/tracks.md, 'Networks'); instead of file"
        select:
          type: object
          additionalProperties: false
          description: "which ways of a network make tracks (with network only)"
          properties:
            lines: {type: [array, "null"], items: {type: string}, description: "line names (OSM name, else ref); default: all"}
            usage: {type: array, items: {type: string}, description: "OSM usage values of ways without service (none: untagged); default [main, branch]"}
            service: {type: array, items: {enum: [yard, siding, crossover, spur]}, uniqueItems: true, description: "service tracks to take in; default none"}
            min_length_m: {type: number, minimum: 0, description: "tracks shorter than this (m) are dropped; default 2000"}
        name: {type: string, description: "the scenario's name in result paths (default: the file stem, plus the spectrum and level of its own irregularity)"}
        irregularity:
          $ref: "#/properties/irregularity"
          description: "this track's irregularities, replacing the study's irregularity section (null: smooth)"
        ds: {type: number, exclusiveMinimum: 0, description: "this track's station step in m (overrides track_options.ds)"}
        smoothing_length: {type: [number, "null"], exclusiveMinimum: 0, description: "this track's smoothing length (m)"}
        line_name: {type: [string, "null"], description: "this track's line in an OpenStreetMap/GeoJSON export"}
        allow_reverse_cant: {type: boolean}
        cant: {enum: [from_file, design_rule, none], description: "this track's cant (docs/tracks.md)"}
        design_speed_kmh: {type: [number, "null"], exclusiveMinimum: 0, description: "the line's speed (km/h) for cant: design_rule"}
        speed_limits: {description: "this track's speed limits: from_file | none (constant speed_kmh) | a limit in km/h | [[from_m, limit_kmh], ...] (docs/speed.md; checked by railslosh.study.config)"}
        origin:
          type: object
          additionalProperties: false
          required: [lon, lat]
          description: "georeference a track in local metres: the WGS84 lon/lat (degrees) of its start and the bearing of its first heading (degrees clockwise from north); it then gets segments.geojson"
          properties:
            lon: {type: number, minimum: -180, maximum: 180}
            lat: {type: number, exclusiveMinimum: -90, exclusiveMaximum: 90}
            bearing_deg: {type: number, default: 0}
    description: "track files (any format of docs/tracks.md; a track's name is its file stem), scenarios {file, name, irregularity, and track options of their own}, or OSM networks {network, select, irregularity, track options} (docs/workflow.md)"
  track_options:
    type: object
    additionalProperties: false
    default: {}
    properties:
      ds: {type: number, exclusiveMinimum: 0, default: 0.5, description: "station step in m (at most 5)"}
      smoothing_length: {type: [number, "null"], exclusiveMinimum: 0, default: null, description: "m, for curvature estimated from plan-view points"}
      line_name: {type: [string, "null"], default: null, description: "line to chain from an OpenStreetMap export"}
      allow_reverse_cant: {type: boolean, default: false, description: "accept cant on the inner rail of a curve (real reverse-cant data)"}
      cant: {enum: [from_file, design_rule, none], default: from_file, description: "the cant: the file's, the design rule's at design_speed_kmh, or none (docs/tracks.md)"}
      design_speed_kmh: {type: [number, "null"], exclusiveMinimum: 0, default: null, description: "km/h, the line's speed for cant: design_rule (until the speed limits feed it)"}
      speed_limits: {default: from_file, description: "the tracks' speed limits: from_file | none (constant speed_kmh) | a limit in km/h | [[from_m, limit_kmh], ...] (docs/speed.md)"}
  parameters:
    type: object
    minProperties: 2
    description: sampled parameters (names of docs/model.md plus speed_kmh and damage_exponent)
    additionalProperties:
      type: object
      additionalProperties: false
      required: [distribution]
      properties:
        distribution: {enum: [uniform, loguniform, normal, truncnormal, triangular]}
        low: {type: number}
        high: {type: number}
        mean: {type: number}
        sd: {type: number, exclusiveMinimum: 0}
        peak: {type: number}
        unit: {type: string, description: informational; must match the parameter's SI unit (or km/h for speed_kmh)}
  fixed:
    type: object
    default: {}
    description: values for parameters that are not sampled (override Table 1 defaults)
    additionalProperties: {type: number}
  model:
    type: object
    additionalProperties: false
    default: {}
    properties:
      sloshing_model: {enum: [paper, modal], default: paper}
      hold: {enum: [foh, zoh], default: foh}
      layout: {enum: [paper, tank-car], default: paper}
      cars: {type: integer, minimum: 1, default: 1}
      segment_length: {type: number, exclusiveMinimum: 0, default: 10.0, description: m}
      references:
        type: array
        items: {enum: [frozen, damped]}
        uniqueItems: true
        default: [frozen, damped]
      store_profiles: {type: boolean, default: true, description: keep the damage profile of every run}
      unloading_limit: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.6, description: "wheel unloading dQ/Q0 above which a run is unsafe (EN 14363 / UIC 518)"}
      lead_in: {type: number, minimum: 0, maximum: 10000, default: 100.0, description: "m, the transition from a straight into a track that starts in a curve (docs/model.md); at most 10 km"}
      cant_roll: {type: boolean, default: true, description: "the cant and the cross-level roll the car (docs/model.md); false: the paper's assumption"}
      channels: {type: array, items: {type: string}, default: [], description: "excitation channels added to each track's own (railslosh.excitation.CHANNELS; docs/architecture.md)"}
      honour_stops: {type: boolean, default: true, description: "a track's speed profile comes to rest at the stops of its file (docs/speed.md)"}
      train_length: {type: number, minimum: 0, maximum: 3000, default: 500.0, description: "m, a higher speed limit applies once the train's rear has passed its start (docs/speed.md)"}
  sampling:
    type: object
    additionalProperties: false
    required: [n]
    default: {n: 256}
    properties:
      method: {enum: [sobol, morris], default: sobol}
      n: {type: integer, minimum: 2, description: "base samples N (a power of two for sobol; trajectories for morris)"}
      second_order: {type: boolean, default: false}
      scramble: {type: boolean, default: true}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 20261212}
      num_levels: {type: integer, minimum: 2, default: 4, description: morris grid levels}
      until_ci: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "double n until the widest ST_conf of every output and track is below this (docs/workflow.md)"}
      max_n: {type: integer, minimum: 2, description: "the largest n of until_ci (a power of two >= n)"}
  analysis:
    type: object
    additionalProperties: false
    default: {}
    properties:
      num_resamples: {type: integer, minimum: 10, default: 500, description: bootstrap resamples for the confidence intervals}
      convergence_resamples: {type: integer, minimum: 10, default: 100, description: bootstrap resamples on the design prefixes N/8..N/2}
      conf_level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1}
  irregularity:
    type: [object, "null"]
    default: null
    description: "track irregularities on every track of the study (docs/irregularities.md); null: smooth design geometry"
    additionalProperties: false
    required: [spectrum]
    properties:
      spectrum: {enum: [fra, erri]}
      class: {type: number, minimum: 1, maximum: 6, description: "FRA track class (when not sampled as irregularity_class)"}
      level: {enum: [low, high], description: "ERRI B176 level"}
      band: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [3, 150], description: "wavelength band in m"}
      seed: {type: integer, minimum: 0, default: 1, description: "first seed of the pool of realisations"}
      pool: {type: integer, minimum: 1, default: 8, description: "realisations a sampled irregularity_seed draws from"}
  field:
    type: object
    additionalProperties: false
    default: {}
    description: indices and hot spots along the rail (docs/field.md)
    properties:
      threshold: {type: number, exclusiveMinimum: 0, default: 2.0, description: "relative segment damage (over the static wheel load's) whose exceedance probability is mapped"}
      ci_segments: {type: [integer, "null"], minimum: 1, default: 32, description: "evenly spaced segments that get bootstrap CIs of their indices (null: all)"}
      min_log_sd: {type: number, minimum: 0, default: 0.05, description: "a segment whose ln damage varies less (sd over the runs) has its indices masked (docs/field.md, 'Where indices mean something')"}
      block_mib: {type: number, exclusiveMinimum: 0, default: 512, description: "memory budget (MiB) of one block of segments of the field job: the profiles are analysed a block at a time (docs/field.md, 'Blocks of segments'); the results do not depend on it"}
  figures:
    type: object
    additionalProperties: false
    default: {}
    description: the study's figures (reports/<study>/)
    properties:
      svg: {type: boolean, default: false, description: "also an SVG (vector) copy beside each PNG, for publications (drawing it costs ~20 % of a figures job)"}
  report:
    type: object
    additionalProperties: false
    default: {}
    description: the report of a study with several tracks, a network (docs/network.md)
    properties:
      lines: {type: array, items: {type: string}, default: [], description: "tracks (by name) whose pages get the per-track figures besides those the network's ranking puts in its top figure_lines"}
      figure_lines: {type: integer, minimum: 0, default: 5, description: "the first lines of the network's ranking (by P(worst on network), then the 95 % relative damage) that get their figures"}
  outputs:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [quantity]
      properties:
        quantity:
          enum: [hot_spot_ratio, hot_spot_ratio_p99_p50, hot_spot_station, damage_total, damage_index,
                 peak_force, min_force, unloading_ratio, unloading_station, lift_off, unsafe,
                 overturning_acceleration, cant_deficiency_max, cant_deficiency_share,
                 cant_excess_max, cant_excess_share, sloshing_effect_frozen, sloshing_effect_damped,
                 peak_increment_frozen, peak_increment_damped]
        rail: {enum: [right, left], default: right}
        transform: {enum: [none, log], default: none}
  confirm_large:
    type: boolean
    default: false
    description: "run a study above the size check (memory of its largest job beyond this machine's, more than 100000 jobs, or more than a week of this machine's cores; docs/workflow.md)"
  chunk_size:
    type: integer
    minimum: 1
    default: 2048
    description: runs per simulate job
  paper:
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {type: boolean, default: true, description: also regenerate the paper reproduction (reports/paper-reproduction.md)}
      track: {type: string, default: tracks/paper-path.yaml}
      speed_step_kmh: {type: number, exclusiveMinimum: 0, default: 5}
required: [tracks, parameters, outputs]
