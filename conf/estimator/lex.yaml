# @package estimator
# Only the lex estimator (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [lex]
