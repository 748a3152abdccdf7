# The study that .ci/slurm runs through profiles/slurm and, for comparison, locally: every rule
# of `snakemake` (all but the videos) on one experiment, in as few jobs as that takes (15).
# 30 short generations make each evolve job run for a few seconds after its first state file,
# long enough to be cancelled mid-run and resumed.
seeds: [1, 2]
threads: 1
evolution:
  population_size: 4
  offspring_size: 2
  generations: 30
  initial_mutations: 2
simulation:
  seconds: 30.0
terrains:
  plain:
    kind: plain
conditions:
  plain_nola:
    terrain: plain
    modules: [brick, hinge]
  plain_la:
    terrain: plain
    modules: [brick, hinge, linear_actuator]
experiments:
  exp1:
    title: "LA vs. No LA"
    conditions: [plain_la, plain_nola]
analysis:
  best_per_condition: 2
