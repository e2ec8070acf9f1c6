env:
  name: dmc
  task: cartpole-balance
  num_envs: 40
  action_repeat: 4
  episode_steps: null
network:
  name: mlp
  policy_hidden_high:
  - 200
  - 200
  policy_hidden_low:
  - 200
  - 200
  critic_hidden:
  - 500
  - 500
  - 500
  - 500
  policy_lr: 0.0001
  critic_lr: 0.001
  init: glorot_uniform
exploration:
  name: bernoulli_gaussian
  p_explore: 0.1
  action_std: 0.5
  z_std: 0.2
  p_noise_on_z: 0.0
target:
  name: ada_step
  alpha: soft
  alpha_limit: 0.01
  flag: current
  timing: insertion
agent:
  name: td3
  'n': 1
  bottleneck: 200
  gamma: 0.965
  tau: 0.01
  target_smoothing_std: 0.01
  huber_delta: 1.0
  batch_size: 256
  critic_uses_per_item: 8
  actor_schedule: every_other_round
buffer:
  name: cycling
  capacity: 100000
budget:
  name: local
  episodes: 2000
  eval_every_rounds: 2
preset: thesis
launcher:
  name: local
  workers: 1
seed: 0
resume: auto
extend_from: null
threads: 2
progress: true
output_dir: /tmp/demo_timing/runs
tracking:
  uri: sqlite:////tmp/demo_timing/mlflow.db
  experiment: demo
