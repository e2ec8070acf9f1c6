# About one hour for one run of the default agent on a 2-core machine (measured: see README).
name: local
episodes: 12000
eval_every_rounds: 20
