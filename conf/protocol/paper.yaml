# @package protocol
# The paper's protocols in full (make repro). `protocol=quick` is a reduced profile.
exp2:
  dataset: ispy32
  # Time budgets per object in seconds: each behavior once, twice, three times.
  budgets: [108, 212, 316]
  repetitions: 100
  # Monte-Carlo walks sampled per policy choice.
  n_walks: 100
  # null: every test predicate; or a list of predicate names.
  predicates: null
