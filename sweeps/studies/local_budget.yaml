# The first runs at the local budget (12000 episodes) in the previous world and learner
# (experiment=previous_defaults, torch's default init: measured before glorot-uniform became the default), one seed
# each: the default agent with the thesis's 4 buttons and with one button, AS n = 5, BN and H-TD3; and three
# learning curves to 20000 episodes (the default and AS n = 5 continued their 12000-episode runs with
# extend_from, which gives the same run as a fresh start; the standard preset from scratch). The finished run
# directories are committed (bench/results/local_budget_*/, curve20k_*/), and the report reads them.
#   python -m platform report sweep=studies/local_budget
name: local-budget
kind: grid
budget: local
seeds: 1
metric: eval/success
records:
- bench/results/local_budget_4buttons
- bench/results/local_budget_1button
- bench/results/local_budget_as
- bench/results/local_budget_bn
- bench/results/local_budget_htd3
- bench/results/curve20k_default
- bench/results/curve20k_as
- bench/results/curve20k_standard
tables:
- kind: saturation
  title: 12000 episodes (budget=local)
  rows:
  - default, 4 buttons
  - default, 1 button
  - agent=as (AS n = 5)
  - agent=bn (BN)
  - agent=htd3 (H-TD3)
  episodes:
  - 4000
  - 8000
  - 12000
  final:
  - success
  - return
- kind: saturation
  title: 20000 episodes
  rows:
  - default, 20000 episodes
  - agent=as (AS n = 5), 20000 episodes
  - default, preset=standard, 20000 episodes
  episodes:
  - 4000
  - 12000
  - 20000
  final:
  - success
  - return
- kind: iqm
  title: Mean evaluation success per run
rows:
- label: default, 4 buttons
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
- label: default, 1 button
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - +env.actuators=[{kind:button,position:[0.65,0.0,0.0]}]
- label: agent=as (AS n = 5)
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - agent=as
- label: agent=bn (BN)
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - agent=bn
- label: agent=htd3 (H-TD3)
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - agent=htd3
- label: default, 20000 episodes
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - budget.episodes=20000
- label: agent=as (AS n = 5), 20000 episodes
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - budget.episodes=20000
  - agent=as
- label: default, preset=standard, 20000 episodes
  overrides:
  - threads=1
  - env.num_threads=1
  - progress=false
  - experiment=previous_defaults
  - network.init=torch_default
  - budget.episodes=20000
  - preset=standard
