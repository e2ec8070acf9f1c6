# @package _global_
# Every thesis-faithful option in one word (../shared/reference/chapter6_experiment_facts.md):
# targets computed once at insertion with the current step's flag and the code's soft alpha,
# random-overwrite + cycling-chunk buffer, actor trained in every other round.
defaults:
  - override /buffer: cycling
preset: thesis
target:
  alpha: soft
  flag: current
  timing: insertion
agent:
  actor_schedule: every_other_round
