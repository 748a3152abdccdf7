# The model study's ablation: Experiment 2 (plain_nola vs. rough_nola) in each arm, from the
# runs table that each arm's own study committed under docs/results/arms/ARM/runs.csv (v1: the
# replication before the reference physics; default: config/replication.yaml; the others:
# config/arms/ARM.yaml). `snakemake -c1 ablation --configfile config/ablation.yaml` writes
# results/tables/ablation.csv and .md and results/figures/ablation.png and .pdf from those files
# alone (no evolution; a missing file stops it naming the arm). The rest of the file is the
# replication's Experiment 2 with the default model, so that the experiment is defined; its
# default target (`snakemake -c2 --configfile config/ablation.yaml`) would also run those 40
# runs, the same runs as config/replication.yaml's plain_nola and rough_nola. Every key is
# explained in config/README.md ("ablation", "Arms").

seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
threads: 1

# The default model (config/replication.yaml's): every reference behaviour, no bug.
reference:
  physics: [hinge_plate, self_collision, velocity_servo, spawn_clearance, joined_links_overlap,
    module_geometry, la_plate]
  bugs: []

evolution:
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

ablation:
  experiment: exp2_environment
  arms:
    v1: docs/results/arms/v1/runs.csv
    default: docs/results/arms/default/runs.csv
    as_run: docs/results/arms/as_run/runs.csv
    ablation_a: docs/results/arms/ablation_a/runs.csv
    ablation_b: docs/results/arms/ablation_b/runs.csv
    ablation_c: docs/results/arms/ablation_c/runs.csv
    bugs_only: docs/results/arms/bugs_only/runs.csv
