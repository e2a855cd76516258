# @package dataset.icra2014
# Experiment 1: 36 containers (Sinapov et al. 2014), 11 behaviors, 10 predicates.
path: data/raw  # the fetched upstream sources
format: icra2014
experiment: exp1
# Equal costs and no preconditions; the dataset's names, with the paper's beside them.
behaviors:
  look: {seconds: 1.0}
  grasp: {seconds: 1.0}
  hold: {seconds: 1.0, paper_name: lower}
  lift_slow: {seconds: 1.0, paper_name: lift}
  shake: {seconds: 1.0}
  high_velocity_shake: {seconds: 1.0, paper_name: shake-fast}
  low_drop: {seconds: 1.0, paper_name: drop}
  tap: {seconds: 1.0}
  poke: {seconds: 1.0}
  push: {seconds: 1.0}
  crush: {seconds: 1.0, paper_name: press}
max_uses: 1
exclude_contexts: []
# The predicates are the words of the object names (colors are brown/green/blue).
predicate_types:
  weight: [light, medium, heavy]
  color: [brown, green, blue]
  contents: [glass, rice, beans, screws]
min_examples: 2
