# @package estimator
# Only the uniform estimator (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [uniform]
