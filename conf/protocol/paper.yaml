# @package protocol
# The paper's protocols in full (make repro); `protocol=quick` is a reduced profile.
# Each experiment runs through the same stages; `kind` picks its protocol.
defaults:
  - /classifier@exp2.classifier: linear_svm
  - /classifier@exp1.classifier: rbf_svm
  - /classifier@exp1_random.classifier: rbf_svm
  - /classifier@exp2_authors.classifier: linear_svm
  - /classifier@exp2_balanced.classifier: linear_svm_balanced
  - /classifier@exp2_authors_balanced.classifier: linear_svm_balanced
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
  # Figure bands: ci (95% bootstrap interval of the mean over predicates) or spread
  # (the authors' error bar: the per-predicate std over repetitions, averaged).
  bands: ci
  # paper: the method as the paper writes it; authors: as the authors' code ran it
  # (src/guided_exploration/fidelity.py, README "Fidelity modes").
  fidelity: paper

# Exp 2 as the authors' code ran it: the same stages, budgets and repetitions.
exp2_authors:
  kind: budget
  dataset: ispy32
  budgets: [108, 212, 316]
  repetitions: 100
  n_walks: 100
  predicates: null
  bands: ci
  fidelity: authors

# Exp 2 again under the classifier the `classifiers` stage chose on O_E
# (reports/exp2/classifiers.md): linear SVC with class_weight balanced.
exp2_balanced:
  kind: budget
  dataset: ispy32
  budgets: [108, 212, 316]
  repetitions: 100
  n_walks: 100
  predicates: null
  bands: ci
  fidelity: paper

# The authors' code path under the chosen classifier.
exp2_authors_balanced:
  kind: budget
  dataset: ispy32
  budgets: [108, 212, 316]
  repetitions: 100
  n_walks: 100
  predicates: null
  bands: ci
  fidelity: authors

exp1:
  kind: count  # Exp 1: N distinct behaviors, equal costs, no preconditions
  dataset: icra2014
  runs: 75
  # Objects explored per run (they give the known predicates' weights and train q).
  n_explored: 12
  # stratified: redraw a run's explored objects until every held-out word has >= 2
  # positives and >= 2 negatives among them; random: the first draw, whatever it holds.
  explored_sampling: stratified
  # N = 1..|B| when null.
  behavior_counts: null
  # Eq. 3's k for this experiment.
  k: 7
  predicates: null
  kappa_threshold: 0.95
  bands: ci
  # Figure 3: guided exploration with other embeddings too, e.g.
  #   -S 'protocol.exp1.figure3_embeddings={minilm: {backend: minilm, device: cpu}}'
  # (the minilm extra; a backend not installed is skipped). Off by default: the committed
  # results are what `make repro`'s install produces.
  figure3_embeddings: null

# Exp 1 with the explored objects drawn as they fall (today's `random` sampling): some
# runs then hold fewer than 2 positives of the held-out word (counted in its report).
exp1_random:
  kind: count
  dataset: icra2014
  runs: 75
  n_explored: 12
  explored_sampling: random
  behavior_counts: null
  k: 7
  predicates: null
  kappa_threshold: 0.95
  bands: ci
  figure3_embeddings: null
