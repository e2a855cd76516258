# @package dataset.synthetic
# Synthetic raw recordings of 18 objects (guided_exploration/synthetic.py), written by
# the `synthesize` stage: the whole pipeline offline, no data fetch, in under a minute:
#   dvc exp run report -S dataset=synthetic -S protocol=synthetic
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
# The deep features (cnn) are left out to stay fast; add cnn here to extract them too.
modalities: [audio, haptics, color, fpfh]
extractors:
  audio: {n_fft: 128, time_bins: 10, sample_rate: 8000}
  haptics: {time_bins: 10, joints: [shoulder, elbow, wrist, gripper], positions: false}
  color: {bins: 8, threshold: 30}
  fpfh: {normal_radius: 0.05, feature_radius: 0.1, max_nn: 30, feature_max_nn: 100, voxel_size: 0.0}
  cnn: {backbone: efficientnet_lite0, weights: null, image_size: 224}
# What the synthesize stage generates (guided_exploration.synthetic.generate).
generator:
  seed: 0
  n_objects: 18
  trials: 3
  sample_rate: 8000  # Hz of audio.wav
  image_size: 64  # pixels of image.png, squared
  cloud_points: 400  # points of cloud.pcd
  noise: 1.0  # scale of every sensor's noise
