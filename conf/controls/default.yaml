# @package controls
# Controls with a known answer (src/guided_exploration/protocols/controls.py, stage `controls`):
# synthetic Exp 2 datasets through the budget protocol's functions, the plan's claims
# against uniform (analysis.claims, their margins and alpha) tested on them.
seed: 0
# Each dataset's background: synthetic.features.generate's arguments (its predicates are
# known predicates with their signal in random contexts). One observation per object and
# behavior: the k-th execution of a behavior reads observation k, so a second look adds
# nothing and a policy's worth is which behaviors it reads.
background: {n_objects: 32, n_predicates: 8, trials: 1, dimension: 4, n_factors: 8, noise: 1.0}
# Test words per dataset, and known predicates per word that share its property (its
# nearest words in the positive, unrelated to it in the null).
words: 8
neighbours: 3
# The positive's planted behaviors, taken in turn by the words: each fits 22 s alone and
# neither is in the policy of equal values at 22 or 44 s.
planted_behaviors: [press, push]
# Feature dimensions each word owns in every context (signal where it lives, noise elsewhere).
planted_dimension: 1
# Behavior marks of a word: each careful annotator marks the word's behavior (the planted
# one; a random one in the null) with probability `marked`, any other with `other`; the
# last annotator marks everything with probability `random` (the agreement filter drops it).
marks: {marked: 0.95, other: 0.02, random: 0.4}
# The planted signal's strength (the SNR of z_w against unit noise), positive and null alike.
strength: 4.0
# Datasets pooled into each control: the null needs more words to show equivalence (its
# paired differences have an SD near 0.15 where ba reads another behavior than uniform).
replicates: {positive: 3, "null": 12}
estimators: [uniform, lex, ba, ba+lex, random]
# Tight budgets: one (22 s) or two (44 s) of the expensive behaviors fit.
budgets: [22, 44]
repetitions: 2
n_walks: 100
classifier: {kernel: linear, C: 1.0, gamma: scale}
# The power curve: planted strength from none to strong, one dataset per seed.
curve: {strengths: [0.0, 1.0, 2.0, 3.0, 4.0], seeds: 5}
# `-S profile=quick` (the pipeline test): the reduced controls of tests/test_controls.py.
profiles:
  quick: {replicates: {positive: 2, "null": 2}, curve: {strengths: [0.0, 4.0], seeds: 1}, repetitions: 1, n_walks: 40}
