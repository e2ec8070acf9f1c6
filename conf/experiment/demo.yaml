# @package _global_
# DEMO, NOT A THESIS EXPERIMENT: python -m platform experiment=demo
# TD3 as in Fujimoto et al. (2018) and Stable-Baselines3's defaults (preset=reference: a 400-300 MLP policy,
# N(0, 0.1) exploration on every step, updates interleaved with collection after a uniform-random warm-up) on
# dm_control cartpole-balance (dense reward, action repeat 4: 250 control steps per episode), 800 episodes of 40
# worlds, evaluated after every round. Both networks learn at 3e-4, the rate of the TD3 authors' published code,
# instead of the paper's and SB3's 1e-3: at 1e-3 one seed in ten saturated its policy for good by 400 episodes
# (bench/results/demo_reference/), at 3e-4 none of six did. Its range over seeds is in
# bench/results/demo_reference/. The thesis's own agent on the same task is experiment=demo_thesis_low_lr.
defaults:
  - override /env: dmc
  - override /preset: reference

env:
  task: cartpole-balance
  action_repeat: 4
network:
  policy_lr: 0.0003
  critic_lr: 0.0003
budget:
  episodes: 800
  eval_every_rounds: 1
tracking:
  experiment: demo
