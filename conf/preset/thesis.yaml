# @package _global_
# Every thesis-faithful option in one word (../shared/reference/chapter6_experiment_facts.md):
# targets computed once at insertion with the current step's flag and the code's soft alpha,
# random-overwrite + cycling-chunk buffer, actor trained in every other round from round 1 (0-based), the
# actor loss summed over the batch, Keras's Adam, an unclipped smoothed target action, ada-step's noise norm
# after clipping, truncated-normal noise, Huber critics, the mean of both critics as the actor objective,
# target updates after every update, all updates after each round, no random warm-up.
defaults:
  - override /buffer: cycling
preset: thesis
target:
  alpha: soft
  flag: current
  timing: insertion
agent:
  actor_schedule: every_other_round
  actor_first_round: 1
  actor_loss_reduction: sum
  actor_critics: mean
  critic_loss: huber
  target_smoothing_noise: truncated_normal
  clip_smoothed_action: false
  target_update: every_step
  optimizer: keras_adam
  schedule: rounds
  random_warmup_steps: 0
exploration:
  noise: truncated_normal
  noise_norm: after_clip
