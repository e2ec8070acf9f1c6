# The thesis's budget: 100000 training episodes = 2500 rounds of 40 (8-10 hours on a 2-core machine).
name: thesis
episodes: 100000
eval_every_rounds: 20
