$schema: "https://json-schema.org/draft/2020-12/schema"
title: evomorph study configuration
description: >
  One study: terrains, conditions (terrain + allowed modules + physics overrides),
  experiments (pairs of conditions), seeds, and the EA and simulation settings.
  Every key is explained in config/README.md. Defaults are the paper's values. Every number
  must be finite (NaN and infinities are refused) and every key given once.
type: object
additionalProperties: false
required: [seeds, terrains, conditions, experiments]
$defs:
  name:
    type: string
    pattern: "^[A-Za-z0-9_]+$"
  terrain:
    type: object
    # The procedural keys (and their defaults) apply to rough only; a plain or reference
    # terrain takes no other key (unevaluatedProperties sees the keys of the branch taken).
    # The rough keys, their defaults and bounds are those of evomorph.sim.terrain.TerrainSpec
    # (tests/test_terrain.py checks that they agree; config/README.md says why); the spec also
    # needs size_m to be a multiple of spacing_m and the grid to fit in memory (checked when the
    # config loads).
    unevaluatedProperties: false
    required: [kind]
    properties:
      kind:
        description: >-
          plain: a flat plane; reference: the reference study's hills mesh (no parameters);
          rough: a seeded procedural height field with the reference's statistics
        enum: [plain, reference, rough]
    if:
      properties:
        kind:
          const: rough
    then:
      properties:
        size_m:
          description: >-
            side of the square height field, m (<= 64; a multiple of spacing_m, at least two
            grid steps)
          type: number
          exclusiveMinimum: 0
          maximum: 64.0
          default: 8.0
        roughness:
          description: height scale; 1.0 = the reference hills, 0 = flat (<= 10)
          type: number
          minimum: 0
          maximum: 10.0
          default: 1.0
        spacing_m:
          description: height-field grid spacing, m (0.01 ... 0.125, the hills' lattice)
          type: number
          minimum: 0.01
          maximum: 0.125
          default: 0.125
        seed:
          description: seed of the terrain generator
          type: integer
          minimum: 0
          default: 1
        disc_radius_m:
          description: radius of the rough disc around the start, m (flat beyond; <= 64)
          type: number
          exclusiveMinimum: 0
          maximum: 64.0
          default: 3.3
  linear_actuator:
    type: object
    additionalProperties: false
    description: overrides of the linear actuator (defaults = the reference module)
    properties:
      length_m:
        description: retracted length, parent face to child face, m (0.01 ... 1)
        type: number
        minimum: 0.01
        maximum: 1.0
      stroke_m:
        description: stroke, m (> 0, at most the length)
        type: number
        exclusiveMinimum: 0
        maximum: 1.0
      mass_kg:
        description: mass, kg (0.001 ... 10)
        type: number
        minimum: 0.001
        maximum: 10.0
      force_n:
        description: force limit, N (> 0, <= 1000)
        type: number
        exclusiveMinimum: 0
        maximum: 1000.0
  condition:
    type: object
    additionalProperties: false
    required: [terrain]
    properties:
      terrain:
        description: name of an entry of `terrains`
        $ref: "#/$defs/name"
      modules:
        description: module types the body CPPN may place (besides the core)
        type: array
        items:
          enum: [brick, hinge, linear_actuator]
        minItems: 1
        uniqueItems: true
        default: [brick, hinge]
      linear_actuator:
        $ref: "#/$defs/linear_actuator"
  experiment:
    type: object
    additionalProperties: false
    required: [conditions]
    properties:
      title:
        type: string
      conditions:
        description: the two conditions compared, as [A, B]
        type: array
        items:
          $ref: "#/$defs/name"
        minItems: 2
        maxItems: 2
      headline:
        description: >
          which test gives the table's headline p column: rank_sum (unpaired, what the
          authors' code ran) or signed_rank (paired by seed index, what the paper's text names)
        enum: [signed_rank, rank_sum]
        default: rank_sum
      paper:
        description: >
          the paper's experiment this one reproduces (conditions in the paper's order), for
          results/tables/{experiment}_vs_paper; absent: the paper did not run it
        enum: [exp1, exp2]
