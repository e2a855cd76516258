# @package analysis
# The declared analysis plan (src/guided_exploration/results/plan.py; the claims stage puts it to the
# test into reports/claims.json and reports/claims.md). Written before any result was read.
#
# Each claim is one confirmatory test on its protocol's units (Exp 2: the test predicates;
# Exp 1: the words): each unit's difference a - b of the metric, averaged over the claim's
# levels (budgets in seconds, or numbers of behaviors N), then one Wilcoxon signed-rank test
# over the units (Hodges-Lehmann shift, its interval, its p) beside two one-sided tests of
# equivalence within +-margin. A claim applies to every protocol of its kind whose levels
# include the claim's and whose estimators include a and b; the protocol's other levels are
# described (estimate and interval per level), not tested.
#
# Holm's adjustment runs within a family of one protocol only: the claims below that share
# `family` and apply to it. The baselines (majority, oracle, oracle_upper, random in Exp 2)
# are described in each protocol's metrics.json, not tested here.
#
# Margins (kappa units, or the authors' formula's in their fidelity mode): 0.05, declared from
# the design, not the results: one of a predicate's 16 held-out decisions in Exp 2 moves its
# Cohen's kappa by 0.12-0.34 (2-8 positives among 16), so 0.05 in the mean over predicates is
# about one more right decision on one predicate in three: less than that is no difference a
# user of the method would notice. Exp 1 (24 held-out objects a word) takes the same margin
# as the smallest difference worth a claim.
alpha: 0.05
power: 0.8
confidence: 0.95
claims:
  - id: ba_vs_uniform
    text: ba beats uniform
    kind: budget
    family: paper
    a: ba
    b: uniform
    direction: greater
    levels: [108, 212, 316]
    metric: primary
    margin: 0.05
  - id: ba+lex_vs_uniform
    text: ba+lex beats uniform
    kind: budget
    family: paper
    a: ba+lex
    b: uniform
    direction: greater
    levels: [108, 212, 316]
    metric: primary
    margin: 0.05
  - id: ba+lex_vs_ba
    text: ba+lex beats ba (word embeddings add to the annotations)
    kind: budget
    family: paper
    a: ba+lex
    b: ba
    direction: greater
    levels: [108, 212, 316]
    metric: primary
    margin: 0.05
  - id: ba+lex_vs_lex
    text: ba+lex beats lex (the annotations add to the word embeddings)
    kind: budget
    family: paper
    a: ba+lex
    b: lex
    direction: greater
    levels: [108, 212, 316]
    metric: primary
    margin: 0.05
  # "lex alone does not outperform the uniform baseline": a claim of no difference, so an
  # equivalence test; a is the estimator said not to beat b.
  - id: lex_vs_uniform
    text: lex alone does not beat uniform
    kind: budget
    family: paper
    a: lex
    b: uniform
    direction: equivalent
    levels: [108, 212, 316]
    metric: primary
    margin: 0.05
  # Exp 1's guided exploration (lex) against random behaviors, per word over N = 1..10 (N = 11
  # runs every behavior, where the two are the same by construction). The paper's per-type
  # reading (color, contents, weight: 3-4 words each) is described, not tested.
  - id: lex_vs_random
    text: guided exploration (lex) beats random behaviors
    kind: count
    family: paper
    a: lex
    b: random
    direction: greater
    levels: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    metric: primary
    margin: 0.05
