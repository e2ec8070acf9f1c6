# Chapter 4's prediction-based intrinsic motivation (section 4.2.2, Fig. 4.1): a goal-free learner in the
# two-arms-and-cubes world, rewarded by a forward model's prediction error; every control step's contacts logged.
#   python -m platform curiosity intrinsic=minimize learner=td3 seed=1 episodes=40
defaults:
  - env: two_arms_cubes
  - intrinsic: maximize
  - learner: sac
  - _self_
  - override hydra/job_logging: stdout

seed: 0
episodes: 60           # of the N worlds together (200 control steps each): one point of Fig. 4.1's curves each
checkpoint_every: 5    # episodes
threads: 1             # torch intra-op threads
resume: auto           # auto: go on from the run directory's checkpoint; false: start over
output_dir: runs
tracking:
  uri: null            # null: a SQLite file mlflow.db in the working directory
  experiment: curiosity

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
