# @package estimator
# Only the random estimator (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [random]
