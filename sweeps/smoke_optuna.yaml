# A 4-trial Optuna study at the smoke budget, for the demo and CI. Its space has a deliberately bad region:
# a policy learning rate of 1.0 drives the tanh outputs to +-1 within one round, so the metabolic cost sinks
# the evaluation return and the median pruner stops those trials early.
name: smoke_optuna
kind: optuna
budget: smoke
base: [agent=td3, target=ada_step, budget.episodes=16, budget.eval_every_rounds=1]
metric: eval/return
direction: maximize
n_trials: 4
sampler: random
pruner: median
pruner_startup_trials: 1
storage: sqlite
seed: 13
space:
  network.policy_lr: {type: categorical, choices: [0.001, 1.0]}
  exploration.p_explore: {type: float, low: 0.05, high: 1.0, log: true}
