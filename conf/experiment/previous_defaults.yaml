# @package _global_
# The platform's behaviour before the thesis code's details and TD3's choices became options: every key added
# since at the value that reproduces the runs measured before it existed (tracking.KEYS_ADDED_LATER), so that
# `experiment=previous_defaults` plus a measured run's own overrides gives that run and its run key.
# Runs measured with network=shallow used what is now network=shallow_bottleneck (add that override).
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
