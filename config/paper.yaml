# The paper's full study (Oud & van der Pool 2022): 20 runs per condition, mu 100, lambda 50,
# 300 generations, 30 s evaluations; plus Experiment 3, which the paper could not run (the
# linear actuator on rough terrain). Every key is explained in config/README.md.
#
#   snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml
#
# This file replaces config/config.yaml (it is not merged into it), so it sets every key.

seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
threads: 1 # the SLURM profile sets 4 threads per evolution job

# What of the reference study's computation to reproduce (config/README.md, "reference"):
# its physics (the hinge's plate, self-collision, its servo law, its spawn clearance, its
# overlap rule, its hinge and LA geometry), all on by default, and its bugs, none by default.
# `physics: []` and `bugs: []` give evomorph's earlier model; config/as_run.yaml has all on.
reference:
  physics: [hinge_plate, self_collision, velocity_servo, spawn_clearance, joined_links_overlap,
    module_geometry, la_plate]
  bugs: []

evolution:
  population_size: 100
  offspring_size: 50
  generations: 300
  initial_mutations: 10

simulation:
  seconds: 30.0
  timestep_s: 0.005
  control_hz: 8.0
  sample_hz: 5.0
  target_angle_deg: 60.0 # beta0 = pi/3 from east: 30 degrees east of the initial heading
  steering: true
  fitness_cap: 50.0

terrains:
  plain:
    kind: plain
  rough:
    kind: reference # the reference study's hills mesh, as its Experiment 2 ran on it
  # A roughness sweep (the paper's future work): procedural fields with the reference's
  # statistics inside a disc of radius disc_radius_m around the start (roughness 1.0), e.g.
  # rough_05:
  #   kind: rough
  #   size_m: 8.0
  #   roughness: 0.5
  #   disc_radius_m: 3.3
  #   seed: 1
  # rough_20:
  #   kind: rough
  #   roughness: 2.0
  #   seed: 1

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
  # A stronger linear actuator: the reference force (0.17658 N) cannot lift its own rod and
  # a brick (docs/method.md §3.2); e.g. 2 N:
  # plain_la_strong:
  #   terrain: plain
  #   modules: [brick, hinge, linear_actuator]
  #   linear_actuator:
  #     force_n: 2.0
  # The 10 cm linear actuator of the paper's future work (stroke 0.10 m, 0.0717 kg; the
  # module 10 cm long):
  # plain_la_10cm:
  #   terrain: plain
  #   modules: [brick, hinge, linear_actuator]
  #   linear_actuator:
  #     length_m: 0.10
  #     stroke_m: 0.10
  #     mass_kg: 0.0717
  # Roughness sweep conditions, one per terrain above:
  # rough_05_nola:
  #   terrain: rough_05
  #   modules: [brick, hinge]
  # rough_20_nola:
  #   terrain: rough_20
  #   modules: [brick, hinge]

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
  # exp4_strong_la:
  #   title: "Strong LA vs. No LA (plain)"
  #   conditions: [plain_la_strong, plain_nola]
  # exp5_10cm_la:
  #   title: "10 cm LA vs. No LA (plain)"
  #   conditions: [plain_la_10cm, plain_nola]
  # exp6_roughness:
  #   title: "Roughness 0.5 vs. 2.0"
  #   conditions: [rough_05_nola, rough_20_nola]

analysis:
  alpha: 0.05
  best_per_condition: 10
