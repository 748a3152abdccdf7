# The replication study: the paper's design (20 independent runs per condition, mu:lambda
# = 2:1, 30 s evaluations, the study's rough terrain) sized so that `snakemake -c2
# --configfile config/replication.yaml` finishes within 75 minutes on a 2-core machine
# (measured: 1 h 6 min from a fresh clone, docs/results/provenance.md).
# Its committed results, and what reproduces, are in docs/results.md.
#
# Experiments 1 and 2 are the paper's; 3 (the LA on rough ground) and 4 (an LA strong
# enough to lift its load) are the experiments the paper could not run. Every key is
# explained in config/README.md. This file replaces config/config.yaml (it is not merged
# into it), so it sets every key.

seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
threads: 1

# What of the reference study's computation to reproduce (config/README.md, "reference"):
# its physics (the hinge's plate, self-collision, its servo law, its spawn clearance, its
# overlap rule, its hinge and LA geometry), all on by default, and its bugs, none by default.
# `physics: []` and `bugs: []` give evomorph's earlier model; config/as_run.yaml has all on.
# The replication committed in docs/results before this section existed ran with both empty.
reference:
  physics: [hinge_plate, self_collision, velocity_servo, spawn_clearance, joined_links_overlap,
    module_geometry, la_plate]
  bugs: []

evolution:
  # The paper's mu 100, lambda 50 and 300 generations scaled by the measured cost of an
  # evaluation on 2 cores (docs/results.md § The study; the cost of a run in
  # docs/results/evidence.md).
  population_size: 30
  offspring_size: 15
  generations: 50
  initial_mutations: 10
  random_streams: independent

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
  rough_la:
    terrain: rough
    modules: [brick, hinge, linear_actuator]
  # The reference LA (0.17658 N) cannot lift its own rod and a brick; 2 N can.
  plain_la_strong:
    terrain: plain
    modules: [brick, hinge, linear_actuator]
    linear_actuator:
      force_n: 2.0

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
  exp3_la_rough:
    title: "Experiment 3: Plain vs. Rough (with LA)"
    conditions: [plain_la, rough_la]
    headline: rank_sum
  exp4_strong_la:
    title: "Experiment 4: 2 N LA vs. No LA (plain)"
    conditions: [plain_la_strong, plain_nola]
    headline: rank_sum

analysis:
  alpha: 0.05
  best_per_condition: 10
