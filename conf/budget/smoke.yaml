# @package _global_
# Seconds: 3 rounds of 4 envs, for tests and for checking that a composition runs at all.
budget:
  name: smoke
  episodes: 12
  eval_every_rounds: 2
env:
  num_envs: 4
