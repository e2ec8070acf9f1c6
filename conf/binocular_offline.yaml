# Chapter 5's offline experiment (section 5.3, Algorithms 5.1 and 5.2, Fig. 5.2): one pathway's fine and coarse
# autoencoders trained on views whose one joint error is drawn from N(0, sigma), then tested on an error grid.
#   python -m platform binocular_offline joint=vergence sigma=2
defaults:
  - env: binocular         # the world's geometry, textures and renderer (num_envs and device are not used)
  - aec_encoder: parvo     # joint=pan or tilt picks magno (section 5.3.3)
  - _self_
  - override hydra/job_logging: stdout

joint: vergence      # pan, tilt, vergence or cyclovergence
sigma: 2.0           # std of the joint's error in the training set: px (px/iteration for pan, tilt), deg for cyclovergence
samples: 10000       # N, the training set's size (section 5.3.3)
batches: 500         # Adam steps (the thesis: 50 000; this default runs here in minutes)
batch_size: 64       # samples per batch (section 5.3.3)
lr: 0.0005           # Adam (section 5.3 gives none; Table B.2's encoder learning rate of section 5.4)
test_distance: 2.5   # m, the test set's screen (Algorithm 5.2)
test_errors:         # Algorithm 5.2's e_min to e_max by e_step, in the joint's unit
  low: -16.0
  high: 16.0
  step: 1.0
seed: 0
log_every: 50        # batches per training-loss point
checkpoint_every: 250  # batches
threads: 1           # torch intra-op threads
resume: auto         # auto: go on from the run directory's checkpoint; false: start over
output_dir: runs
tracking:
  uri: null          # null: a SQLite file mlflow.db in the working directory
  experiment: binocular_offline

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
