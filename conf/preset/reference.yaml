# @package _global_
# TD3 as in Fujimoto et al. (2018) and Stable-Baselines3's defaults: everything preset=standard sets, plus 1-step
# targets, a plain 400-300 MLP policy without a bottleneck (PyTorch's initialisation), untruncated N(0, 0.1)
# exploration on every step, smoothing N(0, 0.2) clipped at 0.5, gamma 0.99, tau 0.005, target updates on actor
# steps (policy delay 2, from the second update), the actor objective on Q1, MSE critics, and updates interleaved with collection after
# every control step at the same replay ratio, after a uniform-random warm-up.
defaults:
  - standard
  - override /target: one_step
  - override /network: plain
  - _self_
preset: reference
network:
  init: torch_default
agent:
  actor_schedule: td3_policy_delay   # actor and targets on updates 1, 3, 5, ... (TD3's code, SB3)
  gamma: 0.99
  tau: 0.005
  target_smoothing_std: 0.2
  target_smoothing_noise: clipped_normal
  target_smoothing_clip: 0.5
  actor_critics: q1
  critic_loss: mse
  target_update: actor_steps
  schedule: interleaved
  update_every_steps: 1
  # 250 control steps of the 40-world batch = 10000 env steps: the TD3 paper's purely random start for
  # environments without early termination (its appendix; 1000 for the others, 25000 in its later code).
  random_warmup_steps: 250
exploration:
  p_explore: 1.0
  action_std: 0.1
  noise: normal
