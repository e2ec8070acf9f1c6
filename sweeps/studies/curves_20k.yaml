# Learning curves to 20000 training episodes in the original code's world: `default` ada-step, AS n = 5 ada-step
# and `default` 1-step, 3 seeds each, budget=local's evaluations. A run is hours on one core; a requeued job
# resumes it (resume=auto), so it needs a machine whose runs/ outlives a job (a cluster's shared filesystem).
# Not run yet. The thesis: Table 6.1 gives 48.49 % (default, ada-step), 83.01 % (AS n = 5), 38.92 % (default,
# 1-step), means over 100000 episodes.
#   python -m platform plan sweep=studies/curves_20k
#   python -m platform sweep=studies/curves_20k launcher=slurm
#   python -m platform report sweep=studies/curves_20k
name: curves-20k-original
kind: grid
budget: local
seeds: 3
metric: eval/success
tables:
- kind: saturation
  title: Saturation and success every 4000 episodes
  episodes:
  - 4000
  - 8000
  - 12000
  - 16000
  - 20000
  final:
  - success
- kind: iqm
  title: Mean evaluation success per run
rows:
- label: default, ada-step
  overrides:
  - env=arm_buttons
  - env.num_threads=1
  - threads=1
  - progress=false
  - budget.episodes=20000
  - agent=td3
  - target=ada_step
  - exploration.p_explore=0.1
  seeds: 3
- label: AS n = 5, ada-step
  overrides:
  - env=arm_buttons
  - env.num_threads=1
  - threads=1
  - progress=false
  - budget.episodes=20000
  - agent=as
  - target=ada_step
  - exploration.p_explore=0.1
  seeds: 3
- label: default, 1-step
  overrides:
  - env=arm_buttons
  - env.num_threads=1
  - threads=1
  - progress=false
  - budget.episodes=20000
  - agent=td3
  - target=one_step
  - exploration.p_explore=0.1
  seeds: 3
