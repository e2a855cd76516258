# @package estimator
# Only the oracle estimator (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [oracle]
