# A tiny study for the workflow tests: seconds per run, not minutes.
seeds: [1, 2]
threads: 1
evolution:
  population_size: 4
  offspring_size: 2
  generations: 1
  initial_mutations: 2
simulation:
  seconds: 1.0
terrains:
  plain:
    kind: plain
  rough:
    kind: rough
    size_m: 4.0
    seed: 3
conditions:
  plain_nola:
    terrain: plain
    modules: [brick, hinge]
  plain_la:
    terrain: plain
    modules: [brick, hinge, linear_actuator]
    linear_actuator:
      force_n: 2.0
  rough_nola:
    terrain: rough
experiments:
  exp1:
    title: "LA vs. No LA"
    conditions: [plain_la, plain_nola]
    paper: exp1
  exp2:
    conditions: [plain_nola, rough_nola]
    headline: signed_rank
    paper: exp2
analysis:
  best_per_condition: 2
