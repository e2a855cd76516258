# @package dataset.custom
# Your own pre-extracted features in the generic layout (README, "Your own data"):
#   dvc exp run -S dataset=custom -S dataset.custom.path=/path/to/folder
format: custom
experiment: exp2
path: data/custom  # the folder holding your layout
# Seed of the random half split when objects.csv has no split column.
split_seed: 0
max_uses: 5
exclude_contexts: []
min_examples: 2
min_annotator_kappa: 0.4
