# The values that Oud & van der Pool (2022), "The Effects of the Environment and Linear
# Actuators on Robot Morphologies", report for their two experiments; read and checked by
# evomorph.analysis.paper. Row names are the paper's (its tables' first column, "Fitness" for
# the mean fitness of the final generation); p-values are as printed, two significant digits,
# in the tables' "p <" column (ggsignif's "%.2g" label of R's wilcox.test p-value).
#
# conditions: the paper's condition A and B, in the order of the tables' column heading
#   ("LA vs. No LA", "Plain vs. Rough"). A config experiment with `paper: KEY` must list its
#   conditions in this order: the terrain kind and whether the linear actuator is allowed
#   are checked when the config is read.
# directions: "a_greater" or "b_greater" per row, only where the paper's text says which
#   condition has the larger descriptor. It says so for no row: Experiment 1 finds no
#   difference; for Experiment 2 it says only that the rough-terrain robots "appear more
#   diverse and complex" (Section 5.2) and "are more complex and diverse in both morphology
#   and behavior" (Section 6), which names no descriptor.

# "Significant differences (p < 0.05) are boldfaced." (Table 3's caption)
alpha: 0.05

experiments:
  exp1:
    title: "Experiment 1: LA vs. No LA (plain)"
    conditions:
      - {terrain: plain, linear_actuator: true}   # "LA"
      - {terrain: plain, linear_actuator: false}  # "No LA"
    p:
      # Table 2 (label tab:wilcoxon-la-vs-nola), column "LA vs. No LA, p <".
      Branching: 0.82
      Coverage: 0.12
      Relative number of joints: 0.063
      Relative number of limbs: 0.31
      Relative length of limbs: 0.21
      Proportion: 0.35
      Absolute size: 0.85
      Symmetry: 0.85
      # Section 5.1: "there is no significant difference in mean fitness of the final
      # generation (p = 0.85)".
      Fitness: 0.85
    directions: {}
  exp2:
    title: "Experiment 2: Plain vs. Rough (no LA)"
    conditions:
      - {terrain: plain, linear_actuator: false}  # "Plain"
      - {terrain: rough, linear_actuator: false}  # "Rough"
    p:
      # Table 3 (label tab:exp2), column "Plain vs. Rough, p <"; every row bold (p < 0.05).
      # The paper reports no fitness p-value for Experiment 2.
      Branching: 1.3e-6
      Coverage: 7.6e-7
      Relative number of joints: 4.5e-6
      Relative number of limbs: 8.3e-8
      Relative length of limbs: 1.6e-6
      Proportion: 2.4e-6
      Absolute size: 0.0066
      Symmetry: 2.0e-6
    directions: {}
