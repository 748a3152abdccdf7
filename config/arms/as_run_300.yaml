# Arm as_run_300 of the model study (config/README.md, "Arms"): the replication's design
# (config/replication.yaml: 20 seeds, mu 30, lambda 15, 300 generations, 30 s evaluations,
# the reference hills; the same simulation block, but with the validity rule off, as in
# config/as_run.yaml: the reference had none) with one
# model: the as_run arm, Experiment 2 only, run for the paper's 300 generations instead of
# 50 (its first 50 generations are the as_run arm's Experiment 2 runs: a run's records do
# not depend on its generation count, tests/test_evolve_prefix.py). The arms differ only in
# their reference section. Run it in a clone of its own (each arm writes results/):
# `snakemake -c2 --configfile config/arms/as_run_300.yaml`; its aggregated results go to
# docs/results/arms/as_run_300/ (runs.csv, progression.csv, provenance.md), which
# config/ablation.yaml reads. This file replaces config/config.yaml (it is not merged into
# it).

seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
threads: 1

reference:
  physics: [hinge_plate, self_collision, velocity_servo, spawn_clearance, joined_links_overlap,
    module_geometry, la_plate]
  bugs: [copy_parent_1, one_activation_step, discarded_severe_weights, bias_is_last_input,
    la_target_metres, spawn_ignores_terrain]

evolution:
  population_size: 30
  offspring_size: 15
  generations: 300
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
  # The reference had no validity rule: flagged evaluations keep their fitness, and
  # evaluations.parquet's column flagged says which the rule would have made invalid. The
  # arms of this folder differ from each other only in their reference section, and from
  # the default arm (config/replication.yaml) also in this rule.
  validity:
    enabled: false
    max_penetration_m: 0.02

terrains:
  plain:
    kind: plain
  rough:
    kind: reference # the reference study's hills mesh, as its Experiment 2 ran on it

conditions:
  plain_nola:
    terrain: plain
    modules: [brick, hinge]
  rough_nola:
    terrain: rough
    modules: [brick, hinge]

experiments:
  exp2_environment:
    title: "Experiment 2: Plain vs. Rough (no LA)"
    conditions: [plain_nola, rough_nola]
    headline: rank_sum
    paper: exp2

analysis:
  alpha: 0.05
  best_per_condition: 10
