# @package _global_
# Standard TD3 choices: targets recomputed from the current target networks at every update, uniform
# FIFO buffer, on-policy truncation (the next step's flag), binary alpha, TD3's every-other-step actor from the
# first round on, the actor loss averaged over the batch, PyTorch's Adam, the smoothed target action clipped to
# [-1, 1]. The other choices stay the thesis's; preset=reference is TD3 in every respect.
defaults:
  - override /buffer: uniform
preset: standard
target:
  alpha: binary
  flag: next
  timing: sample
agent:
  actor_schedule: every_other_update
  actor_first_round: 0
  actor_loss_reduction: mean
  optimizer: torch_adam
  clip_smoothed_action: true
