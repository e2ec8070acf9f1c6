# About two minutes per run of the default agent on one core: 6 rounds of 40 episodes, evaluated every
# 2 rounds. For carrying a whole grid through the pipeline on this machine, not for results.
name: quick
episodes: 240
eval_every_rounds: 2
