# @package estimator
# Only the oracle_upper estimator, the upper bound (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [oracle_upper]
