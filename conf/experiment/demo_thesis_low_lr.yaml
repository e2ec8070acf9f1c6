# @package _global_
# The platform's first demo (not a thesis experiment): python -m platform experiment=demo_thesis_low_lr
# The thesis's `default` TD3 agent (thesis preset, ada-step, every other thesis hyper-parameter) with Table 6.1's
# low-LR policy (1e-4, the thesis's remedy for a policy that saturates early), on dm_control cartpole-balance
# (dense reward, action repeat 4: 250 control steps per episode). Its eval return rises from about 320 to about
# 750 in 2000 episodes (bench/results/demo_calibration/README.md). With the thesis's policy LR (1e-3) the policy
# saturates by 80 episodes and stays at return 136, in cartpole as in the arm-and-buttons world.
# This is the measured demo run (run key a52a86b955518504): it was measured before the learner options below
# existed, so it states their values of that time (experiment=previous_defaults), not today's thesis defaults.
defaults:
  - override /env: dmc
  - override /network: low_lr

env:
  task: cartpole-balance
  action_repeat: 4
budget:
  episodes: 2000
  eval_every_rounds: 2
tracking:
  experiment: demo
agent:
  actor_first_round: 0
  actor_loss_reduction: mean
  actor_critics: mean
  critic_loss: huber
  target_smoothing_noise: truncated_normal
  target_smoothing_clip: 0.5
  clip_smoothed_action: true
  target_update: every_step
  optimizer: torch_adam
  schedule: rounds
  update_every_steps: 1
  random_warmup_steps: 0
exploration:
  noise: truncated_normal
  noise_norm: before_clip
