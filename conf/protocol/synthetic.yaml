# @package protocol
# Exp 2 on the synthetic recordings (conf/dataset/synthetic.yaml), offline, in under a minute:
#   dvc exp run report -S dataset=synthetic -S protocol=synthetic
defaults:
  - /classifier@exp2.classifier: linear_svm
  - _self_

exp2:
  kind: budget
  dataset: synthetic
  # The six behaviors take 17 s in all: about half of them, each once, each twice.
  budgets: [9, 17, 34]
  repetitions: 5
  n_walks: 100
  predicates: null
  # A small workload: one process beats starting worker processes in every stage.
  jobs: 1
