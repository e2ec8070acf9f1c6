# @package _global_
# The platform's behaviour before the Chapter 6 code's details and TD3's choices became options (python -m platform
# experiment=previous_defaults): every key added since at the value that reproduces the runs measured before it
# existed (tracking.KEYS_ADDED_LATER), so that this plus a measured run's own overrides gives that run and its run
# key. The env block is the arm-and-buttons world's. Runs measured with network=shallow used what is now
# network=shallow_bottleneck (add that override).
env:
  buttons: mechanical
  base_z: 0.0
  home: [0, -20, 0, 110, 0, 90, 0]
  velocity_limit: [85, 85, 100, 75, 130, 135, 135]
  torque_limit: [320, 320, 176, 176, 110, 40, 40]
  kv: [86, 86, 40, 54, 19, 6.8, 6.8]
  armature: [0.8, 0.8, 0.4, 0.4, 0.2, 0.1, 0.1]
  gravity_compensation: true
  state_scales: limits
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
