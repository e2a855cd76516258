# @package _global_
# Your own pre-extracted features in the generic layout (docs/data.md, "Your own data"), and the
# budget protocol `custom` on them (reports/custom/):
#   dvc exp run -S dataset=custom -S dataset.custom.path=/path/to/folder
defaults:
  - /classifier@protocol.custom.classifier: linear_svm
  - _self_

dataset:
  custom:
    format: custom
    experiment: exp2
    path: data/custom  # the folder holding your layout
    # Seed of the random half split when objects.csv has no split column.
    split_seed: 0
    # The largest file read, in MiB: a larger one stops ingest with an error naming it
    # (files are streamed, so memory grows with the features, not the file's text).
    max_file_mib: 2048
    max_uses: 5
    exclude_contexts: []
    min_examples: 2
    min_annotator_kappa: 0.4
    # Optional, for the estimators text and text+lex: one sentence per behavior on what it
    # senses, e.g. {look: "Look at the object with the camera, seeing its color.", ...}.
    # Modality norms for the estimator norms come from the layout's modality_norms.csv.
    descriptions: null

protocol:
  custom:
    kind: budget
    dataset: custom
    # null: the paper's rule, each behavior once, twice, three times (the sum of the
    # behavior times x1 x2 x3).
    budgets: null
    repetitions: 20
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    fits: custom  # its own classifier fits (docs/speed.md, "Shared classifier fits")
    profiles:
      quick: {repetitions: 3}
