# @package estimator
# Only the ba+lex estimator (the rest as in paper.yaml).
defaults:
  - paper
  - _self_

names: [ba+lex]
