# Composed into params.yaml by DVC's Hydra integration (`dvc exp run -S group=option`).
# After editing conf/ by hand, run `make params` to regenerate params.yaml.
defaults:
  - dataset: [ispy32, icra2014]
  - embedding: glove50
  - estimator: paper
  - protocol: paper
  - _self_

# The three upstream sources, each pinned at a commit; data/manifests/<name>.sha256
# lists the files taken from each and their checksums.
sources:
  perception_classifiers:
    repository: thomason-jesse/perception_classifiers
    commit: 15321f73b571daf5fb1d6091870116f04d3ccb08
  object_exploration:
    repository: thomason-jesse/object_exploration
    commit: 20ff1c4575ab271602e70b076889c5f79bd53dfa
  perception_pomdp:
    repository: shiqizhang6/perception_pomdp
    commit: 1caf4093fef1b3834f5417bfca91af8585dc2d91

seed: 0

# The Exp 2 classifier study (stage `classifiers`, src/guided_exploration/classifier_study.py):
# each candidate classifier (keys as conf/classifier/*.yaml) with each combination of
# context decisions, chosen on O_E's known predicates only (nested leave-one-object-out);
# the ceiling on O_U's test predicates (protocol.exp2.predicates) is reported, never used.
classifier_study:
  candidates:
    reference: {model: svc, kernel: linear, C: 1.0, scale: none, class_weight: null}
    linear_balanced: {model: svc, kernel: linear, C: 1.0, scale: none, class_weight: balanced}
    linear_std: {model: svc, kernel: linear, C: 1.0, scale: standard, class_weight: null}
    linear_std_balanced: {model: svc, kernel: linear, C: 1.0, scale: standard, class_weight: balanced}
    linear_std_balanced_C0p1: {model: svc, kernel: linear, C: 0.1, scale: standard, class_weight: balanced}
    rbf_std_balanced: {model: svc, kernel: rbf, C: 1.0, gamma: scale, scale: standard, class_weight: balanced}
    rbf_std_balanced_C10: {model: svc, kernel: rbf, C: 10.0, gamma: scale, scale: standard, class_weight: balanced}
    logreg_std_balanced: {model: logreg, C: 1.0, scale: standard, class_weight: balanced}
  # Candidates scored on their O_E context kappas only (no nested selection score, no
  # ceiling): logistic regression cannot use the kernel cache and its full study would
  # take about 20 minutes on 2 cores.
  context_only: [logreg_std_balanced]
  combines:
    eq1: {combine: eq1}
    power2: {combine: power, combine_param: 2}
    power4: {combine: power, combine_param: 4}
    threshold0p2: {combine: threshold, combine_param: 0.2}
    threshold0p4: {combine: threshold, combine_param: 0.4}
    top1: {combine: top, combine_param: 1}
    top3: {combine: top, combine_param: 3}
  # null: every known predicate of O_E.
  known: null
