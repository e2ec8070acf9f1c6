# @package _global_
# Standard TD3 choices: targets recomputed from the current target networks at every update, uniform
# FIFO buffer, on-policy truncation (the next step's flag), binary alpha, TD3's every-other-step actor.
defaults:
  - override /buffer: uniform
preset: standard
target:
  alpha: binary
  flag: next
  timing: sample
agent:
  actor_schedule: every_other_update
