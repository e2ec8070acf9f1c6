# A 4-trial Optuna study at the smoke budget, for the demo and CI. Its space has a deliberately bad region:
# a policy learning rate of 1.0 drives the tanh outputs to +-1 within one round, so the metabolic cost sinks
# the evaluation return and the median pruner stops those trials early. The good region is Table 6.1's low
# LR (1e-4): at the thesis's 1e-3 the policy saturates within 16 episodes too (eval return -1.8 to -3.0).
name: smoke_optuna
kind: optuna
budget: smoke
base: [agent=td3, target=ada_step, budget.episodes=16, budget.eval_every_rounds=1,
       agent.actor_first_round=0, agent.actor_loss_reduction=mean, agent.optimizer=torch_adam]  # the learner it was calibrated on
metric: eval/return
direction: maximize
n_trials: 4
sampler: random
pruner: median
pruner_startup_trials: 1
storage: sqlite
seed: 13
space:
  network.policy_lr: {type: categorical, choices: [0.0001, 1.0]}   # Table 6.1's low LR, or the bad region
  exploration.p_explore: {type: float, low: 0.05, high: 1.0, log: true}
