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
