# @package protocol
# A reduced profile for a quick look and for the tests: few repetitions, few predicates.
defaults:
  - paper
  - _self_

exp2:
  repetitions: 3
  predicates: [heavy, red, empty, tall]

exp2_authors:
  repetitions: 3
  predicates: [heavy, red, empty, tall]

exp2_balanced:
  repetitions: 3
  predicates: [heavy, red, empty, tall]

exp2_authors_balanced:
  repetitions: 3
  predicates: [heavy, red, empty, tall]

exp1:
  runs: 3
  figure3_embeddings: null

exp1_random:
  runs: 3
