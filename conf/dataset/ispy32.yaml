# @package dataset.ispy32
# Experiment 2: the 32 "I Spy" objects, 8 behaviors, 81 predicates.
path: data/raw  # the fetched upstream sources
format: ispy32
experiment: exp2
# Times in seconds: column 3 of action_costs.txt (the paper's Figure 4). A `seconds:`
# key under a behavior below overrides it (the authors' code used 22 for push and press).
costs:
  file: perception_pomdp/data/ijcai2016/action_costs.txt
  column: 2
# Preconditions (Figure 7): the state graph over (held, raised).
initial_state: table
behaviors:
  look: {from: table, to: table}
  press: {from: table, to: table}
  push: {from: table, to: table}
  grasp: {from: table, to: grasped}
  drop: {from: grasped, to: table}
  lift: {from: grasped, to: lifted}
  hold: {from: lifted, to: lifted}
  lower: {from: lifted, to: grasped}
max_uses: 5
# grasp/finger is in the data but not among the paper's 17 contexts.
exclude_contexts: [grasp__finger]
# The fixed split of the authors' code (object ids = oidx).
split:
  explored: [10, 3, 27, 7, 18, 2, 20, 17, 5, 14, 8, 15, 1, 30, 29, 31]
  unexplored: [21, 24, 19, 23, 16, 0, 4, 9, 22, 28, 12, 25, 11, 6, 26, 13]
# A predicate is known (test) with >= min_examples positive and negative labels in O_E (O_U).
min_examples: 2
# Behavior annotators are kept when their mean pairwise Cohen's kappa is >= this.
min_annotator_kappa: 0.4
