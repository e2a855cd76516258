# @package protocol
# A reduced profile for a quick look and for the tests: few repetitions, few predicates.
exp2:
  dataset: ispy32
  budgets: [108, 212, 316]
  repetitions: 3
  n_walks: 100
  predicates: [heavy, red, empty, tall]
