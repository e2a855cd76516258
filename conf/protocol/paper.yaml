# @package protocol
# The paper's protocols in full (make repro); `protocol=quick` is a reduced profile.
# Each experiment runs through the same stages; `kind` picks its protocol.
defaults:
  - /classifier@exp2.classifier: linear_svm
  - /classifier@exp1.classifier: rbf_svm
  - /classifier@exp2_balanced.classifier: linear_svm_balanced
  - _self_

exp2:
  kind: budget  # Exp 2: time budgets per object, preconditions, nested re-estimation
  dataset: ispy32
  # Time budgets per object in seconds: each behavior once, twice, three times.
  budgets: [108, 212, 316]
  repetitions: 100
  # Monte-Carlo walks sampled per policy choice.
  n_walks: 100
  # null: every test predicate; or a list of predicate names.
  predicates: null

# Exp 2 again under the classifier the `classifiers` stage chose on O_E
# (reports/exp2/classifiers.md): linear SVC with class_weight balanced.
exp2_balanced:
  kind: budget
  dataset: ispy32
  budgets: [108, 212, 316]
  repetitions: 100
  n_walks: 100
  predicates: null
  # Figure 1b of this protocol (exp2's is ispy32_sensorimotor_mds).
  sensorimotor_figure: ispy32_exp2_balanced_sensorimotor_mds

exp1:
  kind: count  # Exp 1: N distinct behaviors, equal costs, no preconditions
  dataset: icra2014
  runs: 75
  # Objects explored per run (they give the known predicates' weights and train q).
  n_explored: 12
  # N = 1..|B| when null.
  behavior_counts: null
  # Eq. 3's k for this experiment.
  k: 7
  predicates: null
  kappa_threshold: 0.95
  # Figure 3: guided exploration with these embeddings too (skipped when not installed).
  figure3_embeddings:
    minilm: {backend: minilm, device: cpu}
