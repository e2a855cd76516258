# @package estimator
# Only the ba estimator (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [ba]
