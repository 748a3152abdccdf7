# The default study: a scaled-down version of the paper that `snakemake -c2` finishes in
# under 15 minutes on a 2-core machine. Every key is explained in config/README.md; the
# paper's full study is config/paper.yaml.

# Runs of two conditions are paired by position in this list (the signed-rank test needs
# at least 6 pairs to reach p < 0.05).
seeds: [1, 2, 3, 4, 5, 6]
threads: 1

# What of the reference study's computation to reproduce (config/README.md, "reference"):
# its physics (the hinge's plate, self-collision, its servo law, its spawn clearance, its
# overlap rule, its hinge and LA geometry), all on by default, and its bugs, none by default.
# `physics: []` and `bugs: []` give evomorph's earlier model; config/as_run.yaml has all on.
reference:
  physics: [hinge_plate, self_collision, velocity_servo, spawn_clearance, joined_links_overlap,
    module_geometry, la_plate]
  bugs: []

evolution:
  population_size: 20
  offspring_size: 10
  generations: 25
  initial_mutations: 10

simulation:
  seconds: 30.0
  timestep_s: 0.005
  control_hz: 8.0
  sample_hz: 5.0
  target_angle_deg: 60.0
  steering: true
  fitness_cap: 50.0

terrains:
  plain:
    kind: plain
  rough:
    kind: reference # the reference study's hills mesh, as its Experiment 2 ran on it

conditions:
  plain_nola:
    terrain: plain
    modules: [brick, hinge]
  plain_la:
    terrain: plain
    modules: [brick, hinge, linear_actuator]
  rough_nola:
    terrain: rough
    modules: [brick, hinge]

experiments:
  exp1_linear_actuator:
    title: "Experiment 1: LA vs. No LA (plain)"
    conditions: [plain_la, plain_nola]
    headline: rank_sum
    paper: exp1
  exp2_environment:
    title: "Experiment 2: Plain vs. Rough (no LA)"
    conditions: [plain_nola, rough_nola]
    headline: rank_sum
    paper: exp2

analysis:
  alpha: 0.05
  best_per_condition: 6

# Videos of each condition's best robots (docs/rendering.md): `enabled: true` puts them into
# the default target and the report; `snakemake -c2 videos` makes them either way.
videos:
  enabled: false
  seconds: 30.0
  fps: 30
  size: 640x480
  runs_per_condition: 3
