# @package _global_
# Synthetic raw recordings of 18 objects (guided_exploration/synthetic/recordings.py), written by
# the `synthesize` stage, and the budget protocol `synthetic` on them: the whole method
# offline, no data fetch, from the main install, in under a minute:
#   dvc exp run -S dataset=synthetic
defaults:
  - /classifier@protocol.synthetic.classifier: linear_svm
  - _self_

dataset:
  synthetic:
    format: raw
    experiment: exp2
    path: data/synthetic  # the output of the synthesize stage
    max_uses: null  # as many as the trials
    exclude_contexts: []
    min_examples: 2
    min_annotator_kappa: 0.4
    predicate_types:
      weight: [heavy, light]
      contents: [full, empty]
      color: [red, green, blue]
      shape: [round, square]
    # What the main install extracts: fpfh needs the extra `shape` (open3d), cnn the extra `deep`;
    # with them installed, -S 'dataset.synthetic.modalities=[audio,haptics,color,fpfh,cnn]'.
    modalities: [audio, haptics, color]
    extractors:
      audio: {n_fft: 128, time_bins: 10, sample_rate: 8000}
      haptics: {time_bins: 10, joints: [shoulder, elbow, wrist, gripper], positions: false}
      color: {bins: 8, threshold: 30}
      fpfh: {normal_radius: 0.05, feature_radius: 0.1, max_nn: 30, feature_max_nn: 100, voxel_size: 0.0}
      cnn: {backbone: efficientnet_lite0, weights: null, image_size: 224}
    # What the synthesize stage generates (guided_exploration.synthetic.recordings.generate).
    generator:
      seed: 0
      n_objects: 18
      trials: 3
      sample_rate: 8000  # Hz of audio.wav
      image_size: 64  # pixels of image.png, squared
      cloud_points: 400  # points of cloud.pcd
      noise: 1.0  # scale of every sensor's noise

protocol:
  synthetic:
    kind: budget
    dataset: synthetic
    # The six behaviors take 17 s in all: about half of them, each once, each twice.
    budgets: [9, 17, 34]
    repetitions: 5
    n_walks: 100
    predicates: null
    bands: ci
    fidelity: paper
    fits: synthetic  # its own classifier fits (docs/speed.md, "Shared classifier fits")
    # A small workload: one process beats starting worker processes in every stage.
    jobs: 1
    profiles:
      quick: {repetitions: 3}

# The synthesize stage writes this dataset's recordings (path as dataset.synthetic.path).
synthesize:
  synthetic: {path: data/synthetic}
