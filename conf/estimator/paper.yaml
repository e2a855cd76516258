# @package estimator
# The surrogate-weight estimators compared (src/guided_exploration/method/surrogate registers
# them by name): the paper's four, plus oracle (q's own kappas on its training objects,
# O_U without the held-out object), oracle_upper (q's own kappas on all of O_U, the
# held-out object included: an upper bound, not a method) and random (uniform random
# weights: the random policy).
names: [uniform, lex, ba, ba+lex, oracle, oracle_upper, random]
# Eq. 3: the k nearest known predicates (ties included).
k: 3
# Eq. 4: v(b) = w_{q,b} + epsilon ("paper"), or divided by t(b) ("per_second", the authors' code).
epsilon: 0.001
value: paper
