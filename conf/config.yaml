# Composed into params.yaml by DVC's Hydra integration (`dvc exp run -S group=option`).
# After editing conf/ by hand, run `make params` to regenerate params.yaml.
defaults:
  - _self_
  - dataset: [ispy32, icra2014]
  - embedding: glove50
  - estimator: paper
  - analysis: paper
  - controls: default

# Each dataset option (conf/dataset/<name>.yaml) contributes its `dataset.<name>` entry, the
# protocols that run on it (`protocol.<name>`), the upstream sources it is fetched from
# (`sources.<name>`, pinned commits) and, for ispy32, the classifier study: selecting a
# dataset (`-S dataset=custom`) runs the method on it and nothing else.
sources: {}
protocol: {}
classifier_study: {}
fits: {}
beyond: {}
synthesize: {}

seed: 0

# paper: every protocol as configured; quick: each protocol's `profiles.quick` overrides
# (few repetitions, few predicates), for a quick look and the tests: `-S profile=quick`.
profile: paper