properties:
  seeds:
    description: run seeds; runs of two conditions are paired by position in this list
    type: array
    items:
      type: integer
      minimum: 0
    minItems: 1
    uniqueItems: true
  threads:
    description: worker threads per evolution job
    type: integer
    minimum: 1
    default: 1
  evolution:
    type: object
    additionalProperties: false
    default: {}
    properties:
      population_size:
        description: mu, survivors per generation (2 ... 5000)
        type: integer
        minimum: 2
        maximum: 5000
        default: 100
      offspring_size:
        description: lambda, offspring per generation (1 ... 5000)
        type: integer
        minimum: 1
        maximum: 5000
        default: 50
      generations:
        description: generations after the initial population (0 ... 10000)
        type: integer
        minimum: 0
        maximum: 10000
        default: 300
      initial_mutations:
        description: mutations applied to each minimal initial genome (0 ... 1000)
        type: integer
        minimum: 0
        maximum: 1000
        default: 10
      evaluation_cache:
        description: >-
          an individual whose body and brain equal an earlier one's of the run takes its
          outcome instead of being simulated again; the records are the same either way
        type: boolean
        default: true
      random_streams:
        description: >-
          independent: each run's random streams come from (condition, seed); common: from
          the seed alone, so runs of two conditions with one seed share their random numbers
        enum: [independent, common]
        default: independent
  reference:
    description: >-
      what of the reference study's computation to reproduce (config/README.md,
      evomorph.reference): its physics, all on by default, and its bugs, none by default.
      Both empty give evomorph's model before the reference physics were added
    type: object
    additionalProperties: false
    default: {}
    properties:
      physics:
        description: reference behaviours of the body and the simulation to reproduce
        type: array
        items:
          enum:
            - hinge_plate
            - self_collision
            - velocity_servo
            - spawn_clearance
            - joined_links_overlap
            - module_geometry
            - la_plate
        uniqueItems: true
        default:
          - hinge_plate
          - self_collision
          - velocity_servo
          - spawn_clearance
          - joined_links_overlap
          - module_geometry
          - la_plate
      bugs:
        description: bugs of the reference code to reproduce; none by default
        type: array
        items:
          enum:
            - copy_parent_1
            - one_activation_step
            - discarded_severe_weights
            - bias_is_last_input
            - la_target_metres
            - spawn_ignores_terrain
        uniqueItems: true
        default: []
  simulation:
    type: object
    additionalProperties: false
    default: {}
    properties:
      seconds:
        description: evaluation time, s (> 0, <= 600)
        type: number
        exclusiveMinimum: 0
        maximum: 600.0
        default: 30.0
      timestep_s:
        description: physics time step, s (0.0001 ... 0.05)
        type: number
        minimum: 0.0001
        maximum: 0.05
        default: 0.005
      control_hz:
        description: CPG / control rate, Hz (> 0, at most 1 / timestep_s)
        type: number
        exclusiveMinimum: 0
        maximum: 10000.0
        default: 8.0
      sample_hz:
        description: >-
          rate at which the core position is recorded for the fitness, Hz (> 0, at most
          1 / timestep_s)
        type: number
        exclusiveMinimum: 0
        maximum: 10000.0
        default: 5.0
      target_angle_deg:
        description: target direction beta0, degrees counter-clockwise from +x (east), -360 ... 360
        type: number
        minimum: -360
        maximum: 360
        default: 60.0
      steering:
        description: "Lan's target steering of the CPG outputs"
        type: boolean
        default: true
      fitness_cap:
        description: fitness above this (> 0) is a physics glitch and set to 0; null disables
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 50.0
      validity:
        description: >-
          the validity rule (docs/method.md §4.6): an evaluation with a MuJoCo warning or a
          contact deeper than max_penetration_m is flagged (recorded always) and, when
          enabled, invalid
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled:
            description: >-
              true: a flagged evaluation is invalid (fitness -inf); false: it keeps its
              fitness (the reference had no such rule) and is only recorded as flagged
            type: boolean
            default: true
          max_penetration_m:
            description: >-
              the deepest contact allowed, robot-terrain (the start pose included) or
              robot-robot, m (> 0, <= 1)
            type: number
            exclusiveMinimum: 0
            maximum: 1.0
            default: 0.02
  terrains:
    type: object
    minProperties: 1
    propertyNames:
      $ref: "#/$defs/name"
    additionalProperties:
      $ref: "#/$defs/terrain"
  conditions:
    type: object
    minProperties: 1
    propertyNames:
      $ref: "#/$defs/name"
    additionalProperties:
      $ref: "#/$defs/condition"
  experiments:
    type: object
    propertyNames:
      $ref: "#/$defs/name"
    additionalProperties:
      $ref: "#/$defs/experiment"
  videos:
    description: >-
      videos and contact sheets of each condition's best robots, under results/videos/ (they
      need a headless GL backend and the render extra)
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: >-
          part of the default target (and so of the report); `snakemake videos` makes them
          either way
        type: boolean
        default: false
      seconds:
        description: simulated time, and length, of each video and contact sheet, s
        type: number
        exclusiveMinimum: 0
        default: 30.0
      format:
        description: >-
          video file format: mp4 (H.264) or webp (animated lossy WebP, which a Markdown page
          can show; its frames are held in memory, so ask for a small size and a low fps)
        enum: [mp4, webp]
        default: mp4
      fps:
        description: video frames per second, Hz
        type: number
        exclusiveMinimum: 0
        default: 30
      size:
        description: video frame size, WIDTHxHEIGHT in pixels
        type: string
        pattern: "^[1-9][0-9]*x[1-9][0-9]*$"
        default: 640x480
      runs_per_condition:
        description: >-
          videos per condition: the best robot of each of its best runs (ranked by the
          fitness of each run's best), at most one per seed
        type: integer
        minimum: 1
        default: 3
      sheet_stills:
        description: stills per robot on a condition's contact sheet
        type: integer
        minimum: 1
        default: 6
      sheet_size:
        description: size of each still of a contact sheet, WIDTHxHEIGHT in pixels
        type: string
        pattern: "^[1-9][0-9]*x[1-9][0-9]*$"
        default: 320x240
  analysis:
    type: object
    additionalProperties: false
    default: {}
    properties:
      alpha:
        description: significance level for bold p-values, 0 < alpha < 1
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.05
      best_per_condition:
        description: how many best runs' morphologies each condition's figure shows
        type: integer
        minimum: 1
        default: 10
  ablation:
    description: >-
      the model study's ablation (results/tables/ablation.csv, .md, results/figures/ablation.png,
      .pdf): one experiment of this config in each arm of the study, each arm's runs table
      committed by its own run of the workflow
    type: object
    additionalProperties: false
    required: [experiment, arms]
    properties:
      experiment:
        description: the name of an entry of experiments, whose conditions and paper key it takes
        $ref: "#/$defs/name"
      arms:
        description: >-
          arm name -> that arm's runs.csv (`evomorph aggregate`), relative to the workflow's
          folder, in the order of the table's columns
        type: object
        minProperties: 1
        propertyNames:
          $ref: "#/$defs/name"
        additionalProperties:
          type: string
          minLength: 1
