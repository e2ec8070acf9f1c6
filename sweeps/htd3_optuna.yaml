# Hyper-parameter search for H-TD3 (Table 6.1 compares fixed parameters; section 6.6 notes H-TD3 may be
# under-tuned). Objective: the thesis's score, the mean of all evaluation success rates of a run.
name: htd3_optuna
kind: optuna
budget: local
base: [agent=htd3, target=ada_step]
metric: eval/success
direction: maximize
n_trials: 40
sampler: tpe
pruner: median
pruner_startup_trials: 5
storage: sqlite          # or journal: Optuna's journal file, for a shared cluster filesystem
seed: 0
space:
  exploration.p_explore: {type: float, low: 0.05, high: 1.0, log: true}
  exploration.p_noise_on_z: {type: float, low: 0.0, high: 1.0}
  exploration.z_std: {type: float, low: 0.05, high: 0.5, log: true}
  agent.bottleneck: {type: categorical, choices: [5, 20, 200]}
  network.policy_lr: {type: float, low: 0.00001, high: 0.001, log: true}
