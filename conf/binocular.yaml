# Chapter 5's active efficient coding, online (section 5.4, Figs. 5.5-5.8): two eyes learn to verge, cyclo-verge
# and track a moving screen, rewarded by the improvement of their autoencoders' reconstruction (eq. 5.15).
#   python -m platform binocular seed=1 episodes=200
defaults:
  - env: binocular
  - aec_encoder@parvo: parvo
  - aec_encoder@magno: magno
  - aec_learner: dqn
  - _self_
  - override hydra/job_logging: stdout

seed: 0
episodes: 500              # of the N worlds together (10 iterations each), each followed by the updates below
updates_per_episode: 1     # Adam steps on batches from the buffer after each episode (section 5.4.2: one)
eval_every: 50             # episodes between the test sets (and one before the first episode)
evaluation:                # the test sets of section 5.4.2 (platform/families/binocular_train.py)
  stimuli: 20              # textures, one per world (the thesis's 20)
  distance: 2.0            # m, the screen's (the thesis's)
  starts: 9                # initial errors per joint, evenly spaced in [-4, 4] px or [-5, 5] deg
  points: 17               # controlled errors per joint, over the same ranges (Figs. 5.5, 5.6)
  iterations: 20           # of each behaviour episode (Fig. 5.8)
checkpoint_every: 50       # episodes
threads: 1                 # torch intra-op threads
resume: auto               # auto: go on from the run directory's checkpoint; false: start over
output_dir: runs
tracking:
  uri: null                # null: a SQLite file mlflow.db in the working directory
  experiment: binocular

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
