# @package _global_
# Your own robot's raw recordings (docs/raw_recordings.md): <object>/<behavior>/trial_<k>/
# folders of audio.wav, effort.csv, image.png|jpg and cloud.pcd, beside objects.csv and
# labels.csv. Features are extracted at ingest; the budget protocol `raw` runs on them:
#   dvc exp run -S dataset=raw -S dataset.raw.path=/path/to/folder
defaults:
  - /classifier@protocol.raw.classifier: linear_svm
  - _self_

dataset:
  raw:
    format: raw
    experiment: exp2
    path: data/raw_recordings  # the folder holding your layout
    # Seed of the random half split when objects.csv has no split column.
    split_seed: 0
    # The largest file read, in MiB: a larger one stops ingest with an error naming it
    # (files are streamed, so memory grows with the features, not the file's text).
    max_file_mib: 2048
    # null: as many uses of a behavior as the fewest trials of any context.
    max_uses: null
    exclude_contexts: []
    min_examples: 2
    min_annotator_kappa: 0.4
    # Optional: predicate types for the reports, e.g. {weight: [heavy, light]}.
    predicate_types: {}
    # The modalities extracted; a file that no listed modality reads is skipped and counted.
    # fpfh needs the extra `shape` (open3d), cnn the extra `deep` (torch).
    modalities: [audio, haptics, color, fpfh, cnn]
    extractors:
      audio:  # short-time DFT magnitude: (n_fft // 2 + 1) frequency bins x time_bins
        n_fft: 128
        time_bins: 10
        sample_rate: null  # Hz every recording must have; null: any
      haptics:  # each joint's effort in time_bins equal time spans
        time_bins: 10
        joints: null  # the effort columns expected in every effort.csv; null: those of the first file
        positions: false  # also the position_<joint> columns
      color:  # RGB histogram of the object's pixels
        bins: 8  # per channel
        threshold: 30  # an object pixel differs from the border's median color by more than this
      fpfh:  # mean FPFH histogram (33 bins); radii as fractions of the bounding-box diagonal
        normal_radius: 0.05
        feature_radius: 0.1
        max_nn: 30
        feature_max_nn: 100
        voxel_size: 0.0  # downsampling grid, same unit; 0: none
      cnn:  # pooled penultimate layer of a pretrained CNN
        backbone: efficientnet_lite0  # or vgg16 (fc7; needs torchvision and weights)
        weights: null  # a state-dict file; null: the bundled EfficientNet-Lite0 ImageNet weights
        image_size: 224

protocol:
  raw:
    kind: budget
    dataset: raw
    # null: the paper's rule, each behavior once, twice, three times.
    budgets: null
    repetitions: 20
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    fits: raw  # its own classifier fits (docs/speed.md, "Shared classifier fits")
    profiles:
      quick: {repetitions: 3}
